"""What a capture holds: lines and connection events of a proxied session, independent of MCAP.

These are the values the reader gives back and the recorder writes; `analyzer.capture.format` maps them to MCAP
channels. `time_ns` is wall-clock nanoseconds (`time.time_ns()`) stamped when the bytes were read.

The proxy hands its taps the bytes as it read them (`ChunkRecord`), not lines: framing costs the forwarding
process CPU, and on a small machine every microsecond of it shows in the forwarding tail (bench/proxy.py), so the
recorder's and the live checker's processes frame them there, with `ChunkFramer`, into exactly the lines the
proxy would have framed.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from analyzer.protocol.framer import Line, LineFramer


class Direction(Enum):
    """Which way bytes went: CLIENT is client→controller, CONTROLLER is controller→client."""

    CLIENT = "client"
    CONTROLLER = "controller"


class ConnectionEventKind(Enum):
    OPEN = "open"  # client accepted and upstream connected
    CLOSE = "close"  # both directions finished (closed_by says who started it, reason how)
    ERROR = "error"  # an error on one side (reset, timeout, ...); a CLOSE follows
    REFUSED = "refused"  # the upstream refused or could not be reached; the client was reset
    REJECTED = "rejected"  # the client's address is not in --allow; it was reset


# `reason` of the `open` event of a connection already open when a passive capture (pcap) started: its first
# lines may be the tails of lines sent before, and replies may answer requests the capture never saw.
MIDSTREAM = "already open when the capture started"


class ClosedBy(Enum):
    CLIENT = "client"
    CONTROLLER = "controller"
    PROXY = "proxy"


class LineRecord(NamedTuple):
    """One line (or piece) of one direction. A NamedTuple, not a frozen dataclass: one is built per line read,
    and a frozen dataclass's per-field object.__setattr__ was a measurable share of reading a capture."""

    connection: int
    direction: Direction
    time_ns: int
    line: Line


def new_line_record(connection: int, direction: Direction, time_ns: int, line: Line) -> LineRecord:
    """`LineRecord(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(LineRecord, (connection, direction, time_ns, line))


@dataclass(frozen=True, slots=True)
class ConnectionEvent:
    connection: int
    time_ns: int
    kind: ConnectionEventKind
    client: str  # "host:port" of the client as the proxy saw it
    upstream: str  # "host:port" of the controller
    closed_by: ClosedBy | None = None
    reason: str | None = None


@dataclass(frozen=True, slots=True)
class GapRecord:
    """Records the recorder had to drop (queue full or write failure): a capture never silently lacks data."""

    connection: int
    direction: Direction | None  # None: connection events were lost
    time_ns: int  # time of the first lost record
    lines_lost: int
    bytes_lost: int
    reason: str


Record = LineRecord | ConnectionEvent | GapRecord


class ChunkRecord(NamedTuple):
    """The bytes of one read of one socket, as the proxy forwarded them, stamped with their arrival time. Empty
    `data` ends the direction (EOF, reset or close): its unterminated rest becomes a last line. Never in a
    capture: `ChunkFramer` turns chunks into its `LineRecord`s."""

    connection: int
    direction: Direction
    time_ns: int
    data: bytes


def new_chunk(connection: int, direction: Direction, time_ns: int, data: bytes) -> ChunkRecord:
    """`ChunkRecord(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(ChunkRecord, (connection, direction, time_ns, data))


# What the proxy's taps receive, in arrival order: its chunks, connection events, and the queues' own gap records.
TapRecord = ChunkRecord | LineRecord | ConnectionEvent | GapRecord


class ChunkFramer:
    """Chunks in, capture records out: one `LineFramer` per connection and direction, each line stamped with the
    arrival time of the chunk that completed it (what the proxy did when it framed on its own loop). Every other
    record passes through. A `GapRecord` of one direction (a queue dropped chunks: see analyzer.capture.queue,
    which cuts at line ends) drops the line in progress, whose rest was lost, and adds its bytes to the gap's; the
    framer's line numbers skip the lost lines, so every line keeps its index on the wire. A connection's
    close (or refusal) ends what is still open of it, in case its end chunks were not seen."""

    __slots__ = ("_framers",)

    def __init__(self) -> None:
        self._framers: dict[tuple[int, Direction], LineFramer] = {}

    def feed(self, record: TapRecord) -> list[Record]:
        if type(record) is ChunkRecord:
            return self.chunk(record)
        if type(record) is GapRecord:
            return [self._gap(record)]
        if type(record) is ConnectionEvent and record.kind is not ConnectionEventKind.OPEN \
                and record.kind is not ConnectionEventKind.ERROR:
            out: list[Record] = []
            for key in [k for k in self._framers if k[0] == record.connection]:
                out.extend(self._lines(key, self._framers.pop(key).close(), record.time_ns))
            out.append(record)
            return out
        return [record]  # type: ignore[list-item]  # a LineRecord or an event

    def chunk(self, chunk: ChunkRecord) -> list[Record]:
        key = (chunk.connection, chunk.direction)
        if not chunk.data:
            framer = self._framers.pop(key, None)
            return self._lines(key, framer.close(), chunk.time_ns) if framer is not None else []
        framer = self._framers.get(key)
        if framer is None:
            framer = self._framers[key] = LineFramer()
        lines = framer.feed(chunk.data)
        return self._lines(key, lines, chunk.time_ns) if lines else []

    def _lines(self, key: tuple[int, Direction], lines: list[Line], time_ns: int) -> list[Record]:
        connection, direction = key
        return [new_line_record(connection, direction, time_ns, line) for line in lines]

    def _gap(self, gap: GapRecord) -> GapRecord:
        if gap.direction is None:
            return gap
        key = (gap.connection, gap.direction)
        framer = self._framers.get(key)
        if framer is None:
            if not gap.lines_lost:  # e.g. a pcap's hole between lines framed elsewhere: nothing to renumber
                return gap
            framer = self._framers[key] = LineFramer()  # nothing of it came before the gap: number lines after it
        dropped = framer.skip(gap.lines_lost)
        if not dropped:
            return gap
        return GapRecord(gap.connection, gap.direction, gap.time_ns, gap.lines_lost, gap.bytes_lost + dropped,
                         gap.reason)
