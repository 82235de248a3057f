"""The proxy's promises, probed as an attacker and a bad network would, with real processes on loopback:
`record` and `sim` as subprocesses, real sockets, the MCAP read back. One test (or a few) per probe."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from analyzer.capture import ReadReport, read_records
from analyzer.capture.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def free_port() -> int:
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def wait_listening(port: int, proc: subprocess.Popen[bytes], timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            if proc.poll() is not None:
                raise AssertionError(proc.communicate()) from None
            time.sleep(0.05)
    proc.kill()
    raise AssertionError(f"nothing listens on {port}")


@pytest.fixture
def sim_port() -> Iterator[int]:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "analyzer", "sim", "--listen", f"127.0.0.1:{port}", "--quiet"],
                            env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wait_listening(port, proc)
    yield port
    proc.terminate()
    proc.wait(10)


def start_record(cwd: Path, up: int, *extra: str, stdout: object = subprocess.PIPE,
                 stderr: object = subprocess.PIPE) -> tuple[subprocess.Popen[bytes], int]:
    port = free_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "analyzer", "record", "--listen", f"127.0.0.1:{port}",
         "--upstream", f"127.0.0.1:{up}", "--no-live", *extra],
        cwd=cwd, stdout=stdout, stderr=stderr, env=ENV,  # type: ignore[arg-type]
    )
    wait_listening(port, proc)
    return proc, port


def stop(proc: subprocess.Popen[bytes], sig: int = signal.SIGINT, timeout: float = 60.0) -> tuple[str, str]:
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=timeout)
    return (out or b"").decode(errors="replace"), (err or b"").decode(errors="replace")


def cli(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], cwd=cwd, capture_output=True,
                          timeout=timeout, env=ENV)


def roundtrip(port: int, lines: list[bytes], timeout: float = 10.0) -> list[bytes]:
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        f = s.makefile("rb")
        out = []
        for line in lines:
            s.sendall(line)
            out.append(f.readline())
        return out


def capture_records(path: Path) -> tuple[list[object], ReadReport]:
    report = ReadReport()
    return list(read_records([path], report)), report


# ------------------------------------------------------------------------------------------------ probe 5


@pytest.mark.slow
def test_60000_pipelined_requests_give_no_error_live_or_offline(tmp_path: Path, sim_port: int) -> None:
    """Probe 5: a burst far deeper than the checker's pending bound, every reply in order: no finding of our
    own lag, neither in the live view nor when the capture is checked."""
    out_file = tmp_path / "burst.mcap"
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file))
    n = 60_000
    topics = [(b"GetMode", b""), (b"GetUnits", b"")]
    payload = b"".join(b"{topic: %s, id: %d}\r\n" % (topics[i % 2][0], i) for i in range(n))
    got = bytearray()
    with socket.create_connection(("127.0.0.1", port), timeout=60) as s:
        def read() -> None:
            while got.count(b"\n") < n:
                data = s.recv(1 << 16)
                if not data:
                    return
                got.extend(data)

        reader = threading.Thread(target=read)
        reader.start()
        s.sendall(payload)
        reader.join(120)
    replies = bytes(got).splitlines()
    assert len(replies) == n
    assert all(b"id: %d" % i in r for i, r in enumerate(replies[:100]))
    out, err = stop(proc)
    assert proc.returncode == 0, err
    live_errors = [ln for ln in out.splitlines() if ln.startswith("ERROR")]
    assert live_errors == [], live_errors[:5]
    res = cli("check", str(out_file), "--format", "json", cwd=tmp_path)
    assert res.returncode == 0, res.stdout[-2000:] + res.stderr[-2000:]
    findings = json.loads(res.stdout)
    errs = [f for f in findings.get("findings", []) if f.get("severity") == "error"] if isinstance(findings, dict) \
        else [f for f in findings if f.get("severity") == "error"]
    assert errs == []
