"""Every released capture format version still loads (golden files in captures/formats/)."""

from __future__ import annotations

from pathlib import Path

from analyzer.capture import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    ReadReport,
    read_metadata,
    read_records,
)

FORMATS = Path(__file__).resolve().parent.parent / "captures" / "formats"


def test_v1_loads() -> None:
    path = FORMATS / "v1.mcap"
    report = ReadReport()
    recs = list(read_records([path], report))
    assert not report.incomplete
    meta = read_metadata([path])[0]
    assert meta["format_version"] == "1" and meta["listen"] == "127.0.0.1:6000" and meta["part"] == "1"
    lines = [r for r in recs if isinstance(r, LineRecord)]
    client = b"".join(r.line.wire for r in lines if r.direction is Direction.CLIENT)
    assert client == b"{topic: GetMode, id: 1}\r\n{topic: Move, id: 2, data: {robot_name: r1, target: home}}\n\xff\x00bad\r"
    assert [r.line.terminator.label for r in lines if r.direction is Direction.CLIENT] == ["crlf", "lf", "cr"]
    events = [r for r in recs if isinstance(r, ConnectionEvent)]
    assert [e.kind for e in events] == [ConnectionEventKind.OPEN, ConnectionEventKind.CLOSE,
                                        ConnectionEventKind.REFUSED]
    assert events[1].closed_by is ClosedBy.CLIENT
    gaps = [r for r in recs if isinstance(r, GapRecord)]
    assert gaps == [GapRecord(1, Direction.CONTROLLER, gaps[0].time_ns, 3, 120, "recorder queue full")]
