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
from foxglove.channels import FrameTransformsChannel, JointStatesChannel, SceneUpdateChannel
from foxglove.mcap import MCAPWriteOptions
from foxglove.messages import SceneEntityDeletion, SceneEntityDeletionType, SceneUpdate
from orjson import dumps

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
from analyzer.foxglove.topics import Conversation, timestamp
from analyzer.motion import KinematicReplay, MoveTrace
from analyzer.motion.trace import motion_samples
from analyzer.protocol.records import ConnectionEvent, Direction, LineRecord
from analyzer.protocol.spec import ApiSpec

TOPIC_DESCRIPTION = "/robot_description"
TOPIC_GEOMETRY = "/rapidplan/geometry"
TOPIC_SCENE = "/rapidplan/scene"
TOPIC_CONTACTS = "/rapidplan/contacts"
DEFAULT_RATE_HZ = 30.0
MAX_FINDINGS = 200_000  # findings are written in time order at the end: held until then, bounded
DESCRIPTION_SCHEMA: dict[str, Any] = {
    "title": "std_msgs/String",
    "description": "The robot's URDF text (as ROS publishes robot_description), for the 3-D panel's URDF layer.",
    "type": "object",
    "properties": {"data": {"type": "string"}},
    "required": ["data"],
}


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


class _Robot:
    """The channels of one robot and the last time written on them."""

    def __init__(self, name: str, scene: sc.RobotScene, ctx: foxglove.Context) -> None:
        self.name = name
        self.scene = scene
        self.tf = FrameTransformsChannel(f"/rapidplan/{name}/tf", context=ctx)
        self.joints = JointStatesChannel(f"/rapidplan/{name}/joints", context=ctx)
        self.target = SceneUpdateChannel(f"/rapidplan/{name}/target", context=ctx)
        self.last_tf = 0
        self.last_target = 0
        self.shown = False  # a configuration of it has been written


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
        self.robots: dict[str, _Robot] = {}
        self._contacts: list[tuple[str, int, MoveTrace, bool]] = []  # robot, time, trace, collision?
        self._checkers: dict[str, CollisionChecker] = {}
        self._scene: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self._cell_boxes = {o.name: o for o in cell.obstacles if o.shape is Shape.BOX} if cell is not None else {}
        if cell is not None:
            self.replay = motion_replay(self.checker.ctx)
            assert self.replay is not None
            self.replay.trace = []
            self.replay.observations = []
            names = sc.frame_names(cell)
            for name, robot in cell.robots.items():
                self.robots[name] = _Robot(name, sc.RobotScene(name, robot, names[name]), ctx)
            self.geometry = SceneUpdateChannel(TOPIC_GEOMETRY, context=ctx)
            self.scene_ch = SceneUpdateChannel(TOPIC_SCENE, context=ctx)
            self.contacts = SceneUpdateChannel(TOPIC_CONTACTS, context=ctx)
            self.descriptions = {
                name: foxglove.Channel(TOPIC_DESCRIPTION if len(cell.robots) == 1 else f"{TOPIC_DESCRIPTION}/{name}",
                                       schema=DESCRIPTION_SCHEMA, message_encoding="json", context=ctx)
                for name in cell.robots}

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
            if self.replay.scene is not self._scene:
                self._scene_update(self.replay.scene, t)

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
        return self.stats

    # ------------------------------------------------------------------------------------------ helpers

    def _keep(self, found: list[Finding]) -> None:
        room = MAX_FINDINGS - len(self.findings)
        if room < len(found):
            self.stats.findings_dropped += len(found) - max(room, 0)
            found = found[:max(room, 0)]
        self.findings.extend(found)

    def _start(self, t: int) -> None:
        """What a cell gives before the first record: URDF, link geometry, obstacles, robot bases."""
        if self.cell is None:
            return
        for name, rb in self.robots.items():
            self.descriptions[name].log(dumps({"data": rb.scene.urdf_text}), log_time=t)
            rb.tf.log(rb.scene.transforms(None, t), log_time=t)
        self.geometry.log(SceneUpdate(entities=[e for rb in self.robots.values() for e in rb.scene.link_entities(t)]),
                          log_time=t)
        static = [sc.obstacle_prims(o).entity(sc.CELL_FRAME, f"obstacle/{o.name}", t)
                  for o in self.cell.obstacles if o.shape is not Shape.BOX]
        self.scene_ch.log(SceneUpdate(entities=static), log_time=t)
        self.stats.messages += 3 + 2 * len(self.robots)
        if self.replay is not None:
            self._scene_update(self.replay.scene, t)

    def _scene_update(self, scene: dict[str, tuple[np.ndarray, np.ndarray]], t: int) -> None:
        """The boxes as the replay knows them now: deletions for the removed, entities for the new or changed."""
        old = self._scene
        deletions = [SceneEntityDeletion(timestamp=timestamp(t), type=SceneEntityDeletionType.MatchingId,
                                         id=f"box/{n}") for n in old if n not in scene]
        entities = [sc.box_entity(n, size, pose, t, session=self._is_session_box(n, size, pose))
                    for n, (size, pose) in scene.items()
                    if n not in old or old[n][0] is not size or old[n][1] is not pose]
        self._scene = scene
        if deletions or entities:
            self.scene_ch.log(SceneUpdate(deletions=deletions, entities=entities), log_time=t)
            self.stats.messages += 1

    def _is_session_box(self, name: str, size: np.ndarray, pose: np.ndarray) -> bool:
        """Added by the session (AddBox), or a cell box the session replaced."""
        o = self._cell_boxes.get(name)
        return o is None or not (np.allclose(o.size_mm, size) and np.allclose(o.pose, pose))

    def _drain(self) -> None:
        assert self.replay is not None and self.replay.trace is not None
        traces, self.replay.trace[:] = list(self.replay.trace), []
        for tr in traces:
            rb = self.robots.get(tr.robot)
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
                self._sample(rb, t, q)
            if tr.collision is not None:
                self._contacts.append((tr.robot, tr.collision[0], tr, True))
            elif tr.closest is not None and tr.closest[3] < tr.margin_mm:
                self._contacts.append((tr.robot, tr.closest[0], tr, False))

    def _observed(self) -> None:
        """Configurations the controller reported while its robot stood still (those during a move are in the
        move's trace, which comes at its end)."""
        assert self.replay is not None and self.replay.observations is not None
        seen, self.replay.observations[:] = list(self.replay.observations), []
        for robot, t, q, moving in seen:
            rb = self.robots.get(robot)
            if rb is not None and not moving:
                self._sample(rb, t, q)

    def _sample(self, rb: _Robot, t: int, q: np.ndarray) -> None:
        if t < rb.last_tf:
            return  # never back in time on a channel (a move resolved late, overlapping the next)
        if not rb.shown:
            # Until the capture first reveals where the robot is, it is drawn there, from the capture's start
            # (not drawn at all, it looks like a broken export; the joint states say when it became known).
            rb.shown = True
            if t > self.first_ns:
                rb.tf.log(rb.scene.transforms(q, self.first_ns), log_time=self.first_ns)
                self.stats.messages += 1
        rb.last_tf = t
        rb.tf.log(rb.scene.transforms(q, t), log_time=t)
        rb.joints.log(rb.scene.joint_states(q, t), log_time=t)
        self.stats.robot_samples += 1
        self.stats.messages += 2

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
