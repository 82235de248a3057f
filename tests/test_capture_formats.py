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


def test_v2_loads_with_its_cell_attachment(tmp_path: Path) -> None:
    from analyzer.capture.attachments import extract_cell, read_attachments
    from analyzer.cell import load_cell

    path = FORMATS / "v2.mcap"
    report = ReadReport()
    recs = list(read_records([path], report))
    assert not report.incomplete
    assert read_metadata([path])[0]["format_version"] == "2"
    lines = [r for r in recs if isinstance(r, LineRecord)]
    assert [r.line.wire for r in lines] == [b"{topic: GetMode, id: 1}\r\n",
                                            b"{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}\r\n"]
    names = [(a.name, a.media_type) for a in read_attachments(path)]
    assert names == [("cell/cell.yaml", "application/x-rapidplan-cell+yaml"), ("cell/arm6.urdf", "application/xml")]
    cell = extract_cell([path], tmp_path)
    assert cell == tmp_path.resolve() / "cell.yaml"
    assert list(load_cell(cell).robots) == ["robot1"]
    assert read_attachments(FORMATS / "v1.mcap") == [] and extract_cell([FORMATS / "v1.mcap"], tmp_path / "x") is None
