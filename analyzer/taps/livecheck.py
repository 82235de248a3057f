"""The live checker: a proxy tap that feeds the offline `Checker` in a child process and reports its findings.

Why a process: the rules cost ~100 us of CPU per round trip. Inline on the event loop that is on the forwarding
path; on a worker thread it still competes with the loop for the GIL, so a reply arriving while the worker
feeds waits up to a switch interval. In a child process (at the lowest priority: the checker is advisory) the
checker has a GIL of its own and never shows in the forwarding tail (bench/proxy.py measures it).

How this works: the proxy calls the tap's `chunk` / `connection` hooks on its event loop after forwarding. The
tap only appends the record to a bounded queue (the recorder's `RecordQueue`: O(1), never blocks, never
raises) -- the same chunks and events the recorder gets; the child frames them with the recorder's
`ChunkFramer` into exactly the capture records `Checker.feed` consumes, so the live findings are the offline
ones. A sender thread wakes every `_SEND_SECONDS` (20 ms) while records come, takes and packs what is queued (the recorder's binary
packing, `codec.pack`: a struct header and the chunk's bytes, 0.2 us compiled; the JSON of the capture's codec
cost far more here, in the forwarding process) behind the horizon (livechild.py) and
writes the batch to the child with one `Connection.send_bytes` -- about one syscall per 20 ms whatever the line
rate. The child (`spawn` start method: no
fork, works on Windows and macOS; started by `start()`, which the record run calls before the proxy accepts, and
`running` as a fallback) feeds `Checker.feed`, calls `Checker.tick(now)` every `tick_s` so missing-reply rules
fire while the wire is quiet, and groups findings into console notes; at the end marker it runs
`Checker.finish()`, sends the group summaries and an end message, and exits. A reader thread here hands each
note to the `Console`. `done` queues the end marker, joins sender and reader, joins the child within the
timeout, and kills it if it is stuck. The child ignores SIGINT/SIGTERM (Ctrl-C hits the whole process group; the
proxy stops it) and exits when its input pipe closes, so it never outlives the proxy.

Failure: a checker that raises is switched off in the child with one loud note. A child that dies, or cannot
start, is said loudly once ("LIVE CHECK STOPPED" / "COULD NOT START"); the hooks then do nothing more, and
forwarding and recording go on. Nothing here raises into the proxy.

Overflow: when the child falls behind, the pipe fills, the sender blocks (itself only) and the queue reaches
`queue_size`; further chunks are skipped, cut at line ends, and counted per (connection, direction); the next
chunk that finds room is preceded by a GapRecord, and the checker suspends pairing findings on that connection
until a Response's id resynchronises it, instead of reporting the skipped lines as missing replies (the
checker's own gap finding is discarded: the MCAP is the record and holds every line). The first skipped chunk
says at once, on the loop thread and so before any finding the child reports later, that the live check is
behind; `done` prints the total. The child's timer (`tick`) runs on the sender's horizon (everything recorded up to then has been sent),
never on the wall clock alone: a reply still queued behind our own backlog never makes its request look
overdue. The live view is advisory.

Thread safety of the console: `LiveView.note` appends to a deque (atomic in CPython; rich's refresh thread
already reads it from another thread) and `PlainLog.note` prints under a lock, so the sender and reader threads
call `note` directly. Without `start`/`running` (no proxy, e.g. a test feeding records by hand) the hooks feed
an in-process checker inline (`checker`).

Limits: on a machine whose cores are all busy for long the idle-class child starves; it then falls behind (lines
skipped, said once) and at stop `done` waits up to its 5 s timeout before killing it with the summary
incomplete -- the capture is unaffected. Windows has no idle class here (normal priority), and `spawn` there
re-imports the main module (the console-script entry point guards it).
"""

from __future__ import annotations

import contextlib
import multiprocessing
import threading
import time
from collections.abc import Callable
from multiprocessing.connection import Connection
from typing import Any

from orjson import loads

from analyzer.capture.queue import RecordQueue
from analyzer.capture.writerprocess import MAX_BATCH, take_packed
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding
from analyzer.protocol.records import ChunkRecord, ConnectionEvent, GapRecord
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.tap import Console, NoteLevel, ProxyInfo, Tap
from analyzer.taps.livechild import END, LEVELS, LiveRun, child_main, format_finding, message

_SEND_SECONDS = 0.02  # the sender wakes this often: about one pipe write per 20 ms, whatever the line rate
_HORIZON_SECONDS = 0.25  # an idle sender tells the child "all sent up to now" this often (the timer's clock)
# A horizon is due a send period early: an idle sender wakes every _HORIZON_SECONDS, and a wake-up a hair short of
# it must not put the next horizon off by a whole pause.
_HORIZON_DUE_NS = int((_HORIZON_SECONDS - _SEND_SECONDS) * 1e9)


class LiveChecker(Tap):
    """Feeds a `Checker` in a child process from the proxy's hooks and notes its findings on `console`."""

    def __init__(self, console: Console, spec: ApiSpec, config: CheckConfig | None = None, tick_s: float = 1.0,
                 clock: Callable[[], int] = time.time_ns, queue_size: int = 100_000,
                 queue_bytes: int = 32 * 1024 * 1024,
                 checker_class: type[Checker] = Checker, metadata: dict[str, str] | None = None,
                 cell_path: str | None = None, motion_hz: float = 30.0) -> None:
        self.console = console
        self.metadata = metadata  # what the capture's metadata will say (e.g. client_source, for RP218)
        self.spec = spec
        self.config = config
        self.tick_s = tick_s
        self.clock = clock
        # Bytes as well as records bound the queue (the recorder's RecordQueue): 100k chunks of 64 KiB would be
        # GBs in the forwarding process.
        self._records = RecordQueue(queue_size, queue_bytes, "live checker queue full")
        self.checker_class = checker_class
        self.cell_path = cell_path  # the cell model the child checks with (RP4xx live; the robots' motion)
        # the robots' motion only for a console that shows it (the Foxglove view's): tracing costs the child work
        self.motion_hz = motion_hz if callable(getattr(console, "set_motion", None)) else 0.0
        self.findings = 0  # findings the checker reported (known at `done`)
        self._inline: LiveRun | None = None
        self._started = False
        self._off = False  # the child is gone or could not start: the hooks do nothing more
        self._stopped = False
        self._said_behind = False
        self._said_lost = False
        self._killing = False
        self._lock = threading.Lock()
        self._ready = threading.Event()
        self._ended = threading.Event()
        self._proc: Any = None
        self._inbox: Connection | None = None  # our end of the pipe to the child
        self._outbox: Connection | None = None  # our end of the pipe from the child
        self._sender: threading.Thread | None = None
        self._reader: threading.Thread | None = None
        self._settled: Callable[[], int] = clock  # all records before this time are queued (ProxyInfo.settled_ns)

    # -------------------------------------------------------------------------------------------- inline use

    @property
    def checker(self) -> Checker:
        """The in-process checker used when there is no proxy (hooks fed by hand)."""
        return self._session().checker  # type: ignore[return-value]

    def _session(self) -> LiveRun:
        if self._inline is None:
            checker = self.checker_class(self.spec, self.config)
            if self.metadata:
                checker.describe_capture(self.metadata)
            self._inline = LiveRun(checker, self._note)
        return self._inline

    def _report(self, findings: list[Finding]) -> None:
        self._session().grouper.report(findings)

    # -------------------------------------------------------------------------------------------- hooks

    def start(self) -> None:
        """Start the checker process and the sender/reader threads (call before the proxy accepts). Never
        raises: a checker that cannot start is said loudly once, and forwarding and recording go on."""
        if self._started:
            return
        self._started = True
        try:
            ctx = multiprocessing.get_context("spawn")
            child_in, self._inbox = ctx.Pipe(duplex=False)
            self._outbox, child_out = ctx.Pipe(duplex=False)
            self._proc = ctx.Process(
                target=child_main, name="rapidplan-live-check", daemon=True,
                args=(child_in, child_out, self.spec, self.config, self.tick_s, self.clock, self.checker_class,
                      self.metadata, self.cell_path, self.motion_hz),
            )
            self._proc.start()
            child_in.close()  # the child holds its own copies; ours would hide its death from us
            child_out.close()
        except Exception as e:
            self._off = True
            self._note(f"LIVE CHECK COULD NOT START ({e!r}); still forwarding and recording", NoteLevel.ERROR)
            return
        self._sender = threading.Thread(target=self._send_loop, name="live-check-sender", daemon=True)
        self._reader = threading.Thread(target=self._read_loop, name="live-check-reader", daemon=True)
        self._sender.start()
        self._reader.start()

    def running(self, info: ProxyInfo) -> None:
        settled, clock = info.settled_ns, self.clock
        self._settled = lambda: min(clock(), settled())
        self.start()

    def chunk(self, record: ChunkRecord) -> None:
        if not self._started:
            self._session().feed(record)
            return
        if self._off or self._stopped:
            return
        q = self._records
        q.submit(record)
        if q.losing and not self._said_behind:
            self._say_behind()  # first, before any finding the child reports later

    def connection(self, event: ConnectionEvent) -> None:
        self._keep(event)

    def gap(self, record: GapRecord) -> None:
        self._keep(record)

    def _keep(self, record: ConnectionEvent | GapRecord) -> None:
        if not self._started:
            self._session().feed(record)
            return
        if not (self._off or self._stopped):
            # rare; always kept (after the gaps before it) so connection state stays right (bounded by connections)
            self._records.keep(record)

    def done(self, timeout: float = 5.0) -> None:
        """Stop: the child checks what is queued, runs finish(), and its notes are delivered; it is joined within
        `timeout` seconds in all, and killed if it is stuck or behind. The stop must stay brief (a commissioning
        engineer pressed Ctrl-C); the live view is advisory and the capture holds everything for `check`."""
        if not self._started:
            if not self._stopped:
                self._stopped = True
                self._session().finish()
                self._say_skipped()
            return
        if self._stopped:
            return
        self._stopped = True
        deadline = time.monotonic() + timeout
        self._records.flush_lost(bounded=False, final=True)
        self._records.put(None)  # the end marker
        for t in (self._sender, self._reader):
            if t is not None:
                t.join(max(0.0, deadline - time.monotonic()))
        behind = not self._ended.is_set() and not self._off
        proc = self._proc
        if proc is not None:
            proc.join(max(0.5, min(2.0, deadline - time.monotonic())))
            if proc.is_alive():
                self._killing = True
                with contextlib.suppress(Exception):
                    proc.kill()
                    proc.join(2.0)
        if behind:
            self._note(f"live check: still behind after {timeout:.0f} s at stop ({len(self._records.items):,} records queued); "
                       "its summary is incomplete. The capture has every line: run `rapidplan-analyzer check` on "
                       "it for the full result", NoteLevel.WARNING)
        for c in (self._inbox, self._outbox):
            if c is not None:
                with contextlib.suppress(Exception):
                    c.close()
        self._say_skipped()

    # -------------------------------------------------------------------------------------------- loop side

    # -------------------------------------------------------------------------------------------- threads

    def _send_loop(self) -> None:
        """Queue -> pipe: encoded batches, about one write per `_SEND_SECONDS`. Blocks only itself (a full pipe
        means the child is behind: the queue then fills and the hooks count what they skip)."""
        q = self._records
        conn = self._inbox
        assert conn is not None
        last_horizon = 0
        busy = True
        try:
            while True:
                if len(q.items) < MAX_BATCH:
                    q.pause(busy, _SEND_SECONDS, _HORIZON_SECONDS)  # idle: about one wake-up per horizon
                # bounded in records and bytes; they count as consumed only once sent: until then they still
                # occupy the forwarding process
                packed, sent, end = take_packed(q)
                now = self._settled()  # before looking at the queue: whatever arrived before `now` is in it
                horizon = None
                if not q.items and not end and (sent or now - last_horizon >= _HORIZON_DUE_NS):
                    horizon = last_horizon = now  # all recorded up to now is in this message
                busy = bool(sent)
                if sent or horizon is not None:
                    conn.send_bytes(message(horizon, packed))
                q.consumed_all(sent)
                if end:
                    conn.send_bytes(END)
                    return
                if self._off:
                    return
        except Exception as e:  # broken pipe (child gone) or a bug here: never reaches the proxy
            self._child_lost(f"cannot send to it: {e!r}")

    def _read_loop(self) -> None:
        """Pipe -> console: the child's notes, in order, until its end message."""
        conn = self._outbox
        assert conn is not None
        try:
            while True:
                msg = loads(conn.recv_bytes())
                if "note" in msg:
                    self._note(msg["note"], LEVELS.get(msg.get("level"), NoteLevel.INFO))
                elif "ready" in msg:
                    self._ready.set()
                elif "mode" in msg:
                    set_mode = getattr(self.console, "set_mode", None)
                    if set_mode is not None:
                        set_mode(str(msg["mode"]))
                elif "robots" in msg or "motion" in msg or "boxes" in msg:
                    # a console that shows robots (the Foxglove view) says so with set_robots/set_motion/set_boxes
                    key = next(k for k in ("robots", "motion", "boxes") if k in msg)
                    show = getattr(self.console, f"set_{key}", None)
                    if show is not None:
                        show(msg[key])
                elif "end" in msg:
                    self.findings = int(msg["end"].get("findings", 0))
                    self._ended.set()
                    return
        except Exception as e:  # EOF: the child died (or was killed at stop)
            if not self._killing:
                self._child_lost("" if isinstance(e, EOFError) else repr(e))

    def _child_lost(self, why: str) -> None:
        self._off = True
        with self._lock:
            if self._said_lost or self._killing:
                return
            self._said_lost = True
        code = None
        if self._proc is not None:
            with contextlib.suppress(Exception):
                self._proc.join(1.0)
                code = self._proc.exitcode
        when = "while checking" if self._ready.is_set() else "before it was ready"
        detail = f"; {why}" if why else ""
        self._note(f"LIVE CHECK STOPPED: the checker process ended {when} (exit code {code}{detail}); "
                   "still forwarding and recording", NoteLevel.ERROR)
        self._records.items.clear()

    # -------------------------------------------------------------------------------------------- console

    @property
    def skipped(self) -> int:
        """Lines not checked because the child was behind (in the gap records queued so far)."""
        return self._records.lines_lost

    def _say_behind(self) -> None:
        if not self._said_behind:
            self._said_behind = True
            self._note("live check is behind the traffic: some lines are not checked live and pairing is suspended "
                       "across them (no finding is made of our lag; the capture holds every line: run `check` on it "
                       "afterwards)", NoteLevel.WARNING)

    def _say_skipped(self) -> None:
        if self.skipped:
            self._note(f"live check: {self.skipped:,} lines were not checked live because the checker was behind "
                       "(the capture holds them)", NoteLevel.WARNING)

    def _note(self, text: str, level: NoteLevel) -> None:
        with contextlib.suppress(Exception):
            self.console.note(text, level)


__all__ = ["LiveChecker", "format_finding"]
