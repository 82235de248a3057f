"""Scripted conversations as capture records: for tests, golden captures and benchmarks.

    s = Script()
    s.open(1).client(1, "{topic: GetMode, id: 1}").controller(1, "{topic: GetMode, type: Response, id: 1}")
    s.close(1, by="client")
    write_capture(path, s.records)     # a real MCAP file through the real CaptureWriter

Lines are framed by the real `LineFramer`: a text line gets CRLF unless it already ends in a terminator (pass
bytes for exact control), so oversize and piece handling are the product's own.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from analyzer.capture.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)
from analyzer.capture.writer import CaptureWriter
from analyzer.protocol.framer import LineFramer

T0 = 1_700_000_000_000_000_000
UPSTREAM = "127.0.0.1:9999"


class Script:
    def __init__(self, t0: int = T0, step_s: float = 0.001) -> None:
        self.t = t0
        self.step = int(step_s * 1e9)
        self.records: list[Record] = []
        self._framers: dict[tuple[int, Direction], LineFramer] = {}
        self._clients: dict[int, str] = {}

    def wait(self, seconds: float) -> Script:
        self.t += int(seconds * 1e9)
        return self

    def _tick(self, after: float | None) -> int:
        self.t += self.step if after is None else int(after * 1e9)
        return self.t

    def open(self, conn: int, client: str | None = None, after: float | None = None) -> Script:
        c = client or f"10.0.0.{conn}:{50000 + conn}"
        self._clients[conn] = c
        self.records.append(ConnectionEvent(conn, self._tick(after), ConnectionEventKind.OPEN, c, UPSTREAM))
        return self

    def send(self, conn: int, direction: Direction, line: str | bytes, after: float | None = None) -> Script:
        data = line.encode("latin-1") if isinstance(line, str) else line
        if isinstance(line, str) and not data.endswith((b"\n", b"\r")):
            data += b"\r\n"
        fr = self._framers.setdefault((conn, direction), LineFramer())
        t = self._tick(after)
        for ln in fr.feed(data):
            self.records.append(LineRecord(conn, direction, t, ln))
        return self

    def client(self, conn: int, line: str | bytes, after: float | None = None) -> Script:
        return self.send(conn, Direction.CLIENT, line, after)

    def controller(self, conn: int, line: str | bytes, after: float | None = None) -> Script:
        return self.send(conn, Direction.CONTROLLER, line, after)

    def conversation(self, conn: int, steps: Iterable[dict[str, Any]]) -> Script:
        """A catalog example: [{dir: client|controller, line: ...}, ...]."""
        for st in steps:
            self.send(conn, Direction(st["dir"]), str(st["line"]))
        return self

    def close(self, conn: int, by: str | None = "client", reason: str = "eof", after: float | None = None) -> Script:
        t = self._tick(after)
        for (c, d), fr in list(self._framers.items()):
            if c == conn:
                for ln in fr.close():
                    self.records.append(LineRecord(c, d, t, ln))
                del self._framers[(c, d)]
        self.records.append(ConnectionEvent(conn, t, ConnectionEventKind.CLOSE, self._clients.get(conn, "?:0"),
                                            UPSTREAM, ClosedBy(by) if by else None, reason))
        return self

    def error(self, conn: int, reason: str = "reset", by: str = "controller") -> Script:
        self.records.append(ConnectionEvent(conn, self._tick(None), ConnectionEventKind.ERROR,
                                            self._clients.get(conn, "?:0"), UPSTREAM, ClosedBy(by), reason))
        return self

    def gap(self, conn: int, direction: Direction | None, lines: int = 10, nbytes: int = 800) -> Script:
        self.records.append(GapRecord(conn, direction, self._tick(None), lines, nbytes, "recorder queue full"))
        return self


def write_capture(path: Path | str, records: Iterable[Record], **meta: str) -> Path:
    """Write records through the real CaptureWriter (a queue big enough that nothing is dropped)."""
    w = CaptureWriter(path, {"listen": "127.0.0.1:0", "upstream": UPSTREAM, **meta}, queue_size=10_000_000,
                      queue_bytes=1 << 40, foxglove_log=False)
    for r in records:
        w.submit(r)
    w.close()
    if w.error:
        raise RuntimeError(w.error)
    return Path(path)
