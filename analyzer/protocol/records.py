"""What a capture holds: lines and connection events of a proxied session, independent of MCAP.

These are the values the proxy hands to its taps and the reader gives back; `analyzer.capture.format` maps them
to MCAP channels. `time_ns` is wall-clock nanoseconds (`time.time_ns()`) stamped when the bytes were read.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from analyzer.protocol.framer import Line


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


def stamp_lines(connection: int, direction: Direction, time_ns: int, lines: list[Line]) -> tuple[list[LineRecord], int]:
    """The lines a chunk completed, as records stamped with its arrival time, and how many of them are whole lines
    (not pieces): the proxy's per-chunk work, here to be compiled. Every microsecond of CPU the forwarding process
    spends shows in its p99 on a small machine (bench/proxy.py), not only the work done while a reply waits."""
    out: list[LineRecord] = []
    whole = 0
    for line in lines:
        if line.complete:
            whole += 1
        out.append(new_line_record(connection, direction, time_ns, line))
    return out, whole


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
