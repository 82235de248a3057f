"""The capture writer and reader: round trip, gaps, rotation, damaged files, cross-check with mcap's reader."""

from __future__ import annotations

import os
import random
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from analyzer.capture import (
    CaptureError,
    CaptureWriter,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    ReadReport,
    check_writable,
    read_metadata,
    read_records,
    resolve_capture_paths,
)
from analyzer.capture.format import FORMAT_VERSION, TOPIC_LINES, TOPIC_LOG
from analyzer.protocol.framer import LineFramer, Terminator


def _records(seed: int = 1, n_chunks: int = 50) -> list:
    rng = random.Random(seed)
    out: list = [ConnectionEvent(1, 1_000, ConnectionEventKind.OPEN, "127.0.0.1:5000", "127.0.0.1:9000")]
    framers = {d: LineFramer() for d in Direction}
    t = 2_000
    for _ in range(n_chunks):
        d = rng.choice(list(Direction))
        chunk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        for line in framers[d].feed(chunk):
            out.append(LineRecord(1, d, t, line))
        t += 1
    for d in Direction:
        for line in framers[d].close():
            out.append(LineRecord(1, d, t, line))
    out.append(ConnectionEvent(1, t + 1, ConnectionEventKind.CLOSE, "127.0.0.1:5000", "127.0.0.1:9000",
                               ClosedBy.CLIENT, "eof"))
    return out


def _write(path: Path, records: list, **kw) -> CaptureWriter:
    w = CaptureWriter(path, {"listen": "127.0.0.1:1", "upstream": "127.0.0.1:2"}, **kw)
    for r in records:
        w.submit(r)
    w.close()
    return w


def test_round_trip_exact(tmp_path: Path) -> None:
    recs = _records()
    w = _write(tmp_path / "a.mcap", recs)
    assert w.error is None
    report = ReadReport()
    back = list(read_records([tmp_path / "a.mcap"], report))
    assert back == recs
    assert not report.incomplete
    meta = read_metadata([tmp_path / "a.mcap"])[0]
    assert meta["listen"] == "127.0.0.1:1" and meta["format_version"] == FORMAT_VERSION and meta["part"] == "1"
    assert {"tool_version", "api_version", "upstream", "start_time"} <= meta.keys()


def test_mcap_library_reads_it(tmp_path: Path) -> None:
    recs = _records()
    _write(tmp_path / "a.mcap", recs)
    with open(tmp_path / "a.mcap", "rb") as f:
        reader = make_reader(f)
        header = reader.get_header()
        assert header.profile == "rapidplan-analyzer" and header.library.startswith("rapidplan-analyzer")
        summary = reader.get_summary()
        assert summary is not None
        topics = {c.topic: c for c in summary.channels.values()}
        assert summary.schemas[topics[TOPIC_LOG].schema_id].name == "foxglove.Log"
        assert all(s.encoding == "jsonschema" for s in summary.schemas.values())
        n_lines = sum(1 for _ in reader.iter_messages(topics=[TOPIC_LINES]))
    assert n_lines == sum(isinstance(r, LineRecord) for r in recs)


def test_queue_overflow_writes_gap(tmp_path: Path) -> None:
    recs = [r for r in _records(n_chunks=400) if isinstance(r, LineRecord)]
    w = CaptureWriter(tmp_path / "g.mcap", {}, queue_size=5)
    for r in recs:  # faster than the thread drains: most are dropped
        w.submit(r)
    w.close()
    back = list(read_records([tmp_path / "g.mcap"]))
    gaps = [r for r in back if isinstance(r, GapRecord)]
    lines = [r for r in back if isinstance(r, LineRecord)]
    assert gaps, "an overflow must leave a gap record"
    assert len(lines) + sum(g.lines_lost for g in gaps) == len(recs)
    assert w.stats.lines_lost == sum(g.lines_lost for g in gaps)


def test_chunks_that_overflow_the_queue_leave_only_whole_sent_lines_in_the_file(tmp_path: Path) -> None:
    """What the proxy submits (chunks, cut anywhere) through a queue too small for them, written and read back:
    every line in the file is a line that was sent, at its index on the wire; the gaps count the rest."""
    from analyzer.protocol.records import ChunkRecord

    rng = random.Random(5)
    sent = [b"{topic: GetMode, id: %d}" % i for i in range(3000)]
    wire = b"".join(x + b"\r\n" for x in sent)
    w = CaptureWriter(tmp_path / "c.mcap", {}, queue_size=5)
    w.submit(ConnectionEvent(1, 1, ConnectionEventKind.OPEN, "c", "u"))
    pos, t = 0, 2
    while pos < len(wire):  # faster than the writer's thread drains: most are dropped
        n = rng.randint(1, 90)
        w.submit(ChunkRecord(1, Direction.CLIENT, t, wire[pos:pos + n]))
        pos, t = pos + n, t + 1
    w.submit(ChunkRecord(1, Direction.CLIENT, t, b""))
    w.submit(ConnectionEvent(1, t, ConnectionEventKind.CLOSE, "c", "u", ClosedBy.CLIENT, "eof"))
    w.close()
    back = list(read_records([tmp_path / "c.mcap"]))
    gaps = [r for r in back if isinstance(r, GapRecord)]
    lines = [r for r in back if isinstance(r, LineRecord)]
    assert gaps and lines
    assert all(r.line.data == sent[r.line.index - 1] and r.line.terminator is Terminator.CRLF for r in lines)
    assert len(lines) + sum(g.lines_lost for g in gaps) == len(sent)
    assert sum(len(r.line.wire) for r in lines) + sum(g.bytes_lost for g in gaps) == len(wire)


def test_rotation_by_size_reads_as_one_session(tmp_path: Path) -> None:
    recs = _records(n_chunks=3000)
    w = CaptureWriter(tmp_path / "s.mcap", {}, rotate_bytes=20_000, flush_interval=0.0)
    for i, r in enumerate(recs):
        w.submit(r)
        if i % 50 == 0:
            time.sleep(0.002)
    w.close()
    assert len(w.paths) >= 2 and w.paths[0].name == "s-001.mcap"
    paths = resolve_capture_paths(str(tmp_path / "s-*.mcap"))
    assert paths == w.paths
    assert resolve_capture_paths(str(tmp_path)) == w.paths
    assert list(read_records(paths)) == recs
    assert [m["part"] for m in read_metadata(paths)] == [str(i + 1) for i in range(len(paths))]


def test_truncated_file_recovers_prefix(tmp_path: Path) -> None:
    recs = _records(n_chunks=2000)
    path = tmp_path / "t.mcap"
    w = CaptureWriter(path, {}, flush_interval=0.0)
    half = len(recs) // 2
    for r in recs[:half]:
        w.submit(r)
    time.sleep(0.3)  # written and flushed as chunks
    size_mid = os.path.getsize(path)
    for r in recs[half:]:
        w.submit(r)
    w.close()
    data = path.read_bytes()
    for cut in (size_mid, size_mid + 7, size_mid + 5000):
        p = tmp_path / f"cut{cut}.mcap"
        p.write_bytes(data[:cut])
        report = ReadReport()
        back = list(read_records([p], report))
        assert report.incomplete and report.problems
        assert back == recs[: len(back)]
        assert len(back) >= half
    p = tmp_path / "nofooter.mcap"
    p.write_bytes(data[:-30])  # summary damaged but the data section ended: everything is there
    assert list(read_records([p])) == recs


def test_unwritable_path(tmp_path: Path) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(CaptureError, match="cannot"):
        check_writable(blocker / "sub" / "x.mcap")
    with pytest.raises(CaptureError):
        CaptureWriter(blocker / "x.mcap", {})
    with pytest.raises(CaptureError, match="disk full"):
        check_writable(tmp_path / "x.mcap", min_free_bytes=1 << 60)


def test_resolve_errors(tmp_path: Path) -> None:
    with pytest.raises(CaptureError, match="no such"):
        resolve_capture_paths(str(tmp_path / "nope.mcap"))
    with pytest.raises(CaptureError, match=r"no \.mcap"):
        resolve_capture_paths(str(tmp_path))
    with pytest.raises(CaptureError, match="matches"):
        resolve_capture_paths(str(tmp_path / "*.mcap"))
    (tmp_path / "bad.mcap").write_bytes(b"hello world")
    with pytest.raises(CaptureError, match="not an MCAP"):
        read_metadata([tmp_path / "bad.mcap"])


def test_attachments_go_into_every_rotated_file(tmp_path: Path) -> None:
    from analyzer.capture.attachments import read_attachments

    w = CaptureWriter(tmp_path / "r.mcap", {"listen": "a:1", "upstream": "b:2"}, rotate_bytes=4096,
                      flush_interval=0.01)
    w.add_attachment("cell/cell.yaml", "application/x-rapidplan-cell+yaml", b"units: {length: mm}\n")
    framer = LineFramer()
    for i in range(400):
        for line in framer.feed(f"{{topic: GetMode, id: {i}, data: {{pad: {'x' * 40}}}}}\r\n".encode()):
            w.submit(LineRecord(1, Direction.CLIENT, 1_000 + i, line))
        if i % 50 == 0:
            time.sleep(0.03)
    w.close()
    assert w.error is None and len(w.paths) >= 2
    for p in w.paths:
        atts = read_attachments(p)
        assert [(a.name, a.data) for a in atts] == [("cell/cell.yaml", b"units: {length: mm}\n")], p
    back = [r for r in read_records(w.paths) if isinstance(r, LineRecord)]
    assert len(back) == 400  # attachments are not records


def test_extract_cell_stays_inside_its_directory(tmp_path: Path) -> None:
    from analyzer.capture.attachments import extract_cell
    from analyzer.capture.format import MEDIA_CELL

    w = CaptureWriter(tmp_path / "a.mcap", {"listen": "a:1", "upstream": "b:2"})
    w.add_attachment("cell/cell.yaml", MEDIA_CELL, b"x: 1\n")
    w.add_attachment("cell/../../evil.txt", "text/plain", b"no")
    w.add_attachment("cell/meshes/part.stl", "model/stl", b"solid")
    w.close()
    dest = tmp_path / "out" / "cell"
    assert extract_cell([tmp_path / "a.mcap"], dest) == dest.resolve() / "cell.yaml"
    assert (dest / "meshes" / "part.stl").read_bytes() == b"solid"
    assert not (tmp_path / "evil.txt").exists() and not (tmp_path / "out" / "evil.txt").exists()


def test_a_full_queue_is_said_once_when_it_starts_dropping_and_once_when_it_caught_up(tmp_path: Path) -> None:
    recs = [r for r in _records(n_chunks=400) if isinstance(r, LineRecord)]
    said: list[tuple[str, bool]] = []
    w = CaptureWriter(tmp_path / "b.mcap", {}, queue_size=20)
    w.on_behind = lambda message, dropping: said.append((message, dropping))
    for r in recs[:-1]:  # faster than the thread drains: it drops, and says so once
        w.submit(r)
    deadline = time.monotonic() + 30
    while w.backlog()[0] and time.monotonic() < deadline:
        time.sleep(0.01)
    w.submit(recs[-1])  # room again: the gap record goes in, and the recorder has caught up
    w.close()
    assert [d for _, d in said] == [True, False]
    assert "RECORDER BEHIND" in said[0][0] and "NOT recorded" in said[0][0] and "still forwarding" in said[0][0]
    assert "caught up" in said[1][0]
    gaps = [r for r in read_records([tmp_path / "b.mcap"]) if isinstance(r, GapRecord)]
    assert sum(g.lines_lost for g in gaps) == w.stats.lines_lost > 0
