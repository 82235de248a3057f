"""The live checker: a proxy tap that feeds the offline `Checker` from a worker thread and reports findings.

How this works: the proxy calls the tap's `line` / `connection` hooks on its event loop after forwarding. The
tap only appends the record to a bounded deque (O(1), never blocks, never raises) -- exactly the capture
records the recorder writes (LineRecord, ConnectionEvent), which is what `Checker.feed` consumes, so the live
findings are the offline ones. A worker thread (started in `running`, like the recorder's writer thread) drains
the deque into `Checker.feed`, calls `Checker.tick(now)` every `tick_s` so missing-reply rules fire on timeout
even when the wire is quiet, and `Checker.finish()` when `done` hands it the end marker. The checker therefore
never runs between a request and its reply on the loop: the controller's reply does not wait for the rules.

Overflow: when the worker falls `queue_size` records behind, further lines are skipped and counted per
(connection, direction); the next line that finds room is preceded by a GapRecord so the checker resynchronises
its pairing instead of reporting the skipped lines as missing replies (the checker's own gap finding is
discarded: the MCAP is the record and holds every line). The worker says once in the console that the live
check is behind, and `done` prints the total. The live view is advisory.

Thread safety of the console: `LiveView.note` appends to a deque (atomic in CPython; rich's refresh thread
already reads it from another thread) and `PlainLog.note` prints under a lock, so the worker calls `note`
directly. The grouping state (counts, firsts) is touched only by the worker (and by `done` after joining it).
Without `running` (no proxy, e.g. a test feeding records by hand) the hooks feed the checker inline.

Findings go to the `Console` (`note(text, level)`) grouped by `Finding.group_key`: the first occurrence is
printed in full, repeats only at 10, 100, 1000, ... occurrences, and `done` prints one summary line per group that
repeated. A checker that raises is switched off with one loud note; forwarding and recording go on.

Measured (2000 sequential GetMode round trips client -> proxy -> `rapidplan-analyzer sim` on loopback, three
separate processes, 2 noisy cores, switch interval 0.5 ms as in `run_record`; added latency = round trip through
the proxy minus the direct round trip, paired per request, interleaved direct/proxy; 5 runs of 2000 each):

    proxy, no live checker:        added p50  69 us (runs 52-130)   added p99  802 us (runs 675-848)
    checker inline on the loop:    added p50 166 us (runs 65-185)   added p99  696 us (runs 691-811)  (before)
    checker on this worker thread: added p50  97 us (runs 56-162)   added p99 1030 us (runs 968-1278) (now)

The median cost of the checker (~100 us per round trip, inline) is off the forwarding path. The tail is not yet
better: the worker competes with the loop for the GIL (and for 2 cores with client, simulator and proxy), so a
reply arriving while the worker feeds waits for the GIL (at most the 0.5 ms switch interval). Not yet done:
shorter GIL holds (yield after every record) or a checker process.
"""

from __future__ import annotations

import contextlib
import threading
import time
from collections import deque
from collections.abc import Callable

from analyzer.capture.records import ConnectionEvent, Direction, GapRecord, LineRecord, Record
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding
from analyzer.protocol.spec import ApiSpec, Severity
from analyzer.proxy.taps import Console, NoteLevel, ProxyInfo, Tap

_LEVEL = {Severity.ERROR: NoteLevel.ERROR, Severity.WARNING: NoteLevel.WARNING, Severity.INFO: NoteLevel.INFO}
_POLL_SECONDS = 0.002  # worker sleep when the queue is empty
_BATCH = 64  # records fed between voluntary GIL releases, so the event loop is never held up long
_DONE = object()  # end marker on the queue


def format_finding(f: Finding) -> str:
    where = f"conn {f.connection}" if f.connection is not None else "capture"
    if f.line is not None:
        where += f" {f.direction or ''} line {f.line}".rstrip()
    return f"{f.code} {f.rule} [{f.severity.label}] {where}: {f.message}"


class LiveChecker(Tap):
    """Feeds a `Checker` on a worker thread from the proxy's hooks and notes its findings on `console`."""

    def __init__(self, console: Console, spec: ApiSpec, config: CheckConfig | None = None, tick_s: float = 1.0,
                 clock: Callable[[], int] = time.time_ns, queue_size: int = 100_000) -> None:
        self.console = console
        self.checker = Checker(spec, config)
        self.tick_s = tick_s
        self.clock = clock
        self.queue_size = queue_size
        self.counts: dict[tuple[str, str | None, str], int] = {}
        self.firsts: dict[tuple[str, str | None, str], Finding] = {}
        self.findings = 0
        self.skipped = 0  # lines not checked because the worker was behind (loop thread writes)
        self._lost: dict[tuple[int, Direction], list[int]] = {}  # (conn, dir) -> [lines, bytes, first time]
        self._q: deque[object] = deque()
        self._thread: threading.Thread | None = None
        self._failed = False
        self._stopped = False
        self._said_behind = False

    # -------------------------------------------------------------------------------------------- hooks

    def running(self, info: ProxyInfo) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="live-checker", daemon=True)
            self._thread.start()

    def line(self, record: LineRecord) -> None:
        if self._thread is None:
            self._feed(record)
            return
        if self._failed or self._stopped:
            return
        q = self._q
        if len(q) >= self.queue_size:
            self.skipped += 1
            entry = self._lost.get((record.connection, record.direction))
            if entry is None:
                self._lost[(record.connection, record.direction)] = [1, len(record.line.data), record.time_ns]
            else:
                entry[0] += 1
                entry[1] += len(record.line.data)
            return
        if self._lost:
            self._flush_lost()
        q.append(record)

    def connection(self, event: ConnectionEvent) -> None:
        if self._thread is None:
            self._feed(event)
            return
        if not (self._failed or self._stopped):
            self._q.append(event)  # rare; always kept so connection state stays right (bounded by connections)

    def done(self, timeout: float = 30.0) -> None:
        if self._thread is None:
            self._stopped = True
            self._finish()
            return
        if self._stopped:
            return
        self._stopped = True
        if self._lost:
            self._flush_lost()
        self._q.append(_DONE)
        self._thread.join(timeout)
        if self._thread.is_alive():
            self.console.note(f"live check: still {len(self._q):,} records behind after {timeout:.0f} s at stop; "
                              "its summary is incomplete (the capture is not affected)", NoteLevel.WARNING)

    # -------------------------------------------------------------------------------------------- loop side

    def _flush_lost(self) -> None:
        for (conn, d), (lines, nbytes, first) in self._lost.items():
            self._q.append(GapRecord(conn, d, first, lines, nbytes, "live checker queue full"))
        self._lost.clear()

    # -------------------------------------------------------------------------------------------- worker

    def _run(self) -> None:
        q = self._q
        popleft = q.popleft
        next_tick = time.monotonic() + self.tick_s
        while True:
            if not q:
                time.sleep(_POLL_SECONDS)
            n = 0
            while q and n < _BATCH:
                item = popleft()
                if item is _DONE:
                    self._finish()
                    return
                n += 1
                if not self._failed:
                    self._feed(item)  # type: ignore[arg-type]
                if self.skipped and not self._said_behind:
                    self._said_behind = True
                    self._note("live check is behind the traffic: some lines were not checked live (the capture "
                               "holds them all; run `check` on it afterwards)", NoteLevel.WARNING)
            now = time.monotonic()
            if now >= next_tick:
                next_tick = now + self.tick_s
                if not self._failed:
                    self._guarded(lambda: self.checker.tick(self.clock()))
            if n >= _BATCH:
                time.sleep(0)  # let the event loop have the GIL between batches

    def _feed(self, record: Record) -> None:
        if type(record) is GapRecord:  # our own skip marker: resynchronise pairing, no finding
            self._guarded(lambda: self.checker.feed(record), report=False)
        else:
            self._guarded(lambda: self.checker.feed(record))

    def _guarded(self, fn: Callable[[], list[Finding]], report: bool = True) -> None:
        if self._failed:
            return
        try:
            findings = fn()
        except Exception as e:  # a checker bug must never reach the proxy; say so once and stop checking
            self._failed = True
            self._note(f"LIVE CHECK FAILED and is switched off ({e!r}); still forwarding and recording",
                       NoteLevel.ERROR)
            return
        if report:
            self._report(findings)

    def _finish(self) -> None:
        self._guarded(self.checker.finish)
        for key, n in self.counts.items():
            if n > 1:
                f = self.firsts[key]
                self._note(f"{f.code} {f.rule}: {n} times in all ({f.topic or 'no topic'})", _LEVEL[f.severity])
        if self.skipped:
            self._note(f"live check: {self.skipped:,} lines were not checked live because the checker was behind "
                       "(the capture holds them)", NoteLevel.WARNING)

    def _note(self, text: str, level: NoteLevel) -> None:
        with contextlib.suppress(Exception):
            self.console.note(text, level)

    def _report(self, findings: list[Finding]) -> None:
        for f in findings:
            self.findings += 1
            key = f.group_key
            n = self.counts.get(key, 0) + 1
            self.counts[key] = n
            if n == 1:
                self.firsts[key] = f
                self._note(format_finding(f), _LEVEL[f.severity])
            elif _is_power_of_ten(n):
                self._note(f"{f.code} {f.rule}: {n} times so far (latest conn {f.connection} line {f.line})",
                           _LEVEL[f.severity])


def _is_power_of_ten(n: int) -> bool:
    while n >= 10 and n % 10 == 0:
        n //= 10
    return n == 1


__all__ = ["LiveChecker", "format_finding"]
