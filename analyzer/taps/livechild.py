"""The live checker's child process: encoded records in, console notes out (see livecheck.py for the proxy side).

The pipe carries messages of a horizon (8 bytes, signed: "everything recorded up to then has been sent", -1
for none: the child's timer never runs ahead of it) and a batch of records in the recorder's binary packing
(analyzer.capture.codec.pack), and an empty message as the end of input. The child answers with small
JSON messages: `ready`, `note` (a finding or trouble, for the console), `mode` (the mode the RP3xx rules follow,
for the live view's header), `robots` (each robot's state as the tracker follows it, for the Foxglove view), with
a cell model and a viewer `motion` (configurations as the kinematic replay learns them: each one a reply
reported, at once, and each finished move's samples at `motion_hz`, at its DelayedResponse; rows of robot, time,
joints in mm/deg) and `boxes` (the cell's boxes as the session changed them), and `end`.
"""

from __future__ import annotations

import contextlib
import signal
import struct
import time
from collections.abc import Callable
from functools import partial
from multiprocessing.connection import Connection
from typing import Any

from orjson import dumps

from analyzer.capture.codec import unpack
from analyzer.capture.writerprocess import below_forwarding
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding, FindingGroups
from analyzer.checks.modes import current_mode, robot_rows, tracked_state
from analyzer.protocol.records import ChunkFramer, GapRecord, LineRecord, Record, TapRecord
from analyzer.protocol.spec import ApiSpec, Severity
from analyzer.proxy.tap import NoteLevel

LEVELS = {lv.value: lv for lv in NoteLevel}
END = b""  # end of input for the child: finish() and report
_LEVEL = {Severity.ERROR: NoteLevel.ERROR, Severity.WARNING: NoteLevel.WARNING, Severity.INFO: NoteLevel.INFO}


def format_finding(f: Finding) -> str:
    where = f"conn {f.connection}" if f.connection is not None else "capture"
    if f.line is not None:
        where += f" {f.direction or ''} line {f.line}".rstrip()
    return f"{f.code} {f.rule} [{f.severity.label}] {where}: {f.message}"


_HORIZON = struct.Struct("<q")


def message(horizon_ns: int | None, packed: bytes) -> bytes:
    """One pipe message: the horizon (None: no news of it) and the packed records."""
    return _HORIZON.pack(-1 if horizon_ns is None else horizon_ns) + packed


def read_message(msg: bytes) -> tuple[int | None, list[TapRecord]]:
    (h,) = _HORIZON.unpack_from(msg)
    return (None if h < 0 else h), unpack(msg[_HORIZON.size:])  # type: ignore[return-value]


class _Notes:
    """Findings -> console notes, grouped as `check` groups them (`FindingGroups`): the first occurrence in
    full, repeats only at 10, 100, 1000, ... occurrences, and one summary line per group that repeated."""

    def __init__(self, note: Callable[[str, NoteLevel], None]) -> None:
        self.note = note
        self.groups = FindingGroups()

    @property
    def findings(self) -> int:
        return self.groups.total

    def report(self, findings: list[Finding]) -> None:
        for f in findings:
            n = self.groups.add(f).count
            if n == 1:
                self.note(format_finding(f), _LEVEL[f.severity])
            elif _is_power_of_ten(n):
                self.note(f"{f.code} {f.rule}: {n} times so far (latest conn {f.connection} line {f.line})",
                          _LEVEL[f.severity])

    def summary(self) -> None:
        for g in self.groups.in_order():
            if g.count > 1:
                f = g.first
                self.note(f"{f.code} {f.rule}: {g.count} times in all ({f.topic or 'no topic'})", _LEVEL[f.severity])


def _feed(record: Record, checker: Checker) -> list[Finding]:
    return checker.feed(record)


class LiveRun:
    """A `Checker` with the live semantics: our own gap markers give no finding, a checker that raises is switched
    off with one loud note. Used in the child process, and inline when there is no proxy."""

    def __init__(self, checker: Checker | None, note: Callable[[str, NoteLevel], None]) -> None:
        self.checker = checker
        self.note = note
        self.framer = ChunkFramer()  # the proxy's chunks into the capture's lines, as the recorder frames them
        self.grouper = _Notes(note)
        self.failed = checker is None
        self.said_unpaired = False

    def feed(self, record: TapRecord) -> None:
        for framed in self.framer.feed(record):
            if type(framed) is LineRecord and framed.line.offset:
                continue  # a later piece of a line over 64 KiB: the checker reads only the first piece
            # our own skip marker (a gap) resynchronises pairing and gives no finding
            self.guarded(partial(_feed, framed), report=type(framed) is not GapRecord)

    def guarded(self, fn: Callable[[Checker], list[Finding]], report: bool = True) -> None:
        if self.failed or self.checker is None:
            return
        try:
            findings = fn(self.checker)
        except Exception as e:  # a checker bug must never reach the proxy; say so once and stop checking
            self.failed = True
            self.note(f"LIVE CHECK FAILED and is switched off ({e!r}); still forwarding and recording",
                      NoteLevel.ERROR)
            return
        if report:
            self.grouper.report(findings)
        if not self.said_unpaired and self.checker.unpaired:
            self.said_unpaired = True
            self.note("pairing suspended: more requests outstanding on one connection than the checker tracks; "
                      "their replies are counted, not checked (no finding is made of them)", NoteLevel.WARNING)

    def finish(self) -> None:
        self.guarded(lambda c: c.finish())
        self.grouper.summary()


class _Motion:
    """What the kinematic replay of a checker with a cell learns of the robots' motion, as the child's messages."""

    def __init__(self, checker: Checker, rate_hz: float) -> None:
        from analyzer.checks.cellmodel import motion_replay

        self.rate_hz = rate_hz
        self.replay = motion_replay(checker.ctx)
        self.boxes: object = None
        if self.replay is not None:
            self.replay.trace = []
            self.replay.observations = []

    def news(self) -> list[bytes]:
        r = self.replay
        if r is None or r.trace is None or r.observations is None:
            return []
        from analyzer.motion.trace import motion_samples

        rows = [[robot, t, q.tolist()] for robot, t, q, _moving in r.observations]
        for tr in r.trace:
            rows.extend([tr.robot, t, q.tolist()] for t, q in motion_samples(tr, self.rate_hz))
        r.observations.clear()
        r.trace.clear()
        out = []
        if rows:
            rows.sort(key=lambda row: row[1])
            out.append(dumps({"motion": rows}))
        if r.scene is not self.boxes:
            self.boxes = r.scene
            out.append(dumps({"boxes": {n: [size.tolist(), pose.tolist()] for n, (size, pose) in r.scene.items()}}))
        return out


def child_main(inbox: Connection, outbox: Connection, spec: ApiSpec, config: CheckConfig | None, tick_s: float,
                clock: Callable[[], int], checker_class: type[Checker],
                metadata: dict[str, str] | None = None, cell_path: str | None = None,
                motion_hz: float = 30.0) -> None:
    """The checker process: batches of encoded records in, console notes (small JSON) out. Ends at the end
    marker (after finish) or when the proxy process is gone (its end of the pipe closes)."""
    for n in ("SIGINT", "SIGTERM", "SIGHUP"):  # Ctrl-C (a closed terminal) reaches the whole group: the proxy stops us
        sig = getattr(signal, n, None)
        if sig is None:
            continue
        with contextlib.suppress(ValueError, OSError, AttributeError):
            signal.signal(sig, signal.SIG_IGN)
    below_forwarding()  # advisory: the proxy (and the machine's other work) preempts it at once
    def note(text: str, level: NoteLevel) -> None:
        outbox.send_bytes(dumps({"note": text, "level": level.value}))

    cell = None
    if cell_path is not None:
        try:
            from analyzer.cell import load_cell

            cell = load_cell(cell_path)
        except Exception as e:  # checked by `record` before it started; a file changed since is said, not fatal
            note(f"live check: the cell model cannot be loaded ({e}); checking without it (no RP4xx live, no "
                 "robot motion)", NoteLevel.WARNING)
    checker: Checker | None = None
    motion: _Motion | None = None
    try:
        checker = checker_class(spec, config, cell=cell)
        if metadata:
            checker.describe_capture(metadata)
        if cell is not None and motion_hz > 0:  # a viewer wants it (tracing costs collision queries)
            motion = _Motion(checker, motion_hz)
    except Exception as e:
        note(f"LIVE CHECK FAILED to start ({e!r}); still forwarding and recording", NoteLevel.ERROR)
    live = LiveRun(checker, note)
    outbox.send_bytes(b'{"ready":true}')
    monotonic = time.monotonic
    next_tick = monotonic() + tick_s
    mode: str | None = None
    robots: dict[str, Any] = {}
    # The timer's "now" is never later than what the proxy has sent us: while we (or the sender) are behind, a
    # request whose reply is still in the pipe must not look overdue. Our own lag is never a missing-response.
    horizon = 0

    def now() -> int:
        return min(clock(), horizon)

    while True:
        wait = next_tick - monotonic()
        if wait <= 0 or not inbox.poll(wait):
            next_tick = monotonic() + tick_s
            live.guarded(lambda c: c.tick(now()))
            continue
        try:
            msg = inbox.recv_bytes()
        except (EOFError, OSError):  # the proxy process is gone
            return
        if msg == END:
            live.finish()
            outbox.send_bytes(dumps({"end": {"findings": live.grouper.findings}}))
            return
        h, records = read_message(msg)
        for rec in records:
            if not live.failed:
                live.feed(rec)
            if monotonic() >= next_tick:  # a long batch (slow checker, backlog) must not starve the timer
                next_tick = monotonic() + tick_s
                live.guarded(lambda c: c.tick(now()))
        if h is not None:  # the message's records are all in: the clock may move on to its horizon
            horizon = max(horizon, h)
        if checker is not None and not live.failed:  # the mode the RP3xx rules follow, for the console's header
            now_mode = current_mode(checker.ctx)
            if now_mode is not None and now_mode != mode:
                mode = now_mode
                outbox.send_bytes(dumps({"mode": mode}))
            state = tracked_state(checker.ctx)
            rows = robot_rows(state) if state is not None else {}
            if rows and rows != robots:
                robots = rows
                outbox.send_bytes(dumps({"robots": rows}))
            if motion is not None:
                for news in motion.news():
                    outbox.send_bytes(news)


def _is_power_of_ten(n: int) -> bool:
    while n >= 10 and n % 10 == 0:
        n //= 10
    return n == 1
