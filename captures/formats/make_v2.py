"""Generate captures/formats/v2.mcap: a small deterministic capture of format v2, which adds MCAP attachments
(the demo cell model, as `record --cell` stores it). Run once per format version."""
from pathlib import Path

from analyzer.capture import (
    CaptureWriter,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
)
from analyzer.capture.attachments import cell_attachments
from analyzer.cell import load_cell
from analyzer.cell.bundle import bundle_of
from analyzer.protocol.framer import LineFramer

T = 1_700_000_000_000_000_000
out = Path("captures/formats/v2.mcap")
w = CaptureWriter(out, {"listen": "127.0.0.1:6000", "upstream": "127.0.0.1:9000", "session_start": "2023-11-14T22:13:20.000Z"})
b = bundle_of(load_cell())
for a in cell_attachments(b.files, b.cell):
    w.add_attachment(a.name, a.media_type, a.data)
w.submit(ConnectionEvent(1, T, ConnectionEventKind.OPEN, "127.0.0.1:50000", "127.0.0.1:9000"))
fc, fr = LineFramer(), LineFramer()
t = T
for chunk, d in [(b"{topic: GetMode, id: 1}\r\n", Direction.CLIENT),
                 (b"{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}\r\n", Direction.CONTROLLER)]:
    t += 1_000_000
    for line in (fc if d is Direction.CLIENT else fr).feed(chunk):
        w.submit(LineRecord(1, d, t, line))
w.submit(ConnectionEvent(1, t + 1, ConnectionEventKind.CLOSE, "127.0.0.1:50000", "127.0.0.1:9000", ClosedBy.CLIENT, "eof"))
w.close()
print(out, out.stat().st_size, b.digest)
