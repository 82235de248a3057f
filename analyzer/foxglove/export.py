"""`export --foxglove`: a capture as a derived MCAP of Foxglove's well-known messages (the capture is only read).

How this works: one pass over the capture's records feeds the checker (with the cell when given, tracing every
checked move, exactly as `check --cell` and the report do) and writes, through the foxglove-sdk MCAP writer on a
context of its own:

- every record on `/rapidplan/log`, and the mode and robot state where the RP3xx tracker's view changed after a
  record (topics.py);
- with a cell, at the first record: the URDF text (`/robot_description`), the links' geometry locked to their
  frames (`/rapidplan/geometry`), the cell's obstacles and boxes (`/rapidplan/scene`) and each robot's base; then
  each move as the replay traced it, as soon as it is checked: frame transforms (`/rapidplan/<robot>/tf`) and
  joint states (`/rapidplan/<robot>/joints`) at `rate_hz` along the move (direct moves interpolate between the
  checked path's samples; roadmap and planning moves, whose path is the controller's, hold each known
  configuration until the next: no invented path), its planned target as a translucent robot from the move's
  start to its end (`/rapidplan/<robot>/target`), and AddBox/RemoveBoxes as scene updates at their Response;
- at the end, the findings in time order (`/rapidplan/findings`), and for each collision (RP402) and clearance
  finding (RP403) a red sphere at the contact (coal's contact point; for a near miss the middle of the nearest
  points) with the finding as metadata (`/rapidplan/contacts`).

Each channel's log times never go back. The file is written beside OUT and renamed into place at the end, so an
interrupted export leaves no half file under OUT's name; OUT may not be a capture.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import foxglove
import numpy as np
from foxglove.channels import SceneUpdateChannel
from foxglove.mcap import MCAPWriteOptions
from foxglove.messages import SceneEntityDeletion, SceneEntityDeletionType, SceneUpdate

from analyzer import __version__
from analyzer.capture import CaptureError
from analyzer.capture.reader import ReadReport, read_records
from analyzer.cell import Cell, CollisionChecker, Shape
from analyzer.checks.cellmodel import motion_replay
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding
from analyzer.checks.modes import tracked_state
from analyzer.checks.run import tune_gc_for_batch
from analyzer.foxglove import scene as sc
from analyzer.foxglove.cellview import CellView
from analyzer.foxglove.topics import Conversation, timestamp
from analyzer.motion import KinematicReplay, MoveTrace
from analyzer.motion.trace import motion_samples
from analyzer.protocol.records import ConnectionEvent, Direction, LineRecord
from analyzer.protocol.spec import ApiSpec

TOPIC_CONTACTS = "/rapidplan/contacts"
DEFAULT_RATE_HZ = 30.0
MAX_FINDINGS = 200_000  # findings are written in time order at the end: held until then, bounded


class ExportError(Exception):
    """A one-line reason the export cannot be written (the command prints it, exit 2)."""


@dataclass(slots=True)
class ExportStats:
    lines: int = 0
    records: int = 0
    findings: int = 0
    findings_dropped: int = 0
    moves: int = 0
    robot_samples: int = 0
    contacts: int = 0
    messages: int = 0
    seconds: float = 0.0
    problems: list[str] = field(default_factory=list)


class FoxgloveExport:
    """Feed records in capture order (`feed`), then `finish()`; everything goes to `writer`'s context."""

    def __init__(self, ctx: foxglove.Context, spec: ApiSpec, cell: Cell | None = None, config: CheckConfig | None = None,
                 rate_hz: float = DEFAULT_RATE_HZ) -> None:
        self.ctx = ctx
        self.cell = cell
        self.rate_hz = rate_hz
        self.stats = ExportStats()
        self.conv = Conversation(ctx)
        self.checker = Checker(spec, config, None, cell=cell)
        self.findings: list[Finding] = []
        self.last_ns = 0
        self.first_ns = 0
        self._started = False
        self.replay: KinematicReplay | None = None
        self.view: CellView | None = None
        self._contacts: list[tuple[str, int, MoveTrace, bool]] = []  # robot, time, trace, collision?
        self._checkers: dict[str, CollisionChecker] = {}
        if cell is not None:
            self.replay = motion_replay(self.checker.ctx)
            assert self.replay is not None
            self.replay.trace = []
            self.replay.observations = []
            self.view = CellView(cell, ctx)
            self.contacts = SceneUpdateChannel(TOPIC_CONTACTS, context=ctx)

    # ------------------------------------------------------------------------------------------ input

    def feed(self, r: Any) -> None:
        t = r.time_ns
        if not self._started:
            self._started = True
            self.first_ns = t
            self._start(t)
        if t > self.last_ns:
            self.last_ns = t
        self.stats.records += 1
        self.conv.record(r)
        kind = type(r)
        if kind is LineRecord:
            self.stats.lines += 1
        found = self.checker.feed(r)
        if found:
            self._keep(found)
        if (kind is LineRecord and r.direction is Direction.CONTROLLER) or kind is ConnectionEvent:
            self.conv.state(tracked_state(self.checker.ctx), t)
        if self.replay is not None:
            if self.replay.observations:
                self._observed()
            if self.replay.trace:
                self._drain()
            assert self.view is not None
            if self.replay.scene is not self.view.boxes:
                self.view.update_boxes(self.replay.scene, t)

    def finish(self, report: ReadReport | None = None) -> ExportStats:
        found = self.checker.finish(report)
        if found:
            self._keep(found)
        if self.replay is not None and self.replay.trace:
            self._drain()
        end = self.last_ns
        self.findings.sort(key=lambda f: f.time_ns if f.time_ns is not None else end)
        for f in self.findings:
            self.conv.finding(f, f.time_ns if f.time_ns is not None else end)
        self.stats.findings = len(self.findings)
        if self.replay is not None:
            self._write_contacts()
        self.stats.messages += self.conv.messages
        if self.view is not None:
            self.stats.messages += self.view.messages
            self.stats.robot_samples = self.view.samples
        return self.stats

    # ------------------------------------------------------------------------------------------ helpers

    def _keep(self, found: list[Finding]) -> None:
        room = MAX_FINDINGS - len(self.findings)
        if room < len(found):
            self.stats.findings_dropped += len(found) - max(room, 0)
            found = found[:max(room, 0)]
        self.findings.extend(found)

    def _start(self, t: int) -> None:
        if self.view is not None:
            self.view.start(t)
            assert self.replay is not None
            self.view.update_boxes(self.replay.scene, t)

    def _drain(self) -> None:
        assert self.replay is not None and self.replay.trace is not None
        traces, self.replay.trace[:] = list(self.replay.trace), []
        assert self.view is not None
        for tr in traces:
            rb = self.view.robots.get(tr.robot)
            if rb is None:
                continue
            self.stats.moves += 1
            samples = motion_samples(tr, self.rate_hz)
            if not samples:
                continue
            t0, t1 = samples[0][0], samples[-1][0]
            if t0 >= rb.last_target and not tr.label.endswith("(stopped)"):
                rb.target.log(SceneUpdate(entities=[rb.scene.ghost(samples[-1][1], t0, tr.label)]), log_time=t0)
                rb.target.log(SceneUpdate(deletions=[SceneEntityDeletion(
                    timestamp=timestamp(t1), type=SceneEntityDeletionType.MatchingId, id=f"{tr.robot}/target")]),
                    log_time=t1)
                rb.last_target = t1
                self.stats.messages += 2
            for t, q in samples:
                self.view.sample(tr.robot, t, q)
            if tr.collision is not None:
                self._contacts.append((tr.robot, tr.collision[0], tr, True))
            elif tr.closest is not None and tr.closest[3] < tr.margin_mm:
                self._contacts.append((tr.robot, tr.closest[0], tr, False))

    def _observed(self) -> None:
        """Configurations the controller reported while its robot stood still (those during a move are in the
        move's trace, which comes at its end)."""
        assert self.replay is not None and self.replay.observations is not None and self.view is not None
        seen, self.replay.observations[:] = list(self.replay.observations), []
        for robot, t, q, moving in seen:
            if not moving:
                self.view.sample(robot, t, q)

    def contact_point(self, tr: MoveTrace, collision: bool) -> np.ndarray | None:
        """Where the traced move's robot touches (or comes closest to) the pair the checker named."""
        assert self.cell is not None
        ck = self._checkers.get(tr.robot)
        if ck is None:
            ck = self._checkers[tr.robot] = CollisionChecker(
                self.cell.robot(tr.robot), [o for o in self.cell.obstacles if o.shape is not Shape.BOX],
                horizon_mm=self.cell.safety.clearance_margin_mm, threads=1)
        ck.clear_scene()
        for name, size, pose in tr.scene:
            ck.add_box(name, [float(v) for v in size], pose)
        which = tr.collision if collision else tr.closest
        assert which is not None
        return ck.contact_point_mm(which[1], which[2])

    def _write_contacts(self) -> None:
        by_key: dict[tuple[str, int], Finding] = {}
        for f in self.findings:
            if f.rule in ("collision", "clearance-below-margin") and f.time_ns is not None:
                by_key.setdefault((f.rule, f.time_ns), f)
        out = []
        for robot, t, tr, collision in self._contacts:
            hit = by_key.get(("collision" if collision else "clearance-below-margin", t))
            if hit is None or not hit.message.startswith(f"{robot} move seq {tr.seq}"):
                continue  # no finding says so (the rule is off, or the trace is not the finding's)
            f = hit
            p = self.contact_point(tr, collision)
            if p is None:
                continue
            which = tr.collision if collision else tr.closest
            assert which is not None
            pair = which[2]
            meta = [("code", f.code), ("rule", f.rule), ("severity", f.severity.label), ("message", f.message),
                    ("connection", str(f.connection)), ("line", str(f.line)), ("direction", str(f.direction)),
                    ("time_ns", str(t)), ("robot", robot), ("seq", str(tr.seq)),
                    ("pair", f"{pair[0]} / {pair[1]}" if pair else "?"),
                    ("contact_mm", "[" + ", ".join(f"{float(v):.2f}" for v in p) + "]")]
            out.append((t, sc.marker(p, f"{f.code}/{robot}/{tr.seq}/{t}", t, collision, meta)))
        out.sort(key=lambda x: x[0])
        for t, e in out:
            self.contacts.log(SceneUpdate(entities=[e]), log_time=t)
            self.stats.contacts += 1
            self.stats.messages += 1


def export_capture(paths: Sequence[Path], out: Path, spec: ApiSpec, cell: Cell | None = None,
                   config: CheckConfig | None = None, rate_hz: float = DEFAULT_RATE_HZ) -> ExportStats:
    """Write the Foxglove MCAP for the capture `paths` to `out`. Raises ExportError (one line)."""
    if rate_hz <= 0:
        raise ExportError("the robot sample rate must be positive")
    out = Path(out)
    resolved = {Path(p).resolve() for p in paths}
    if out.resolve() in resolved:
        raise ExportError(f"{out}: is the capture itself; the Foxglove export is a derived file (choose another name)")
    if out.exists() and _is_capture(out):
        raise ExportError(f"{out}: is a rapidplan-analyzer capture; it is never overwritten (choose another name)")
    tmp = out.with_name(f".{out.name}.partial")
    started = time.perf_counter()
    tune_gc_for_batch()  # as `check` runs: one pass over a capture, few long-lived objects
    ctx = foxglove.Context()
    try:
        writer = foxglove.open_mcap(tmp, allow_overwrite=True, context=ctx,
                                    writer_options=MCAPWriteOptions(profile="", compression_threads=0))
    except Exception as e:  # the SDK raises its own error types with the OS message
        raise ExportError(f"cannot write {out}: {e}") from None
    ok = False
    try:
        exp = FoxgloveExport(ctx, spec, cell, config, rate_hz)
        report = ReadReport()
        for r in read_records(paths, report):
            exp.feed(r)
        stats = exp.finish(report)
        stats.problems = list(report.problems)
        writer.write_metadata("rapidplan-analyzer", {
            "tool_version": __version__, "source": ", ".join(str(p) for p in paths),
            "cell": str(cell.path) if cell is not None else "", "robot_rate_hz": f"{rate_hz:g}",
            "units": "metres, radians (Foxglove's); the capture's lines are verbatim"})
        writer.close()
        os.replace(tmp, out)
        ok = True
    except CaptureError as e:
        raise ExportError(str(e)) from None
    except OSError as e:
        raise ExportError(f"cannot write {out}: {e.strerror or e}") from None
    finally:
        if not ok:
            with contextlib.suppress(Exception):
                writer.close()
            with contextlib.suppress(OSError):
                tmp.unlink()
    stats.seconds = time.perf_counter() - started
    return stats


def _is_capture(path: Path) -> bool:
    from analyzer.capture.format import PROFILE

    try:
        with open(path, "rb") as f:
            from mcap.reader import make_reader

            return make_reader(f).get_header().profile == PROFILE
    except Exception:
        return False
