"""Taps: what the proxy calls as traffic passes; the proxy itself knows neither MCAP nor rules.

A tap is a plain object whose method names are hook names (as mitmproxy addons): `running`, `connection`,
`chunk`, `done`. The proxy looks the hooks up once, at start, on every tap of the list it is given, and calls them
on the event loop thread *after* the bytes concerned have been forwarded (a few milliseconds after: see
analyzer/proxy/server.py), in arrival order. A tap must be quick and must not block
(the recorder only appends to a queue). Taps get the bytes as read (`ChunkRecord`), not lines: framing in the
forwarding process showed in its latency tail, so a tap that wants lines frames them with `ChunkFramer`, at best
in a process of its own (the recorder's and the live checker's do). A tap that raises is switched off with a loud message; forwarding goes on.

The taps themselves (recorder, joint poller, live checker) live in analyzer/taps/, whose `build_taps()` is the
one explicit list of them. A tap reports through the `Console` it is given (`console.note(...)`), which the live
view shows as findings lines and `--no-live` prints one per line.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol

from analyzer.protocol.records import ChunkRecord, ConnectionEvent, GapRecord

HOOKS = ("running", "connection", "chunk", "gap", "done")


@dataclass(frozen=True, slots=True)
class ProxyInfo:
    listen: str  # "host:port" actually bound
    upstream: str
    # Everything that arrived before this time (ns) has reached the taps (the proxy tells taps a little after
    # forwarding): a tap's timer must not run ahead of it, or its own lag looks like the cell's silence.
    settled_ns: Callable[[], int] = field(default=time.time_ns)


class Tap:
    """Base class with every hook a no-op; override only what you need (the proxy skips hooks left as is)."""

    def running(self, info: ProxyInfo) -> None:
        """The proxy is listening."""

    def connection(self, event: ConnectionEvent) -> None:
        """A connection opened, closed, failed, or was refused/rejected."""

    def chunk(self, record: ChunkRecord) -> None:
        """The bytes of one read were forwarded (empty: that direction ended)."""

    def gap(self, record: GapRecord) -> None:
        """Bytes the proxy forwarded but could not give the taps (the C relay's copy for them overflowed while the
        event loop stalled): whole lines, counted; `ChunkFramer.feed` numbers the lines after it past them."""

    def done(self) -> None:
        """The proxy stopped; every connection is closed and every line has been delivered."""


class NoteLevel(Enum):
    INFO = "info"
    WARNING = "warning"
    ERROR = "error"


class Console(Protocol):
    """Where taps report human-readable lines: findings of a live checker, recorder trouble."""

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None: ...


def hooks_of(taps: list[Tap], name: str) -> list[tuple[Tap, object]]:
    """(tap, bound hook) for each tap that overrides `name` (a no-op base hook costs a call per line)."""
    out = []
    for tap in taps:
        fn = getattr(tap, name, None)
        if fn is None:
            continue
        base = getattr(Tap, name)
        if getattr(fn, "__func__", None) is base:
            continue
        out.append((tap, fn))
    return out
