"""A move's goals as configurations: the segments a Move or CombinedMove names, frames, poses and IK.

`move_goals(req)` reads the segments as written; `GoalSolver.resolve` turns one into a configuration (mm / deg,
API joint order) from the robot's start: a target by name, a `config` (absolute or `relative`), or a `pose`
through IK (`relative` to the start TCP; `ref_frame`: the robot, `world` or another robot's base).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from analyzer.cell import matrix_to_xyzrpy, xyzrpy_to_matrix
from analyzer.cell.units import Units
from analyzer.motion.model import Goal, Req, RobotState, floats, num, truthy
from analyzer.motion.units import joints_in, pose_in
from analyzer.protocol.spec import Confidence


def move_goals(req: Req) -> list[Goal]:
    """The segments of a Move (one) or CombinedMove (its `moves`), with the facts about how each moves."""
    a = req.args
    segs: list[dict[str, Any]]
    if req.topic == "CombinedMove":
        moves = a.get("moves")
        segs = [dict(s) for s in moves if isinstance(s, Mapping)] if isinstance(moves, list) else []
    else:
        segs = [{k: v for k, v in a.items() if k != "robot_name"}]
    out = []
    combined = req.topic == "CombinedMove"
    for i, s in enumerate(segs):
        interp = str(s.get("interp", "joint")).lower()
        # Whether the client chose interp, or the spec's assumed default applies (that caps a finding).
        given = f"moves[{i}].interp" in req.given if combined else "interp" in req.given
        out.append(Goal(s, str(s.get("move_type", "roadmap")).lower(), interp, given,
                        num(s.get("speed", 1.0), 1.0)))
    return out


class GoalSolver:
    """Goals, frames and IK for the cell's robots; `pose_conf` is how sure the pose convention is."""

    def __init__(self, robots: Mapping[str, RobotState], pose_conf: Confidence) -> None:
        self.robots = robots
        self.pose_conf = pose_conf
        self._reach: dict[str, float] = {}
        self._ik_cache: dict[tuple[str, tuple[float, ...]], np.ndarray | None] = {}

    def reach_mm(self, robot: str) -> float:
        r = self._reach.get(robot)
        if r is None:
            m = self.robots[robot].model
            rng = np.random.default_rng(0)
            lo = np.where(np.isfinite(m.lower), m.lower, -180.0)
            hi = np.where(np.isfinite(m.upper), m.upper, 180.0)
            r = max(float(np.linalg.norm(m.tcp_pose(rng.uniform(lo, hi))[:3, 3])) for _ in range(64))
            self._reach[robot] = r
        return r

    def frame(self, frame: Any) -> np.ndarray | None:
        """Placement of a frame in the cell frame (mm): world, or a robot's base; None when unknown."""
        if frame is None or str(frame) == "world":
            return np.eye(4)
        other = self.robots.get(str(frame))
        if other is not None:
            return other.model.base
        return None

    def pose_matrix(self, st: RobotState, pose: Sequence[float], ref: Any, u: Units) -> np.ndarray | None:
        """A pose argument as a 4x4 in the robot base frame (mm), or None for a frame the replay does not know."""
        m = xyzrpy_to_matrix(pose_in(pose, u))
        if ref is None or str(ref) == st.name:
            return m
        f = self.frame(ref)
        if f is None:
            return None
        return np.linalg.inv(st.model.base) @ f @ m

    def ik(self, st: RobotState, m: np.ndarray, seed: np.ndarray | None) -> np.ndarray | None:
        """IK from the seed, then from the targets and the zero configuration (our IK is local)."""
        pose = matrix_to_xyzrpy(m)
        key = (st.name, tuple(np.round(pose, 4)), *(() if seed is None else tuple(np.round(seed, 3))))
        if key in self._ik_cache:
            return self._ik_cache[key]  # type: ignore[index]
        model = st.model
        seeds: list[np.ndarray] = [] if seed is None else [np.asarray(seed, dtype=float)]
        seeds += [q for q in st.targets.values() if not np.isnan(q).any()]
        seeds.append(np.clip(np.zeros(model.n_joints), model.lower, model.upper))
        sol = None
        for s in seeds[:8]:
            sol = model.ik(pose, s)
            if sol is not None:
                break
        if len(self._ik_cache) > 10_000:
            self._ik_cache.clear()
        self._ik_cache[key] = sol  # type: ignore[index]
        return sol

    def target_config(self, st: RobotState, req: Req) -> np.ndarray | None:
        """The configuration a CreateTarget / UpdateTarget gives (`joint_config`, or `pose` through IK)."""
        a = req.args
        jc = floats(a.get("joint_config"))
        if jc is not None and len(jc) == st.model.n_joints:
            return joints_in(st.model, jc, req.units)
        pose = floats(a.get("pose"))
        if pose is not None and len(pose) == 6:
            m = self.pose_matrix(st, pose, a.get("ref_frame"), req.units)
            if m is not None:
                return self.ik(st, m, st.config)
        return None

    def resolve(self, st: RobotState, g: Goal, req: Req, start: np.ndarray | None
                ) -> tuple[np.ndarray | None, Confidence]:
        """The segment's goal configuration from `start` (None: unknown to the replay) and how sure it is."""
        s = g.spec
        model = st.model
        relative = truthy(s.get("relative", "false"))
        if "target" in s:
            q = st.targets.get(str(s["target"]))
            if q is None or np.isnan(q).any():
                return None, Confidence.INFERRED
            return q, Confidence.INFERRED
        if "config" in s:
            vals = floats(s["config"])
            if vals is None or len(vals) != model.n_joints:
                return None, Confidence.INFERRED
            q = joints_in(model, vals, req.units)
            if relative:
                if start is None:
                    return None, Confidence.INFERRED
                q = start + q
            return q, Confidence.INFERRED
        if "pose" in s:
            pose = floats(s["pose"])
            if pose is None or len(pose) != 6:
                return None, Confidence.INFERRED
            if relative:
                if start is None:
                    return None, Confidence.INFERRED
                m = model.tcp_pose(start) @ xyzrpy_to_matrix(pose_in(pose, req.units))
            else:
                m2 = self.pose_matrix(st, pose, s.get("ref_frame"), req.units)
                if m2 is None:
                    return None, Confidence.INFERRED
                m = m2
            return self.ik(st, m, start), min(Confidence.INFERRED, self.pose_conf)
        return None, Confidence.INFERRED
