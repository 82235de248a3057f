"""`rapidplan-analyzer record/info/export` as subprocesses against a threaded echo peer."""

from __future__ import annotations

import signal
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from analyzer.capture import ConnectionEventKind, Direction, LineRecord, ReadReport, read_records
from tests.processes import ENV, free_port, spawn, wait_listening


@pytest.fixture
def echo_port() -> Iterator[int]:
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    stop = threading.Event()

    def serve(conn: socket.socket) -> None:
        with conn:
            while data := conn.recv(65536):
                conn.sendall(data)

    def accept() -> None:
        srv.settimeout(0.1)
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
            except TimeoutError:
                continue
            threading.Thread(target=serve, args=(conn,), daemon=True).start()

    t = threading.Thread(target=accept, daemon=True)
    t.start()
    yield srv.getsockname()[1]
    stop.set()
    t.join()
    srv.close()


def _start(tmp: Path, up: int, *extra: str, env: dict[str, str] | None = None) -> tuple[subprocess.Popen[str], int]:
    port = free_port()
    proc = spawn("record", "--listen", f"127.0.0.1:{port}", "--upstream", f"127.0.0.1:{up}", "--no-live", *extra,
                 cwd=tmp, text=True, env=env)
    wait_listening(port, proc, timeout=10)
    return proc, port


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], cwd=cwd, capture_output=True, timeout=30,
                          env=ENV)


def test_sigterm_finishes_cleanly_and_export_raw_is_exact(tmp_path: Path, echo_port: int) -> None:
    proc, port = _start(tmp_path, echo_port, "--out", "cap.mcap")
    sent = b"{topic: GetMode, id: 1}\r\n{topic: Move, id: 2, data: {target: home}}\n\xff\x00garbage\r\r\n" * 50
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.sendall(sent)
        got = b""
        while len(got) < len(sent):
            got += s.recv(65536)
    assert got == sent
    proc.send_signal(signal.SIGTERM)
    out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "connections: 2" in out and "file: cap.mcap" in out  # 1 = the readiness probe
    report = ReadReport()
    recs = list(read_records([tmp_path / "cap.mcap"], report))
    assert not report.incomplete
    assert any(getattr(r, "kind", None) is ConnectionEventKind.CLOSE for r in recs)
    res = _cli("export", "cap.mcap", "--raw", "--connection", "2", "--direction", "client", "-o", "c.bin",
               cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "c.bin").read_bytes() == sent
    res = _cli("export", "cap.mcap", "--raw", "--connection", "2", "--direction", "controller", cwd=tmp_path)
    assert res.stdout == sent
    res = _cli("info", "cap.mcap", cwd=tmp_path)
    assert res.returncode == 0 and b"client:GetMode" in res.stdout and b"connections: 2" in res.stdout
    res = _cli("export", "cap.mcap", "-o", "t.csv", cwd=tmp_path)
    assert res.returncode == 0 and (tmp_path / "t.lines.csv").exists()


@pytest.mark.parametrize("recorder", ["process", "thread"])
def test_sigkill_leaves_a_readable_capture(tmp_path: Path, echo_port: int, recorder: str) -> None:
    """The writer's own process (the default) outlives a killed proxy and finishes the file; a writer thread
    (RAPIDPLAN_RECORDER=thread) dies with it, and the file reads up to its last chunk."""
    proc, port = _start(tmp_path, echo_port, "--out", "k.mcap", env={"RAPIDPLAN_RECORDER": recorder})
    lines = [f"{{topic: GetMode, id: {i}}}\r\n".encode() for i in range(200)]
    with socket.create_connection(("127.0.0.1", port)) as s:
        for ln in lines:
            s.sendall(ln)
            assert s.recv(100) == ln
        time.sleep(1.3)  # older than the last flush
        s.sendall(b"{topic: late}\r\n")
        s.recv(100)
        proc.kill()
        proc.wait(5)
    deadline = time.monotonic() + (20 if recorder == "process" else 0)
    while True:
        report = ReadReport()
        recs = [r for r in read_records([tmp_path / "k.mcap"], report) if isinstance(r, LineRecord)]
        if not report.incomplete or time.monotonic() >= deadline:
            break
        time.sleep(0.2)
    assert report.incomplete is (recorder == "thread")
    client = [r.line.wire for r in recs if r.direction is Direction.CLIENT and r.connection == 2]
    assert client[:200] == lines


def test_unwritable_output_fails_at_start(tmp_path: Path) -> None:
    (tmp_path / "blocker").write_text("x")
    res = _cli("record", "--listen", f"127.0.0.1:{free_port()}", "--upstream", "127.0.0.1:1", "--no-live",
               "--out", "blocker/x.mcap", cwd=tmp_path)
    assert res.returncode == 2
    err = res.stderr.decode().strip()
    assert len(err.splitlines()) == 1 and "blocker" in err and "Traceback" not in err


def test_rotation_by_size_one_session(tmp_path: Path, echo_port: int) -> None:
    proc, port = _start(tmp_path, echo_port, "--out", "r.mcap", "--rotate-size", "0.02")
    payload = b"".join(f"{{topic: Move, id: {i}, data: {{target: t{i * 7919 % 10007}}}}}\r\n".encode()
                       for i in range(4000))
    with socket.create_connection(("127.0.0.1", port)) as s:
        for k in range(0, len(payload), 20000):
            s.sendall(payload[k : k + 20000])
            time.sleep(0.6)
        got = b""
        while len(got) < len(payload):
            got += s.recv(65536)
    proc.send_signal(signal.SIGINT)
    _out, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    files = sorted(tmp_path.glob("r-*.mcap"))
    assert len(files) >= 2 and files[0].name == "r-001.mcap"
    recs = list(read_records(files))
    client = b"".join(r.line.wire for r in recs
                      if isinstance(r, LineRecord) and r.connection == 2 and r.direction is Direction.CLIENT)
    assert client == payload
    res = _cli("info", str(tmp_path / "r-*.mcap"), cwd=tmp_path)
    assert res.returncode == 0 and b"client\xe2\x86\x92controller 4000" in res.stdout


def test_export_raw_of_a_connection_that_is_not_there(tmp_path: Path) -> None:
    """Not an empty file and exit 0 (which reads as 'that side sent nothing'): one line and exit 2."""
    import subprocess
    import sys

    golden = Path(__file__).resolve().parents[1] / "captures" / "golden" / "clean.mcap"
    out = tmp_path / "raw.bin"
    r = subprocess.run([sys.executable, "-m", "analyzer", "export", str(golden), "--raw", "--connection", "99",
                        "-o", str(out)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "no connection 99" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_record_cell_is_stored_and_used_by_check_and_report(tmp_path: Path, echo_port: int) -> None:
    from analyzer.cell import demo_cell_path

    proc, port = _start(tmp_path, echo_port, "--out", "cap.mcap", "--cell", str(demo_cell_path()))
    with socket.create_connection(("127.0.0.1", port)) as s:
        s.sendall(b"{topic: GetMode, id: 1}\r\n")
        assert s.recv(100)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=10)
    assert proc.returncode == 0, err
    assert "cell model cell.yaml (sha256:" in err and "2 files) stored in the capture" in err
    res = _cli("check", "cap.mcap", "--format", "json", cwd=tmp_path)
    assert b"using the cell model stored in the capture: cell.yaml (sha256:" in res.stderr
    assert res.stdout.startswith(b"{")  # the note goes to stderr; stdout stays the JSON contract
    res = _cli("report", "cap.mcap", "-o", "r.html", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    page = (tmp_path / "r.html").read_text("utf-8")
    assert "(stored in the capture)" in page and "the capture carries it, no --cell needed" in page
    res = _cli("info", "cap.mcap", cwd=tmp_path)
    assert b"attachments: 2" in res.stdout and b"cell/cell.yaml  application/x-rapidplan-cell+yaml" in res.stdout
