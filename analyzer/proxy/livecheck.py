"""The live checker: a proxy tap that feeds the offline `Checker` as traffic passes and reports findings.

How this works: the proxy calls the tap's hooks after it has forwarded the bytes concerned, so checking never
holds a byte back; a slow rule only delays the next callback. `line` and `connection` hand over exactly the
capture records the recorder writes (LineRecord, ConnectionEvent), which is what `Checker.feed` consumes, so the
live findings are the offline ones. A timer armed in `running` calls `Checker.tick(now)` every `tick_s`
so missing-reply rules fire on timeout even when the wire is quiet; `done` calls `finish()`.

Findings go to the `Console` (`note(text, level)`) grouped by `Finding.group_key`: the first occurrence is
printed in full, repeats only at 10, 100, 1000, ... occurrences, and `done` prints one summary line per group that
repeated. The rules themselves are unknown here: the command layer builds this tap with a spec and passes it to
the proxy run.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable

from analyzer.capture.records import ConnectionEvent, LineRecord
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding
from analyzer.protocol.spec import ApiSpec, Severity
from analyzer.proxy.taps import Console, NoteLevel, ProxyInfo, Tap

_LEVEL = {Severity.ERROR: NoteLevel.ERROR, Severity.WARNING: NoteLevel.WARNING, Severity.INFO: NoteLevel.INFO}


def format_finding(f: Finding) -> str:
    where = f"conn {f.connection}" if f.connection is not None else "capture"
    if f.line is not None:
        where += f" {f.direction or ''} line {f.line}".rstrip()
    return f"{f.code} {f.rule} [{f.severity.label}] {where}: {f.message}"


class LiveChecker(Tap):
    """Feeds a `Checker` from the proxy's hooks and notes its findings on `console`, grouped."""

    def __init__(self, console: Console, spec: ApiSpec, config: CheckConfig | None = None, tick_s: float = 1.0,
                 clock: Callable[[], int] = time.time_ns) -> None:
        self.console = console
        self.checker = Checker(spec, config)
        self.tick_s = tick_s
        self.clock = clock
        self.counts: dict[tuple[str, str | None, str], int] = {}
        self.firsts: dict[tuple[str, str | None, str], Finding] = {}
        self.findings = 0
        self._timer: asyncio.TimerHandle | None = None
        self._stopped = False

    # -------------------------------------------------------------------------------------------- hooks

    def running(self, info: ProxyInfo) -> None:
        try:
            loop = asyncio.get_running_loop()
        except RuntimeError:
            return
        self._timer = loop.call_later(self.tick_s, self._on_timer)

    def line(self, record: LineRecord) -> None:
        self._report(self.checker.feed(record))

    def connection(self, event: ConnectionEvent) -> None:
        self._report(self.checker.feed(event))

    def done(self) -> None:
        self._stopped = True
        if self._timer is not None:
            self._timer.cancel()
        self._report(self.checker.finish())
        for key, n in self.counts.items():
            if n > 1:
                f = self.firsts[key]
                self.console.note(f"{f.code} {f.rule}: {n} times in all ({f.topic or 'no topic'})", _LEVEL[f.severity])

    # -------------------------------------------------------------------------------------------- internals

    def _on_timer(self) -> None:
        if self._stopped:
            return
        try:
            self._report(self.checker.tick(self.clock()))
        finally:
            loop = asyncio.get_running_loop()
            self._timer = loop.call_later(self.tick_s, self._on_timer)

    def _report(self, findings: list[Finding]) -> None:
        for f in findings:
            self.findings += 1
            key = f.group_key
            n = self.counts.get(key, 0) + 1
            self.counts[key] = n
            if n == 1:
                self.firsts[key] = f
                self.console.note(format_finding(f), _LEVEL[f.severity])
            elif _is_power_of_ten(n):
                self.console.note(f"{f.code} {f.rule}: {n} times so far (latest conn {f.connection} line {f.line})",
                                  _LEVEL[f.severity])


def _is_power_of_ten(n: int) -> bool:
    while n >= 10 and n % 10 == 0:
        n //= 10
    return n == 1
