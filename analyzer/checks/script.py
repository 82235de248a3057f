"""Scripted conversations as capture records: for tests, golden captures and benchmarks.

    s = Script()
    s.open(1).client(1, "{topic: GetMode, id: 1}").controller(1, "{topic: GetMode, type: Response, id: 1}")
    s.close(1, by="client")
    write_capture(path, s.records)     # a real MCAP file through the real CaptureWriter

Lines are framed by the real `LineFramer`: a text line gets CRLF unless it already ends in a terminator (pass
bytes for exact control), so oversize and piece handling are the product's own.

`Script.play` runs a catalog example (the step format is described in the header of rules/catalog.yaml):
    s = Script().play(meta.bad).end()
    path = write_capture(path, s.records, killed_at=s.killed_at)
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from analyzer.capture.writer import CaptureWriter
from analyzer.protocol.framer import LineFramer
from analyzer.protocol.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)

T0 = 1_700_000_000_000_000_000
UPSTREAM = "127.0.0.1:9999"

# The keys each kind of catalog example step may carry (the first one names the kind).
_LINE_KEYS = frozenset({"dir", "line", "conn", "after"})
_EVENT_KEYS = {
    "open": frozenset({"event", "conn", "client", "after"}),
    "close": frozenset({"event", "conn", "by", "reason", "after"}),
    "reset": frozenset({"event", "conn", "by", "after"}),
    "gap": frozenset({"event", "conn", "dir", "lines", "after"}),
    "recorder-killed": frozenset({"event", "after"}),
}
END_WAIT_S = 10.0  # after an example's last step: longer than every reply timeout, so what is missing shows


class StepError(ValueError):
    """A catalog example step that is not in the example format."""


class Script:
    def __init__(self, t0: int = T0, step_s: float = 0.001) -> None:
        self.t = t0
        self.step = int(step_s * 1e9)
        self.records: list[Record] = []
        self._framers: dict[tuple[int, Direction], LineFramer] = {}
        self._clients: dict[int, str] = {}
        self._open: set[int] = set()
        self._closed: set[int] = set()
        self.killed_at: int | None = None  # records from here on never reached the file (recorder-killed)

    def wait(self, seconds: float) -> Script:
        self.t += int(seconds * 1e9)
        return self

    def _tick(self, after: float | None) -> int:
        self.t += self.step if after is None else int(after * 1e9)
        return self.t

    def open(self, conn: int, client: str | None = None, after: float | None = None) -> Script:
        c = client or f"10.0.0.{conn}:{50000 + conn}"
        self._clients[conn] = c
        self._open.add(conn)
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

    def conversation(self, conn: int, steps: Iterable[Mapping[str, Any]]) -> Script:
        """A catalog example's steps, on `conn` unless a step names its own `conn`."""
        return self.play(steps, conn)

    def play(self, steps: Iterable[Mapping[str, Any]], conn: int = 1) -> Script:
        """Play a catalog example (format: header of rules/catalog.yaml); StepError names a malformed step.

        A connection opens at its first step unless an `open` step opened it; `end()` closes what is left."""
        for i, st in enumerate(steps):
            try:
                self._step(st, conn)
            except (KeyError, TypeError, ValueError) as e:
                raise StepError(f"step {i + 1} {dict(st) if isinstance(st, Mapping) else st!r}: {e}") from None
        return self

    def _step(self, st: Mapping[str, Any], default_conn: int) -> None:
        if not isinstance(st, Mapping):
            raise TypeError("a step is a mapping")
        event = st.get("event")
        allowed = _LINE_KEYS if event is None else _EVENT_KEYS.get(str(event))
        if allowed is None:
            raise ValueError(f"unknown event {event!r}; known: {', '.join(_EVENT_KEYS)}")
        extra = set(st) - allowed
        if extra:
            raise ValueError(f"unknown key(s) {', '.join(sorted(extra))}")
        conn = int(st.get("conn", default_conn))
        after = float(st["after"]) if "after" in st else None
        if event in (None, "open") and conn in self._closed:
            raise ValueError(f"connection {conn} is closed")
        if event == "open" and conn in self._open:
            raise ValueError(f"connection {conn} is already open")
        if event is None:
            if not isinstance(st.get("line"), str):
                raise ValueError("a line step needs `line: TEXT`")
            if conn not in self._open:
                self.open(conn)
            self.send(conn, Direction(st["dir"]), st["line"], after)
        elif event == "open":
            self.open(conn, st.get("client"), after)
        elif event == "close":
            self.close(conn, by=str(st.get("by", "client")), reason=str(st.get("reason", "eof")), after=after)
        elif event == "reset":
            by = str(st.get("by", "controller"))
            self.error(conn, "reset", by, after).close(conn, by=by, reason="reset", after=0)
        elif event == "gap":
            d = st.get("dir")
            self.gap(conn, Direction(d) if d is not None else None, int(st.get("lines", 10)), after=after)
        else:  # recorder-killed
            self.wait(after or 0)
            self.killed_at = len(self.records)

    def end(self, wait_s: float = END_WAIT_S) -> Script:
        """An example's end: wait past every reply timeout, then the client closes what is still open."""
        self.wait(wait_s)
        for conn in sorted(self._open):
            self.close(conn)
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
        self._open.discard(conn)
        self._closed.add(conn)
        return self

    def error(self, conn: int, reason: str = "reset", by: str = "controller", after: float | None = None) -> Script:
        self.records.append(ConnectionEvent(conn, self._tick(after), ConnectionEventKind.ERROR,
                                            self._clients.get(conn, "?:0"), UPSTREAM, ClosedBy(by), reason))
        return self

    def gap(self, conn: int, direction: Direction | None, lines: int = 10, nbytes: int | None = None,
            after: float | None = None) -> Script:
        nbytes = lines * 80 if nbytes is None else nbytes
        self.records.append(GapRecord(conn, direction, self._tick(after), lines, nbytes, "recorder queue full"))
        return self


def describe_step(st: Mapping[str, Any]) -> str:
    """One example step as `explain` shows it: `> ` client line, `< ` controller line, `* ` an event."""
    conn = st.get("conn", 1)
    where = f"[conn {conn}] " if conn != 1 else ""
    after = f"   (+{float(st['after']):g} s)" if "after" in st else ""
    event = st.get("event")
    if event is None:
        return f"{where}{'>' if st.get('dir') == 'client' else '<'} {st.get('line')}{after}"
    if event == "open":
        what = f"connection {conn} opens" + (f" from {st['client']}" if st.get("client") else "")
    elif event == "close":
        what = f"connection {conn} closed by the {st.get('by', 'client')} ({st.get('reason', 'eof')})"
    elif event == "reset":
        what = f"connection {conn} reset by the {st.get('by', 'controller')}"
    elif event == "gap":
        what = f"the recorder lost {st.get('lines', 10)} {st.get('dir', 'connection-event')} records of connection {conn}"
    elif event == "recorder-killed":
        what = "the recorder is killed here: the file ends without summary and footer"
    else:
        what = f"{event}?"
    return f"* {what}{after}"


def write_capture(path: Path | str, records: Iterable[Record], killed_at: int | None = None, **meta: str) -> Path:
    """Write records through the real CaptureWriter (a queue big enough that nothing is dropped).

    `killed_at`: the recorder was killed after writing that many records: the file keeps its chunks but loses
    what a clean stop writes last (data end, summary, footer), as a SIGKILL leaves it."""
    w = CaptureWriter(path, {"listen": "127.0.0.1:0", "upstream": UPSTREAM, **meta}, queue_size=10_000_000,
                      queue_bytes=1 << 40, foxglove_log=False)
    for r in records if killed_at is None else list(records)[:killed_at]:
        w.submit(r)
    w.close()
    if w.error:
        raise RuntimeError(w.error)
    if killed_at is not None:
        _cut_at_data_end(Path(path))
    return Path(path)


def _cut_at_data_end(path: Path) -> None:
    """Truncate an MCAP file just before its DataEnd record (records: opcode u8, length u64 LE, body)."""
    data = path.read_bytes()
    pos = 8  # the magic
    while pos + 9 <= len(data):
        if data[pos] == 0x0F:  # DataEnd: what follows is written only by a clean finish
            break
        pos += 9 + int.from_bytes(data[pos + 1:pos + 9], "little")
    with path.open("r+b") as fh:
        fh.truncate(pos)
