"""The consoles of a `record` run: a rich Live view, or plain one-line-per-event output (--no-live).

How this works: both are taps. They count lines per connection and direction as the proxy reports them and
implement `Console.note()`, through which other taps (the live checker, later) and the recorder report findings
and trouble. The live view redraws at most four times a second from those counters (rich's own refresh thread
calls `_render`), so the per-line cost on the event loop is a few integer updates.

"Parse failures" is, until the protocol parser lands, a placeholder structural test (`looks_well_formed`):
a request must be a `{...}` inline mapping, a reply a `{...}` mapping or a CSV record.
"""

from __future__ import annotations

import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, TextIO

from analyzer.capture.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord
from analyzer.proxy.taps import NoteLevel, ProxyInfo, Tap


@dataclass(slots=True)
class ConnectionView:
    number: int
    client: str
    opened: float
    state: str = "open"
    lines: dict[Direction, int] = field(default_factory=lambda: {d: 0 for d in Direction})


class _Counting(Tap):
    """Line counters and the controller mode, shared by both consoles. Findings arrive as notes from the live
    checker (analyzer/proxy/livecheck.py): the consoles parse nothing themselves."""

    def __init__(self) -> None:
        self.conns: dict[int, ConnectionView] = {}
        self.totals = {d: 0 for d in Direction}
        self.mode: str | None = None  # as the live checker follows it (GetMode replies, mode transitions)
        self._rate: deque[tuple[float, int]] = deque(maxlen=64)
        self._rate_n = 0
        self._rate_t = time.monotonic()
        self.info: ProxyInfo | None = None

    def running(self, info: ProxyInfo) -> None:
        self.info = info

    def line(self, record: LineRecord) -> None:
        if not record.line.complete:
            return
        self.totals[record.direction] += 1
        self._rate_n += 1
        view = self.conns.get(record.connection)
        if view is not None:
            view.lines[record.direction] += 1

    def set_mode(self, mode: str) -> None:
        """The controller's mode changed (called from the live checker's reader thread)."""
        self.mode = mode

    def rate(self) -> float:
        now = time.monotonic()
        dt = now - self._rate_t
        if dt >= 1.0:
            self._rate.append((dt, self._rate_n))
            self._rate_n, self._rate_t = 0, now
        if not self._rate:
            return self._rate_n / max(dt, 1e-3)
        dt_last, n_last = self._rate[-1]
        return n_last / dt_last

    def _track(self, event: ConnectionEvent) -> None:
        if event.kind is ConnectionEventKind.OPEN:
            self.conns[event.connection] = ConnectionView(event.connection, event.client, time.monotonic())
        else:
            view = self.conns.get(event.connection)
            if view is None:
                view = self.conns[event.connection] = ConnectionView(event.connection, event.client, time.monotonic())
            view.state = event.kind.value if event.kind is not ConnectionEventKind.CLOSE else "closed"
            while len(self.conns) > 200:  # keep the view small on long runs with many short connections
                oldest = next((n for n, v in self.conns.items() if v.state != "open"), None)
                if oldest is None:
                    break
                del self.conns[oldest]


def describe(event: ConnectionEvent) -> str:
    text = f"#{event.connection} {event.kind.value} {event.client} -> {event.upstream}"
    if event.closed_by is not None:
        text += f" by {event.closed_by.value}"
    if event.reason:
        text += f" ({event.reason})"
    return text


class PlainLog(_Counting):
    """--no-live: one line per connection event and per note."""

    def __init__(self, out: TextIO | None = None) -> None:
        super().__init__()
        self.out = out or sys.stdout
        self._lock = threading.Lock()

    def connection(self, event: ConnectionEvent) -> None:
        self._track(event)
        self._print(describe(event))

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None:
        self._print(text if level is NoteLevel.INFO else f"{level.value.upper()}: {text}")

    def set_mode(self, mode: str) -> None:
        super().set_mode(mode)
        self._print(f"controller mode: {mode}")

    def _print(self, text: str) -> None:
        with self._lock:
            print(text, file=self.out, flush=True)


class LiveView(_Counting):
    """A rich Live terminal view: connections, line rate, line and parse-failure counts, recent notes."""

    def __init__(self) -> None:
        super().__init__()
        self.notes: deque[tuple[NoteLevel, str]] = deque(maxlen=12)
        self._live: Any = None

    def running(self, info: ProxyInfo) -> None:
        super().running(info)
        from rich.live import Live

        self._live = Live(get_renderable=self._render, refresh_per_second=4, transient=False)
        self._live.start()

    def connection(self, event: ConnectionEvent) -> None:
        self._track(event)
        if event.kind is not ConnectionEventKind.OPEN and event.kind is not ConnectionEventKind.CLOSE:
            self.note(describe(event), NoteLevel.WARNING)

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None:
        self.notes.append((level, text))

    def done(self) -> None:
        if self._live is not None:
            self._live.stop()
            self._live = None

    def _render(self) -> Any:
        from rich.console import Group
        from rich.table import Table
        from rich.text import Text

        info = self.info
        head = Text.assemble(
            ("rapidplan-analyzer record ", "bold"),
            f"{info.listen if info else '?'} -> {info.upstream if info else '?'}   ",
            (f"{self.rate():,.0f} lines/s", "cyan"),
            f"   client→ {self.totals[Direction.CLIENT]:,}  ←controller {self.totals[Direction.CONTROLLER]:,}   ",
            ("mode ", "bold"), (self.mode or "unknown", "green" if self.mode == "OPERATION" else
                                ("bold red" if self.mode == "FAULT" else "cyan")),
        )
        table = Table(expand=False, box=None, header_style="bold")
        for col in ("#", "client", "state", "age", "→ lines", "← lines"):
            table.add_column(col, justify="right" if col not in ("client", "state") else "left")
        now = time.monotonic()
        for view in list(self.conns.values())[-15:]:
            table.add_row(
                str(view.number), view.client, view.state, f"{now - view.opened:,.0f}s",
                f"{view.lines[Direction.CLIENT]:,}", f"{view.lines[Direction.CONTROLLER]:,}",
            )
        styles = {NoteLevel.INFO: "", NoteLevel.WARNING: "yellow", NoteLevel.ERROR: "bold red"}
        notes = [Text(text, style=styles[level]) for level, text in list(self.notes)]
        return Group(head, table, *notes)
