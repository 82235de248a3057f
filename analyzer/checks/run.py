"""Offline check of a capture: records -> Checker (+ Session tables) -> grouped findings, in one pass."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from analyzer.capture.reader import ReadReport, read_metadata, read_records
from analyzer.checks.cellmodel import motion_replay
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import FindingGroups
from analyzer.checks.modes import state_mode
from analyzer.protocol.messages import MOVE_TOPICS
from analyzer.protocol.records import Direction, LineRecord
from analyzer.protocol.spec import ApiSpec, RuleMeta, Severity

if TYPE_CHECKING:  # the tables need pandas, which `check --format json` (CI) never imports: 0.5 s of its start
    from analyzer.capture.session import Session
    from analyzer.capture.summary import Progress
    from analyzer.checks.specdiff import SpecDiff


_MOVE = re.compile(rb"topic\s*:\s*['\"]?(?:" + b"|".join(t.encode() for t in sorted(MOVE_TOPICS)) + rb")\b")


def tune_gc_for_batch() -> None:
    """For the batch commands (check, report, spec-diff, diff): collect the young generation far less often.

    A check keeps long-lived caches and tables while it allocates small objects for every line, so the default
    thresholds make the collector walk them over and over: 12% of `check` on the 1M-line benchmark. mypy does
    the same for its batch runs. Process-wide, so only the CLI calls it, never the library.
    """
    import gc

    gc.set_threshold(100_000, 50, 50)


@dataclass
class CheckResult:
    capture: str
    spec: ApiSpec
    groups: FindingGroups
    lines: int
    requests: int
    connections: int
    session: Session | None
    replay: Any = None  # the kinematic replay with per-move traces (analyzer.motion), when a cell was given
    first_ns: int | None = None  # time of the first and last record read (None: nothing readable)
    last_ns: int | None = None
    problems: tuple[str, ...] = ()  # one line per damaged file (RP503 says the same as a finding)
    spec_diff: SpecDiff | None = None  # with check_capture(spec_diff=True): the same pass's spec-diff
    report: ReadReport | None = None  # what reading the files found: damage, a lost tail, bytes unread
    moves_unchecked: bool = False  # the capture holds Move/CombinedMove requests and no cell was given
    modes: list[tuple[int, str | None]] | None = None  # with check_capture(modes=True): `ModeBand.points`

    def skipped_rules(self) -> list[RuleMeta]:
        """The kinematic rules (RP4xx) that did not run because no cell model was given, when there were moves
        for them to check: `check` says so rather than let a clean result read as "the moves were fine"."""
        if not self.moves_unchecked:
            return []
        return [m for m in self.spec.catalog.rules if m.code.startswith("RP4")]

    def counts(self) -> dict[Severity, int]:
        return self.groups.counts()

    @property
    def failed(self) -> bool:
        return self.counts()[Severity.ERROR] > 0


class ModeBand:
    """The controller mode over a capture as the RP3xx tracker's state holds it: `points` are (time_ns, mode) at
    each change, mode None while unknown. Read after each controller line: the tracker changes only on replies."""

    __slots__ = ("_ctx", "_last", "points")

    def __init__(self, checker: Checker) -> None:
        self._ctx = checker.ctx
        self._last: str | None = None
        self.points: list[tuple[int, str | None]] = []

    def after(self, time_ns: int) -> None:
        m = state_mode(self._ctx)
        if m != self._last:
            self._last = m
            self.points.append((time_ns, m))


def check_capture(paths: Sequence[Path], spec: ApiSpec, config: CheckConfig | None = None, capture: str = "",
                  session: bool = True, cell: Any = None, spec_diff: bool = False,
                  every: bool = False, progress: Progress | None = None, modes: bool = False) -> CheckResult:
    """Check the files of one capture; CaptureError propagates for files that cannot be read at all.

    `spec_diff` (the fleet batch) also collects spec-diff's rows in the same pass, through the checker's observer
    slot, which the Session tables need otherwise: it requires `session=False` and every RP3xx rule enabled.
    `every`: keep each occurrence of a grouped finding (FindingGroup.every), for the report's timeline.
    `modes`: follow the RP3xx tracker's mode through the pass (`ModeBand`), for the report's mode band.
    `progress(paths, records)` wraps the record stream (the CLI's progress bar)."""
    meta = read_metadata(paths)
    builder = None
    if session:
        from analyzer.capture.session import SessionBuilder

        builder = SessionBuilder()
    collector = None
    if spec_diff:
        if builder is not None:
            raise ValueError("check_capture: spec_diff needs session=False")
        from analyzer.checks.specdiff import SpecDiffCollector

        collector = SpecDiffCollector(spec)
    checker = Checker(spec, config, builder if builder is not None else collector, cell=cell)
    if collector is not None:
        collector.checker = checker
    if meta and meta[0]:
        checker.describe_capture(meta[0])
    replay = None
    if cell is not None and builder is not None:  # a report will show the kinematic panels: trace each move
        replay = motion_replay(checker.ctx)
        assert replay is not None
        replay.trace = []
    band = ModeBand(checker) if modes else None
    groups = FindingGroups(every)
    report = ReadReport()
    feed = checker.feed
    add = groups.add
    records = read_records(paths, report)
    if progress is not None:
        records = iter(progress(paths, records))
    look_for_moves = cell is None  # until the first one: the note costs one search per client line before it
    moves = False
    first_ns = None
    for r in records:
        if first_ns is None:
            first_ns = r.time_ns
        if (look_for_moves and type(r) is LineRecord and r.direction is Direction.CLIENT
                and _MOVE.search(r.line.data) is not None):
            look_for_moves, moves = False, True
        for f in feed(r):
            add(f)
        if band is not None and type(r) is LineRecord and r.direction is Direction.CONTROLLER:
            band.after(r.time_ns)
    for f in checker.finish(report):
        add(f)
    sess = builder.build(paths, report, meta) if builder is not None else None
    name = capture or ", ".join(str(p) for p in paths)
    return CheckResult(name, spec, groups, checker.lines, checker.requests, len(checker.connections), sess, replay,
                       first_ns, checker.last_time_ns if first_ns is not None else None, tuple(report.problems),
                       collector.result(name, report) if collector is not None else None, report, moves,
                       band.points if band is not None else None)
