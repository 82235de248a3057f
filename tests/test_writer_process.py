"""The recorder's writer in its own process: every record arrives exactly, refusals are one line, and either
process dying leaves a readable capture (the other one says so, or finishes the file)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from analyzer.capture import ReadReport, read_records
from analyzer.capture.codec import pack, unpack
from analyzer.capture.format import CaptureError
from analyzer.capture.writerprocess import WriterProcess
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
)

ROOT = Path(__file__).resolve().parents[1]
T0 = 1_700_000_000_000_000_000


def _session(n: int) -> list[object]:
    recs: list[object] = [ConnectionEvent(1, T0, ConnectionEventKind.OPEN, "10.0.0.5:40000", "10.0.0.9:9999")]
    for i in range(1, n + 1):
        term = list(Terminator)[i % len(Terminator)]
        data = b"{topic: GetMode, id: %d}" % i if i % 13 else bytes(range(256)) * 3  # binary too
        recs.append(LineRecord(1, Direction.CLIENT if i % 2 else Direction.CONTROLLER, T0 + i,
                               Line(i, data, term, i % 7 == 0, i % 5 != 0, 65536 * (i % 3))))
    recs.append(GapRecord(1, Direction.CLIENT, T0 + n + 1, 3, 40, "recorder queue full"))
    recs.append(ConnectionEvent(1, T0 + n + 2, ConnectionEventKind.CLOSE, "10.0.0.5:40000", "10.0.0.9:9999",
                                ClosedBy.CLIENT, "eof"))
    return recs


def test_the_pipe_encoding_round_trips_every_record_exactly() -> None:
    recs = _session(500)
    assert unpack(pack(recs)) == recs
    assert unpack(pack([])) == []


def test_a_session_written_from_the_child_reads_back_exactly(tmp_path: Path) -> None:
    recs = _session(3000)
    out = tmp_path / "c.mcap"
    w = WriterProcess(out, {"listen": "a:1", "upstream": "b:2"})
    w.add_attachment("cell.yaml", "text/yaml", b"robots: []\n")
    for r in recs:
        w.submit(r)  # type: ignore[arg-type]
    w.close()
    assert w.error is None and w.paths == [out]
    assert w.stats.lines[Direction.CLIENT] == 1500 and w.stats.gaps == 1 and w.stats.lines_lost == 3
    report = ReadReport()
    assert list(read_records([out], report)) == recs
    assert not report.incomplete and not report.problems


def test_an_existing_file_is_refused_in_one_line(tmp_path: Path) -> None:
    out = tmp_path / "c.mcap"
    out.write_bytes(b"precious")
    with pytest.raises(CaptureError, match="exists: refusing to overwrite"):
        WriterProcess(out, {})
    assert out.read_bytes() == b"precious"


def test_a_dead_recorder_process_is_said_once_and_submit_goes_on(tmp_path: Path) -> None:
    errors: list[str] = []
    out = tmp_path / "c.mcap"
    w = WriterProcess(out, {}, on_error=errors.append)
    recs = _session(200)
    for r in recs[:100]:
        w.submit(r)  # type: ignore[arg-type]
    time.sleep(0.3)
    w._proc.kill()
    deadline = time.monotonic() + 10
    while not errors and time.monotonic() < deadline:
        w.submit(recs[100])  # type: ignore[arg-type]
        time.sleep(0.05)
    for r in recs[101:]:
        w.submit(r)  # never raises, never blocks
    w.close(timeout=10)
    assert len(errors) == 1 and "recorder process ended" in errors[0] and "still forwarding" in errors[0]
    list(read_records([out], ReadReport()))  # readable (up to its last chunk), no exception


CHILD = """
import os, signal, sys, time
from analyzer.capture.writerprocess import WriterProcess
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.records import Direction, LineRecord
if __name__ == "__main__":
    w = WriterProcess(sys.argv[1], {})
    for i in range(1, 1001):
        w.submit(LineRecord(1, Direction.CLIENT, 1 + i, Line(i, b"{topic: GetMode}", Terminator.CRLF)))
    time.sleep(1.0)  # everything is in the child's hands
    os.kill(os.getpid(), signal.SIGKILL)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL")
def test_when_the_proxy_process_dies_the_child_finishes_the_file(tmp_path: Path) -> None:
    out = tmp_path / "c.mcap"
    script = tmp_path / "kill_me.py"
    script.write_text(CHILD)
    proc = subprocess.run([sys.executable, str(script), str(out)], cwd=ROOT, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == -signal.SIGKILL
    deadline = time.monotonic() + 30
    while True:  # the orphaned child sees its pipe close and writes the summary
        report = ReadReport()
        recs = list(read_records([out], report)) if out.exists() else []
        if (out.exists() and not report.incomplete) or time.monotonic() > deadline:
            break
        time.sleep(0.2)
    assert not report.incomplete, report
    assert len(recs) == 1000
