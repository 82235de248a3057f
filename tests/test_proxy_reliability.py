"""The proxy's promises, probed as an attacker and a bad network would, with real processes on loopback:
`record` and `sim` as subprocesses, real sockets, the MCAP read back. One test (or a few) per probe."""

from __future__ import annotations

import contextlib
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
from analyzer.protocol.records import Direction, LineRecord
from tests.processes import ENV, ROOT, free_port, spawn, wait_listening


@pytest.fixture
def sim_port() -> Iterator[int]:
    port = free_port()
    proc = spawn("sim", "--listen", f"127.0.0.1:{port}", "--quiet", stdout=subprocess.DEVNULL,
                 stderr=subprocess.DEVNULL)
    wait_listening(port, proc)
    yield port
    proc.terminate()
    proc.wait(10)


def start_record(cwd: Path, up: int, *extra: str, stdout: object = subprocess.PIPE,
                 stderr: object = subprocess.PIPE) -> tuple[subprocess.Popen[bytes], int]:
    port = free_port()
    proc = spawn("record", "--listen", f"127.0.0.1:{port}", "--upstream", f"127.0.0.1:{up}", "--no-live", *extra,
                 cwd=cwd, stdout=stdout, stderr=stderr)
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


# ------------------------------------------------------------------------------------------------ probe 1


def test_set_ip_default_with_two_client_addresses_warns_live_naming_the_other(tmp_path: Path, sim_port: int) -> None:
    out_file = tmp_path / "ipdef.mcap"
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file))
    with socket.create_connection(("127.0.0.1", port), timeout=5, source_address=("127.0.0.2", 0)) as b:  # client B
        fb = b.makefile("rb")
        b.sendall(b"{topic: GetMode, id: 1}\r\n")
        fb.readline()
        assert roundtrip(port, [b"{topic: SetUnits, id: 2, data: {length: m, angle: rad, set_ip_default: true}}"
                                b"\r\n"])[0].startswith(b"{topic: SetUnits")
        time.sleep(1.0)
    out, _err = stop(proc)
    warn = [ln for ln in out.splitlines() if "RP218" in ln]
    assert warn and "127.0.0.2:" in warn[0] and warn[0].startswith("WARNING"), out
    res = cli("check", str(out_file), "--format", "json", cwd=tmp_path)
    assert b"RP218" in res.stdout


def test_per_client_source_is_refused_with_one_line_where_it_cannot_work(tmp_path: Path) -> None:
    from analyzer.proxy.addresses import per_client_source_unavailable

    why = per_client_source_unavailable()
    if why is None:
        pytest.skip("this machine can bind client addresses (root on Linux): the refusal path does not apply")
    res = cli("record", "--listen", "127.0.0.1:0", "--upstream", "127.0.0.1:9", "--per-client-source",
              "--no-live", cwd=tmp_path, timeout=30)
    assert res.returncode == 2
    assert res.stderr.decode().strip().splitlines() == [f"rapidplan-analyzer: error: {why}"] or \
        why in res.stderr.decode()


# ------------------------------------------------------------------------------------------------ probe 2


def test_upstream_equal_to_listen_is_refused(tmp_path: Path) -> None:
    port = free_port()
    res = cli("record", "--listen", f"127.0.0.1:{port}", "--upstream", f"localhost:{port}", "--no-live",
              cwd=tmp_path, timeout=30)
    assert res.returncode == 2 and b"would connect to itself" in res.stderr
    assert b"Traceback" not in res.stderr


def test_default_allow_rejects_other_subnets_and_says_how(tmp_path: Path, sim_port: int) -> None:
    """The default admits loopback and the upstream's subnet only; here upstream is loopback, so a client
    from a non-loopback local address is rejected."""
    own = None
    with contextlib.suppress(OSError):
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.connect(("192.0.2.1", 9))  # no packet is sent: only the route's source address is chosen
        own = probe.getsockname()[0]
        probe.close()
    if not own or own.startswith("127."):
        pytest.skip("no non-loopback address on this machine")
    port = free_port()
    proc = spawn("record", "--listen", f"0.0.0.0:{port}", "--upstream", f"127.0.0.1:{sim_port}", "--no-live",
                 "--out", str(tmp_path / "a.mcap"), cwd=tmp_path)
    wait_listening(port, proc)
    with socket.create_connection((own, port), timeout=5) as s:
        s.sendall(b"{topic: GetMode}\r\n")
        with contextlib.suppress(ConnectionError):
            assert s.recv(100) == b""
    assert roundtrip(port, [b"{topic: GetMode}\r\n"])[0].startswith(b"{topic: GetMode")  # loopback is served
    out, err = stop(proc)
    assert "rejected" in out and "address not in --allow" in out
    assert "clients allowed from 127.0.0.0/8, ::1/128" in err


def test_flood_of_refused_connections_is_one_line_not_a_traceback_each(tmp_path: Path) -> None:
    dead = free_port()  # nobody listens: every connection is refused upstream
    proc, port = start_record(tmp_path, dead)
    for _ in range(300):
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=2) as s:
            s.recv(10)
    out, err = stop(proc)
    assert "Traceback" not in err
    refused = [ln for ln in out.splitlines() if " refused " in ln]
    assert 1 <= len(refused) <= 5, refused[:10]
    assert "connections: 30" in out  # 300 counted in the summary


def test_readme_record_example_is_safe() -> None:
    text = (ROOT / "README.md").read_text()
    for line in text.splitlines():
        if "record --listen" in line and "0.0.0.0" in line:
            assert "--allow" in line, line


# ------------------------------------------------------------------------------------------------ probe 3


def test_sighup_finishes_the_file(tmp_path: Path, sim_port: int) -> None:
    out_file = tmp_path / "hup.mcap"
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file))
    assert roundtrip(port, [b"{topic: GetMode, id: 1}\r\n"])[0].startswith(b"{topic: GetMode")
    _out, err = stop(proc, signal.SIGHUP)
    assert proc.returncode == 0, err
    records, report = capture_records(out_file)
    assert not report.incomplete  # the summary and footer were written
    assert sum(isinstance(r, LineRecord) for r in records) == 2


def test_closed_stdout_and_stderr_never_hold_up_forwarding(tmp_path: Path, sim_port: int) -> None:
    """With both streams on a pipe whose reader is gone, the first connection used to hang."""
    r1, w1 = os.pipe()
    r2, w2 = os.pipe()
    os.close(r1)
    os.close(r2)  # every write now fails with EPIPE
    out_file = tmp_path / "pipe.mcap"
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file), stdout=w1, stderr=w2)
    os.close(w1)
    os.close(w2)
    t0 = time.monotonic()
    replies = roundtrip(port, [b"{topic: GetMode, id: %d}\r\n" % i for i in range(50)], timeout=5)
    assert len(replies) == 50 and time.monotonic() - t0 < 5
    proc.send_signal(signal.SIGINT)
    assert proc.wait(30) == 0
    records, report = capture_records(out_file)
    assert sum(isinstance(r, LineRecord) for r in records) == 100 and not report.incomplete


def test_blocked_stdout_never_holds_up_forwarding(tmp_path: Path, sim_port: int) -> None:
    """A pipe nobody reads (a paused terminal): console lines are dropped and counted, bytes keep flowing."""
    r1, w1 = os.pipe()
    proc, port = start_record(tmp_path, sim_port, "--out", str(tmp_path / "b.mcap"), stdout=w1,
                              stderr=subprocess.DEVNULL)
    os.close(w1)
    try:
        for k in range(400):  # each connection prints two event lines: far more than a 64 KiB pipe holds
            assert roundtrip(port, [b"{topic: GetMode, id: %d, data: {}}\r\n" % k], timeout=5)
    finally:
        proc.send_signal(signal.SIGINT)
        time.sleep(1.0)
        os.close(r1)  # the reader goes away: the last lines fail, the process still ends
    assert proc.wait(30) == 0


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """A real 24 MiB file system (tmpfs): the disk that fills up."""
    mnt = tmp_path / "small"
    mnt.mkdir()
    res = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=24m", "tmpfs", str(mnt)], capture_output=True)
    if res.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here ({res.stderr.decode().strip()})")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def test_disk_reserve_stops_recording_not_forwarding(tmp_path: Path, small_disk: Path, sim_port: int) -> None:
    import shutil

    out_file = small_disk / "reserve.mcap"
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file), "--disk-reserve", "16", "--no-check")
    line = b"{topic: UserLog, data: {message: %s}}\r\n"
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        f = s.makefile("rb")
        for _ in range(12000):  # ~22 MB each way, incompressible: well past the reserve
            s.sendall(line % os.urandom(900).hex().encode())
            assert f.readline().startswith(b"{topic: UserLog")
    assert roundtrip(port, [b"{topic: GetMode}\r\n"])[0].startswith(b"{topic: GetMode")  # still forwarding
    out, err = stop(proc)
    assert proc.returncode == 0
    assert "disk reserve reached" in err and "still forwarding" in err, (err, out, out_file.stat().st_size, shutil.disk_usage(small_disk))
    records, report = capture_records(out_file)
    assert records and not report.incomplete  # finished cleanly before the reserve
    assert shutil.disk_usage(small_disk).free > 12 * 1024 * 1024  # the reserve is left (a chunk may overshoot)


# ------------------------------------------------------------------------------------------------ probe 4


def test_existing_out_is_refused_unless_overwrite(tmp_path: Path, sim_port: int) -> None:
    out_file = tmp_path / "keep.mcap"
    out_file.write_bytes(b"precious" * 1000)
    res = cli("record", "--listen", "127.0.0.1:0", "--upstream", f"127.0.0.1:{sim_port}", "--no-live",
              "--out", str(out_file), cwd=tmp_path, timeout=30)
    assert res.returncode == 2 and b"refusing to overwrite" in res.stderr
    assert out_file.read_bytes() == b"precious" * 1000
    proc, port = start_record(tmp_path, sim_port, "--out", str(out_file), "--overwrite")
    roundtrip(port, [b"{topic: GetMode}\r\n"])
    stop(proc)
    assert out_file.read_bytes()[:8] != b"precious"


def test_two_runs_started_together_never_share_a_file(tmp_path: Path, sim_port: int) -> None:
    a, pa = start_record(tmp_path, sim_port)
    b, pb = start_record(tmp_path, sim_port)
    roundtrip(pa, [b"{topic: GetMode, id: 1}\r\n"])
    roundtrip(pb, [b"{topic: GetMode, id: 2}\r\n"])
    out_a, _ = stop(a)
    out_b, _ = stop(b)
    file_a = [ln.split("file: ")[1] for ln in out_a.splitlines() if ln.startswith("file: ")]
    file_b = [ln.split("file: ")[1] for ln in out_b.splitlines() if ln.startswith("file: ")]
    assert file_a and file_b and file_a != file_b
    assert len(list((tmp_path / "captures").glob("*.mcap"))) == 2


def test_unique_names_in_the_same_microsecond(tmp_path: Path) -> None:
    from analyzer.capture.writer import CaptureWriter

    w1 = CaptureWriter(tmp_path / "same.mcap", {}, unique=True)
    w2 = CaptureWriter(tmp_path / "same.mcap", {}, unique=True)
    w1.close()
    w2.close()
    assert w1.paths != w2.paths and all(p.exists() for p in w1.paths + w2.paths)


# ------------------------------------------------------------------------------------------------ close


def _backlog_writer(path: Path, n: int, **kw: object) -> object:
    from analyzer.capture.writer import CaptureWriter
    from analyzer.protocol.framer import LineFramer

    messages: list[str] = []
    w = CaptureWriter(path, {"listen": "x", "upstream": "y"}, on_error=messages.append, queue_size=10 ** 7,
                      queue_bytes=1 << 40, **kw)  # type: ignore[arg-type]
    (line,) = LineFramer().feed(b"{topic: GetRobotPose, id: 12345, data: {robot_name: robot1}}\r\n")
    for i in range(n):
        w.submit(LineRecord(1, Direction.CLIENT, i, line))
    w.messages = messages  # type: ignore[attr-defined]
    return w


def test_close_waits_while_the_writer_makes_progress(tmp_path: Path) -> None:
    """The old close gave up after 30 s whatever the backlog; now only a writer that stops moving is given up
    on. A backlog that takes longer than the stall limit still finishes."""
    w = _backlog_writer(tmp_path / "big.mcap", 150_000, stall_seconds=0.5)
    t0 = time.monotonic()
    w.close()  # type: ignore[attr-defined]
    assert time.monotonic() - t0 > 0.5  # took longer than the stall limit, and was not cut short
    assert w.messages == [] and w.records_written == 150_000  # type: ignore[attr-defined]
    records, report = capture_records(tmp_path / "big.mcap")
    assert len(records) == 150_000 and not report.incomplete


def test_close_gives_up_at_a_second_signal_saying_how_much_was_written(tmp_path: Path) -> None:
    w = _backlog_writer(tmp_path / "cut.mcap", 300_000)
    threading.Timer(0.3, w.abandon).start()  # type: ignore[attr-defined]
    w.close()  # type: ignore[attr-defined]
    (msg,) = w.messages  # type: ignore[attr-defined]
    assert "gave up at a second signal" in msg and "records" in msg and "still queued" in msg
