"""The consoles of a `record` run: a rich Live view, or plain one-line-per-event output (--no-live).

How this works: both are taps. They count line ends per connection and direction in the chunks the proxy reports and
implement `Console.note()`, through which other taps (the live checker, later) and the recorder report findings
and trouble. The live view redraws at most four times a second from those counters (rich's own refresh thread
calls `_render`), so the per-chunk cost on the event loop is a byte count and a few integer updates.

Console output never blocks forwarding: every line of text a `record` run prints (events, notes, its own
messages) goes through a `ConsoleOut`, a bounded queue that a thread of its own writes to the stream. A stream
that blocks (a paused terminal, a pipe nobody reads) fills the queue and further lines are dropped and counted;
a stream that breaks (closed terminal, closed pipe) drops everything from then on, counted. `Repeats` says an
identical message once, then at most once per window with the count (an attacker's 10,000 refused connections
are one line every ten seconds, not 10,000).
"""

from __future__ import annotations

import sys
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, TextIO

from analyzer.protocol.records import ChunkRecord, ConnectionEvent, ConnectionEventKind, Direction
from analyzer.proxy.tap import NoteLevel, ProxyInfo, Tap


class ConsoleOut:
    """Lines of text to a stream from a thread of its own; `write` never blocks and never raises."""

    def __init__(self, stream: TextIO | None, max_queued: int = 2000, name: str = "console") -> None:
        self.stream = stream
        self.max_queued = max_queued
        self.dropped = 0
        self.broken = stream is None
        self._q: deque[str] = deque()
        self._wake = threading.Event()
        self._idle = threading.Event()
        self._idle.set()
        self._thread = threading.Thread(target=self._run, name=f"{name}-out", daemon=True)
        self._thread.start()

    def write(self, text: str) -> None:
        if self.broken or len(self._q) >= self.max_queued:
            self.dropped += 1
            return
        self._idle.clear()
        self._q.append(text)
        self._wake.set()

    def flush(self, timeout: float) -> bool:
        """Wait up to `timeout` s for the queue to be written; False if the stream is still blocked."""
        return self._idle.wait(timeout)

    def _run(self) -> None:
        q = self._q
        while True:
            self._wake.wait()
            self._wake.clear()
            while q:
                text = q.popleft()
                try:
                    assert self.stream is not None
                    self.stream.write(text + "\n")
                    self.stream.flush()
                except Exception:  # closed terminal or pipe (EIO, EPIPE), or a closed file object
                    self.broken = True
                    self.dropped += 1 + len(q)
                    q.clear()
            if not q:
                self._idle.set()


class Repeats:
    """`say(key, text)`: the first message of a key is said; repeats within `window` s are counted and said as
    one line with the count when the window has passed (and by `flush`)."""

    def __init__(self, out: Any, window: float = 10.0, max_keys: int = 1000) -> None:
        self.out = out
        self.window = window
        self.max_keys = max_keys
        self._seen: dict[object, list[Any]] = {}  # key -> [window start, repeats, last text]

    def say(self, key: object, text: str) -> None:
        now = time.monotonic()
        st = self._seen.get(key)
        if st is None:
            if len(self._seen) >= self.max_keys:
                self.flush()
            self._seen[key] = [now, 0, text]
            self.out(text)
            return
        st[1] += 1
        st[2] = text
        if now - st[0] >= self.window:
            self.out(f"{text} (x{st[1]} in the last {now - st[0]:.0f} s)")
            st[0], st[1] = now, 0

    def flush(self) -> None:
        for st in self._seen.values():
            if st[1]:
                self.out(f"{st[2]} (x{st[1]} more)")
        self._seen.clear()


@dataclass(slots=True)
class ConnectionView:
    number: int
    client: str
    opened: float
    state: str = "open"
    lines: dict[Direction, int] = field(default_factory=lambda: {d: 0 for d in Direction})


class _Counting(Tap):
    """Line counters and the controller mode, shared by both consoles. Findings arrive as notes from the live
    checker (analyzer/taps/livecheck.py): the consoles parse nothing themselves."""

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

    def chunk(self, record: ChunkRecord) -> None:
        # Line ends counted in the bytes as read (C speed, no framing in the forwarding process): the capture's
        # own count of lines is the recorder's, in the summary at the end.
        n = record.data.count(b"\n")
        if not n:
            return
        self.totals[record.direction] += n
        self._rate_n += n
        view = self.conns.get(record.connection)
        if view is not None:
            view.lines[record.direction] += n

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

    chunk = Tap.chunk  # it shows no line counts: no call per forwarded chunk (the proxy skips base hooks)

    def __init__(self, out: TextIO | ConsoleOut | None = None) -> None:
        super().__init__()
        self.out = out if isinstance(out, ConsoleOut) else ConsoleOut(out or sys.stdout, name="plain-log")
        self._lock = threading.RLock()
        self._repeats = Repeats(self._print)

    def connection(self, event: ConnectionEvent) -> None:
        self._track(event)
        if event.kind is ConnectionEventKind.OPEN or event.kind is ConnectionEventKind.CLOSE:
            self._print(describe(event))
        else:  # refused, rejected, error: an attacker or a dead controller repeats them by the thousand
            self._repeats.say((event.kind, event.reason), describe(event))

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None:
        self._print(text if level is NoteLevel.INFO else f"{level.value.upper()}: {text}")

    def set_mode(self, mode: str) -> None:
        super().set_mode(mode)
        self._print(f"controller mode: {mode}")

    def done(self) -> None:
        with self._lock:
            self._repeats.flush()
        self.out.flush(2.0)  # at stop: a blocked stream delays the exit this long at most, never forwarding

    def _print(self, text: str) -> None:
        with self._lock:
            self.out.write(text)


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
