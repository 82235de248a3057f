"""A move's path checked against the cell: collisions, clearance, reach along linear moves, TCP speed.

Direct moves are checked along the interpolated path with the conservative `check_segment` (linear moves: IK
samples along the TCP line, each consecutive pair checked the same way); roadmap and planning moves, whose path
is the controller's, at their endpoints and at every configuration the capture observed during the move (RP410
when there is none). One collision checker per robot follows the scene of the move it checks.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from functools import partial

import numpy as np

from analyzer.cell import Cell, CollisionChecker, interpolate_joint, interpolate_linear
from analyzer.cell.geometry import Obstacle
from analyzer.motion.model import Goal, KinFinding, MoveRun, RobotState, emit, fmt, limits_text
from analyzer.motion.trace import MoveTrace, trace_move
from analyzer.protocol.spec import Confidence

SPEED_TOLERANCE = 1.05  # measured average TCP speed may exceed the cap by 5 % (capture timing) before RP406
TIMING_SLACK_NS = 20_000_000  # and the move's duration is taken 20 ms longer than captured
_NS = 1e-9
JOINT_TIME_PLAUSIBLE = 1.5  # a capture whose timing needs joints 1.5x faster than their limits is not real time


class PathChecker:
    """Checks segments a -> b of the cell's robots; findings go to `findings`, samples to `trace` when it is a
    list. `interp_default_conf` / `pose_conf`: how sure the spec is of interp's default and the pose convention."""

    def __init__(self, cell: Cell, static: Sequence[Obstacle], findings: list[KinFinding],
                 interp_default_conf: Confidence, pose_conf: Confidence) -> None:
        self.safety = cell.safety
        self.findings = findings
        self._emit = partial(emit, findings)
        self.interp_default_conf = interp_default_conf
        self.pose_conf = pose_conf
        self.trace: list[MoveTrace] | None = None
        self._static = tuple(static)
        self._checkers: dict[str, CollisionChecker] = {}
        self._applied: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}

    def _checker(self, st: RobotState, scene: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> CollisionChecker:
        robot = st.name
        ck = self._checkers.get(robot)
        if ck is None:
            ck = self._checkers[robot] = CollisionChecker(
                st.model, self._static, horizon_mm=self.safety.clearance_margin_mm)
            self._applied[robot] = {}
        applied = self._applied[robot]
        for name in [n for n in applied if n not in scene]:
            ck.remove(name)
            del applied[name]
        for name, (size, pose) in scene.items():
            cur = applied.get(name)
            if cur is None or cur[0] is not size or cur[1] is not pose:
                ck.add_box(name, [float(v) for v in size], pose)
                applied[name] = (size, pose)
        return ck

    def check(self, st: RobotState, run: MoveRun, g: Goal, a: np.ndarray | None, b: np.ndarray, conf: Confidence,
              t0: int, t1: int, delayed_line: int, observed: Sequence[tuple[int, np.ndarray]] = (),
              stop: bool = False) -> None:
        """Check one segment a -> b (b: the goal, or where a stopped move ended)."""
        model = st.model
        req = run.req
        ck = self._checker(st, run.scene)
        margin = self.safety.clearance_margin_mm
        what = f"{st.name} move seq {run.seq}" + (" (stopped early)" if stop else "")
        bad = model.within_limits(b, self.safety.joint_tolerance)
        if bad:
            self._emit("joint-limit-violation", f"{what}: goal {fmt(b)} outside the joint limits at"
                       f" {', '.join(bad)} ({limits_text(model, bad)})", req, conf, time_ns=t1,
                       key=f"{st.name}:move:{','.join(bad)}", related_line=delayed_line)
        worst: tuple[bool, float, np.ndarray, float, tuple[str, str] | None, str] | None = None

        def consider(collision: bool, dist: float, q: np.ndarray, t: float, pair: tuple[str, str] | None,
                     how: str) -> None:
            nonlocal worst
            if worst is None or (collision and not worst[0]) or (collision == worst[0] and dist < worst[1]):
                worst = (collision, dist, q, t, pair, how)

        direct = g.move_type == "direct"
        observed = [(tt, q) for tt, q in observed if t0 <= tt <= t1]
        trace_pts: list[tuple[float, np.ndarray]] = []
        if direct and a is not None:
            if g.interp == "linear":
                path, how = self._linear(st, run, a, b, t0, t1, delayed_line, conf)
            else:
                path, how = [a, b], "joint-interpolated path"
            if self.trace is not None:
                dense = (interpolate_joint(a, b, 2.0) if g.interp != "linear" else np.array(path))
                idx = np.unique(np.linspace(0, len(dense) - 1, min(len(dense), 60)).round().astype(int))
                trace_pts = [(float(i) / max(len(dense) - 1, 1), dense[i]) for i in idx]
            n = len(path) - 1
            for k in range(n):
                r = ck.check_segment(path[k], path[k + 1], max_step_deg=self.safety.joint_resolution_deg)
                consider(r.collision, r.min_distance_mm, r.config, (k + r.t) / max(n, 1), r.pair, how)
                if r.collision:
                    break
        else:
            pts = ([] if a is None else [(0.0, a, "start")]) + [(1.0, b, "goal")]
            for tt, q in observed:
                frac = 0.0 if t1 <= t0 else min(1.0, max(0.0, (tt - t0) / (t1 - t0)))
                pts.append((frac, q, "observed configuration"))
            trace_pts = sorted(((f, np.asarray(q)) for f, q, _ in pts), key=lambda x: x[0])
            for frac, q, how in pts:
                r0 = ck.check(q)
                consider(r0.collision, r0.min_distance_mm, np.asarray(q), frac, r0.pair, how)
            if not observed and not direct:
                self._emit("path-not-observed", f"{what}: {_move_kind(g.move_type)} move, the path is the controller's"
                           " and the capture shows no configuration during it: only its endpoints were checked", req,
                           Confidence.DOCUMENTED, time_ns=t1, key=f"{st.name}:{g.move_type}",
                           related_line=delayed_line)
            elif direct and a is None:
                self._emit("path-not-observed", f"{what}: direct move from an unknown configuration (none observed"
                           " before it): only its goal was checked", req, Confidence.DOCUMENTED, time_ns=t1,
                           key=f"{st.name}:direct-unknown-start", related_line=delayed_line)
        if self.trace is not None and trace_pts:
            self.trace.append(trace_move(st, run, ck, trace_pts, t0, t1, worst, stop, direct and a is not None,
                                         margin))
        if worst is None:
            return
        collision, dist, q, t, pair, how = worst
        at = int(t0 + t * (t1 - t0))
        pair_s = f"({pair[0]}, {pair[1]})" if pair else "(?)"
        c = conf
        if direct and not g.interp_given:
            c = min(c, self.interp_default_conf)
        if collision:
            if direct and not g.interp_given and a is not None and c is Confidence.ASSUMED:
                c = self._alt_interp_conf(st, run, a, b, conf, t0, t1, delayed_line, c)
            d_s = f"distance {dist:.1f} mm" if dist >= ck.contact_tolerance_mm else (
                f"in contact (< {ck.contact_tolerance_mm:g} mm)")
            self._emit("collision", f"{what}: collision {pair_s} on the {how} at t={t:.2f} of the segment, config"
                       f" {fmt(q)}, {d_s}", req, c, time_ns=at,
                       key=f"{st.name}:{pair_s}", related_line=delayed_line)
        elif dist < margin:
            self._emit("clearance-below-margin", f"{what}: clearance {dist:.1f} mm < margin {margin:g} mm between"
                       f" {pair_s} on the {how} at t={t:.2f}, config {fmt(q)}", req, c, time_ns=at,
                       key=f"{st.name}:{pair_s}", related_line=delayed_line)
        if st.vmax_mm_s:
            self._speed(st, run, g, a, b, observed, t0, t1, delayed_line, conf)

    def _alt_interp_conf(self, st: RobotState, run: MoveRun, a: np.ndarray, b: np.ndarray, conf: Confidence,
                         t0: int, t1: int, delayed_line: int, c: Confidence) -> Confidence:
        """interp was defaulted (an assumption): if the other interpolation collides too, the finding does not
        rest on the assumption."""
        ck = self._checker(st, run.scene)
        path = [q for q in interpolate_linear(a, b, st.model, self.safety.linear_resolution_mm,
                                              self.safety.joint_resolution_deg) if q is not None]
        for k in range(len(path) - 1):
            if ck.check_segment(path[k], path[k + 1], max_step_deg=self.safety.joint_resolution_deg).collision:
                return conf
        return c

    def _linear(self, st: RobotState, run: MoveRun, a: np.ndarray, b: np.ndarray, t0: int, t1: int,
                delayed_line: int, conf: Confidence) -> tuple[list[np.ndarray], str]:
        samples = interpolate_linear(a, b, st.model, self.safety.linear_resolution_mm,
                                     self.safety.joint_resolution_deg)
        missing = [k for k, q in enumerate(samples) if q is None]
        if missing:
            frac = missing[0] / max(len(samples) - 1, 1)
            self._emit("unreachable-pose", f"{st.name} move seq {run.seq}: linear move, no IK within the limits along"
                       f" the straight TCP line from t={frac:.2f} ({len(missing)} of {len(samples)} samples)",
                       run.req, min(conf, self.pose_conf), time_ns=int(t0 + frac * (t1 - t0)),
                       key=f"{st.name}:linear", related_line=delayed_line)
        return [q for q in samples if q is not None], "linear TCP path"

    def _speed(self, st: RobotState, run: MoveRun, g: Goal, a: np.ndarray | None, b: np.ndarray,
               observed: Sequence[tuple[int, np.ndarray]], t0: int, t1: int, delayed_line: int,
               conf: Confidence) -> None:
        vmax = st.vmax_mm_s
        if vmax is None or a is None:
            return
        model = st.model
        states = [(t0, a), *[(t, q) for t, q in observed if t0 < t < t1], (t1, b)]
        worst = 0.0
        for (ta, qa), (tb, qb) in itertools.pairwise(states):
            dt = (tb - ta + TIMING_SLACK_NS) * _NS
            if model.velocity is not None:
                # the capture's clock must be physically possible for this robot: a simulator at speedup, or a
                # clock jump, moves the joints faster than their velocity limits; such timing proves nothing
                joint_s = float(np.max(np.abs(qb - qa) / np.maximum(model.velocity, 1e-9), initial=0.0))
                if joint_s > JOINT_TIME_PLAUSIBLE * dt:
                    return
            # the straight TCP chord: a lower bound of the path length whatever the path, so the average speed
            # computed from it is a lower bound of the peak speed
            dist = float(np.linalg.norm(model.tcp_pose(qb)[:3, 3] - model.tcp_pose(qa)[:3, 3]))
            worst = max(worst, dist / dt)
        if worst > vmax * SPEED_TOLERANCE:
            self._emit("linear-speed-exceeded", f"{st.name} move seq {run.seq}: average TCP speed {worst:.0f} mm/s"
                       f" between timed states, SetMaxLinearSpeed {vmax:.0f} mm/s", run.req,
                       min(conf, Confidence.INFERRED), time_ns=t1, key=st.name, related_line=delayed_line)


def _move_kind(move_type: str) -> str:
    """How a move type reads in a message: `roadmap`, or `move_type 0` for the integer codes a real cell sent."""
    return f"move_type {move_type}" if move_type.isdigit() else move_type
