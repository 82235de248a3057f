"""Generate captures/formats/v1.mcap: a small deterministic capture of format v1 (run once per format version)."""
from pathlib import Path

from analyzer.capture import (
    CaptureWriter,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
)
from analyzer.protocol.framer import LineFramer

T = 1_700_000_000_000_000_000
out = Path("captures/formats/v1.mcap")
w = CaptureWriter(out, {"listen": "127.0.0.1:6000", "upstream": "127.0.0.1:9000", "session_start": "2023-11-14T22:13:20.000Z"})
w.submit(ConnectionEvent(1, T, ConnectionEventKind.OPEN, "127.0.0.1:50000", "127.0.0.1:9000"))
fc, fr = LineFramer(), LineFramer()
t = T
for chunk, d in [(b"{topic: GetMode, id: 1}\r\n", Direction.CLIENT), (b"GetMode,0,CONFIG\r\n", Direction.CONTROLLER),
                 (b"{topic: Move, id: 2, data: {robot_name: r1, target: home}}\n\xff\x00bad\r", Direction.CLIENT),
                 (b"{topic: Move, type: Response, id: 2, data: {seq: 1}}\r\n", Direction.CONTROLLER)]:
    t += 1_000_000
    for line in (fc if d is Direction.CLIENT else fr).feed(chunk):
        w.submit(LineRecord(1, d, t, line))
t += 1_000_000
for line in fc.close():
    w.submit(LineRecord(1, Direction.CLIENT, t, line))
w.submit(GapRecord(1, Direction.CONTROLLER, t, 3, 120, "recorder queue full"))
w.submit(ConnectionEvent(1, t + 1, ConnectionEventKind.CLOSE, "127.0.0.1:50000", "127.0.0.1:9000", ClosedBy.CLIENT, "eof"))
w.submit(ConnectionEvent(2, t + 2, ConnectionEventKind.REFUSED, "127.0.0.1:50001", "127.0.0.1:9000", ClosedBy.CONTROLLER, "Connection refused"))
w.close()
print(out, out.stat().st_size)
