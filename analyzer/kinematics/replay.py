"""Kinematic and collision replay of a capture against a cell model (rules RP401-RP410), sans-IO.

How this works: `KinematicReplay` is fed the client requests and the controller replies in capture order
(`on_request`, `on_reply`; the checker's lifecycle pairs them) and keeps, per robot, the best state the
evidence allows: the last known configuration (a GetJointConfiguration reply, or the goal of a move the
controller reported as completed), the moves accepted and not yet finished, the observations made during a
move, the session's targets and scene boxes, the units in force per connection and the linear speed cap.

- request time: goals are checked on their own — unknown targets (RP408), suspicious magnitudes (RP409),
  absolute config goals outside the limits (RP401), absolute pose goals without IK (RP407);
- a successful Response with seq: the move is accepted, the scene as it is now is its scene;
- its DelayedResponse: code 0 -> the robot moved from the start (the last known configuration when the move
  started: at its Response, or when the robot's previous move ended) to the goal. Direct moves are checked
  along the interpolated path with the conservative `check_segment` (linear moves: IK samples along the TCP
  line, each consecutive pair checked the same way); roadmap and planning moves only at their endpoints and at
  every configuration the capture observed during the move (RP410 when there is none). Any other code
  (cancelled, failed): the robot stopped somewhere; the next observed configuration says where, and the path
  to it is checked like the move's own;
- GetJointConfiguration: an observation (RP401 when outside the limits; RP405 when it follows a completed
  move and is not the move's goal); GetTCPPose: compared with FK of the last observation when the robot has
  not moved since (RP404).

Findings are collected as `KinFinding`s (`findings`); analyzer/checks/kinematics.py turns them into the
checker's Findings. Units: everything inside is mm / deg (the cell's units); values on the wire are converted
with the connection's SetUnits at the time of the request.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analyzer.cell import Cell, CollisionChecker, RobotModel, interpolate_joint, interpolate_linear
from analyzer.cell.geometry import Shape
from analyzer.cell.robot import JointKind
from analyzer.cell.spatial import matrix_to_xyzrpy, xyzrpy_to_matrix
from analyzer.protocol.messages import MOVE_TOPICS, Reply, ReplyKind
from analyzer.protocol.spec import ApiSpec, Confidence

LENGTH_MM = {"m": 1000.0, "cm": 10.0, "mm": 1.0, "ft": 304.8, "in": 25.4}
ANGLE_DEG = {"deg": 1.0, "rad": 180.0 / math.pi}
_LENGTH_ALIASES = {"0": "m", "1": "cm", "2": "mm", "3": "ft", "4": "in", "meter": "m", "meters": "m",
                   "centimeter": "cm", "millimeter": "mm", "foot": "ft", "inch": "in"}
_ANGLE_ALIASES = {"0": "rad", "1": "deg", "degree": "deg", "degrees": "deg", "degs": "deg", "radian": "rad",
                  "radians": "rad", "rads": "rad", "\xb0": "deg"}
SPEED_TOLERANCE = 1.05  # measured average TCP speed may exceed the cap by 5 % (capture timing) before RP406
TIMING_SLACK_NS = 20_000_000  # and the move's duration is taken 20 ms longer than captured
METRE_LOOKING_MM = 5.0  # |x|, |y|, |z| all below this while units say mm (and the robot reaches much further)
_NS = 1e-9
JOINT_TIME_PLAUSIBLE = 1.5  # a capture whose timing needs joints 1.5x faster than their limits is not real time


@dataclass(frozen=True, slots=True)
class KinFinding:
    symbol: str
    message: str
    confidence: Confidence
    connection: int | None
    line: int | None
    time_ns: int | None
    topic: str | None
    id: str | None
    evidence: str | None
    key: str = ""
    related_line: int | None = None
    related_direction: str | None = None


@dataclass(frozen=True, slots=True)
class MoveTrace:
    """One checked segment as samples, for the report: configurations (API order, mm/deg) and exact clearance."""

    robot: str
    seq: int
    connection: int
    times_ns: list[int]
    configs: np.ndarray  # (K, n)
    clearance_mm: list[float]  # 0 in collision
    margin_mm: float
    label: str
    collision: tuple[int, np.ndarray, tuple[str, str] | None] | None = None  # time, configuration, pair
    scene: tuple[tuple[str, np.ndarray, np.ndarray], ...] = ()  # boxes: name, size mm, pose 4x4 (cell frame)
    direct: bool = False  # the samples lie on the checked joint/linear path (else: start, observations, goal only)
    closest: tuple[int, np.ndarray, tuple[str, str] | None, float] | None = None  # least clearance: time, q, pair, mm


@dataclass(slots=True)
class Units:
    length: str = "mm"
    angle: str = "deg"

    @property
    def lf(self) -> float:
        return LENGTH_MM[self.length]

    @property
    def af(self) -> float:
        return ANGLE_DEG[self.angle]


@dataclass(slots=True)
class Req:
    connection: int
    line: int
    time_ns: int
    topic: str
    id: str | None
    text: str
    args: dict[str, Any]
    units: Units
    given: frozenset[str] = frozenset()  # the data keys the client wrote (args has the spec defaults filled in)


@dataclass(slots=True)
class Goal:
    """One segment of a move: its goal as written and the facts about how it moves."""

    spec: dict[str, Any]  # the Move data mapping of this segment (without robot_name)
    move_type: str
    interp: str
    interp_given: bool
    speed: float


@dataclass(slots=True)
class MoveRun:
    req: Req
    robot: str
    seq: int
    goals: list[Goal]
    accepted_ns: int
    scene: dict[str, tuple[np.ndarray, np.ndarray]]
    observed: list[tuple[int, np.ndarray]] = field(default_factory=list)
    feedback_ns: list[int] = field(default_factory=list)


@dataclass(slots=True)
class Stopped:
    """A move that ended without success: the robot stopped somewhere between `start` and the goal."""

    run: MoveRun
    start: np.ndarray | None
    goal: np.ndarray | None
    goal_conf: Confidence
    interp: str
    move_type: str
    delayed_line: int
    t_start: int


@dataclass(slots=True)
class RobotState:
    name: str
    model: RobotModel
    config: np.ndarray | None = None
    config_ns: int = 0
    reported: bool = False  # config is an observation (not an inferred goal)
    moved_since_report: bool = False
    active: list[MoveRun] = field(default_factory=list)  # accepted, not finished, in start order
    last_end_ns: int = 0
    # the goal to see in the next observation; by_pose: compare TCPs (the controller may pick another IK branch)
    expect: tuple[np.ndarray, MoveRun, Confidence, bool] | None = None
    stopped: Stopped | None = None
    vmax_mm_s: float | None = None
    targets: dict[str, np.ndarray] = field(default_factory=dict)


def _floats(v: Any) -> list[float] | None:
    if isinstance(v, Mapping):
        v = list(v.values())
    if not isinstance(v, (list, tuple)):
        return None
    try:
        return [float(x) for x in v]
    except (TypeError, ValueError):
        return None


def _fmt(q: Sequence[float] | np.ndarray) -> str:
    return "[" + ", ".join(f"{float(x):.2f}" for x in q) + "]"


def _num(v: Any, default: float) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


class KinematicReplay:
    """Feed requests and replies in capture order; read `findings`. One instance per checked capture."""

    def __init__(self, cell: Cell, spec: ApiSpec | None = None) -> None:
        self.cell = cell
        self.safety = cell.safety
        self.findings: list[KinFinding] = []
        self.trace: list[MoveTrace] | None = None  # set to [] to record per-move samples (the report's panel)
        self._robots: dict[str, RobotState] = {}
        for name, model in cell.robots.items():
            st = RobotState(name, model)
            st.targets = {k: np.asarray(v, dtype=float) for k, v in model.targets.items()}
            self._robots[name] = st
        self._checkers: dict[str, CollisionChecker] = {}
        self._applied: dict[str, dict[str, tuple[np.ndarray, np.ndarray]]] = {}
        # The scene: the cell's box obstacles are the project's boxes (by name, so the session can remove or
        # replace them); session AddBox boxes join them. Non-box obstacles stay static.
        self.scene: dict[str, tuple[np.ndarray, np.ndarray]] = {
            o.name: (np.asarray(o.size_mm, dtype=float), np.asarray(o.pose, dtype=float))
            for o in cell.obstacles if o.shape is Shape.BOX
        }
        self._static = tuple(o for o in cell.obstacles if o.shape is not Shape.BOX)
        self._units: dict[int, Units] = {}
        self._reqs: dict[tuple[int, int], Req] = {}
        self._moves: dict[int, MoveRun] = {}  # seq -> accepted move
        self._reach: dict[str, float] = {}
        self._ik_cache: dict[tuple[str, tuple[float, ...]], np.ndarray | None] = {}
        self.canceled_codes = {2002}
        self.interp_default_conf = Confidence.ASSUMED
        self.pose_conf = Confidence.ASSUMED  # pose convention (fixed-axis XYZ, base frame): architecture decision
        if spec is not None:
            codes = {c.code for c in spec.error_codes.values() if "cancel" in c.name}
            if codes:
                self.canceled_codes = codes
            mv = spec.command("Move")
            if mv is not None:
                a = mv.arg("interp")
                if a is not None:
                    self.interp_default_conf = a.conf("default")
                p = mv.arg("pose")
                if p is not None:
                    self.pose_conf = min(Confidence.ASSUMED, p.confidence)

    # ------------------------------------------------------------------------------------------ plumbing

    def _emit(self, symbol: str, message: str, req: Req | None, conf: Confidence, *, time_ns: int | None = None,
              key: str = "", related_line: int | None = None) -> None:
        self.findings.append(KinFinding(
            symbol, message, conf, req.connection if req else None, req.line if req else None,
            time_ns if time_ns is not None else (req.time_ns if req else None), req.topic if req else None,
            req.id if req else None, req.text if req else None, key, related_line,
            "controller" if related_line is not None else None))

    def _checker(self, robot: str, scene: Mapping[str, tuple[np.ndarray, np.ndarray]]) -> CollisionChecker:
        ck = self._checkers.get(robot)
        st = self._robots[robot]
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

    def _units_of(self, conn: int) -> Units:
        u = self._units.get(conn)
        if u is None:
            u = self._units[conn] = Units()
        return u

    def _joints_in(self, model: RobotModel, values: Sequence[float], u: Units) -> np.ndarray:
        f = np.array([u.lf if k is JointKind.PRISMATIC else u.af for k in model.kinds])
        return np.asarray(values, dtype=float) * f

    def _pose_in(self, pose: Sequence[float], u: Units) -> np.ndarray:
        p = np.asarray(pose, dtype=float).copy()
        p[:3] *= u.lf
        p[3:] *= u.af
        return p

    def reach_mm(self, robot: str) -> float:
        r = self._reach.get(robot)
        if r is None:
            m = self._robots[robot].model
            rng = np.random.default_rng(0)
            lo = np.where(np.isfinite(m.lower), m.lower, -180.0)
            hi = np.where(np.isfinite(m.upper), m.upper, 180.0)
            r = max(float(np.linalg.norm(m.tcp_pose(rng.uniform(lo, hi))[:3, 3])) for _ in range(64))
            self._reach[robot] = r
        return r

    # ------------------------------------------------------------------------------------------ input

    def on_request(self, connection: int, line: int, time_ns: int, topic: str | None, rid: str | None, text: str,
                   args: Mapping[str, Any], rejected: bool, given: frozenset[str] | None = None) -> None:
        if topic is None or rejected:
            return
        u = self._units_of(connection)
        req = Req(connection, line, time_ns, topic, rid, text, dict(args), Units(u.length, u.angle),
                  frozenset(args) if given is None else given)
        self._reqs[(connection, line)] = req
        if topic in MOVE_TOPICS:
            self._check_goals(req)
        elif topic in ("CreateTarget", "UpdateTarget"):
            pose = _floats(args.get("pose"))
            if pose is not None and len(pose) == 6:
                self._units_check_pose(req, pose, str(args.get("robot_name", "")))
        if len(self._reqs) > 4096:  # requests never answered must not pile up
            for k in list(self._reqs)[:2048]:
                del self._reqs[k]

    def on_reply(self, connection: int, line: int, time_ns: int, reply: Reply, req_conn: int | None,
                 req_line: int | None, seq: int | None) -> None:
        kind = reply.kind
        ok = reply.code == 0
        if kind is not ReplyKind.RESPONSE:  # Feedback / DelayedResponse: by seq
            if seq is None or seq not in self._moves:
                return
            if kind is ReplyKind.FEEDBACK:
                self._moves[seq].feedback_ns.append(time_ns)
            else:
                self._finish(self._moves.pop(seq), reply.code, time_ns, line)
            return
        req = self._reqs.get((req_conn, req_line)) if req_conn is not None and req_line is not None else None
        if req is None:
            return
        topic = req.topic
        del self._reqs[(req_conn, req_line)]  # type: ignore[arg-type]
        if topic in MOVE_TOPICS:
            if ok and seq is not None:
                self._accept(req, seq, time_ns)
            return
        if not ok:
            return
        handler = getattr(self, "_r_" + topic, None)
        if handler is not None:  # CreateTarget/UpdateTarget apply at their Response (the controller accepted)
            handler(req, reply, time_ns, line)

    def finish(self) -> None:
        """End of the capture: nothing to resolve (stopped moves without a later observation stay unchecked)."""

    # ------------------------------------------------------------------------------------------ settings

    def _r_SetUnits(self, req: Req, reply: Reply, t: int, line: int) -> None:
        a = req.args
        self.set_units(req.connection, str(a.get("length", "mm")), str(a.get("angle", "deg")))

    def set_units(self, connection: int, length: str, angle: str) -> None:
        """The units in force on a connection: its own SetUnits, or its IP's set_ip_default."""
        length, angle = length.strip().lower(), angle.strip().lower()
        length = _LENGTH_ALIASES.get(length, length)
        angle = _ANGLE_ALIASES.get(angle, angle)
        if length in LENGTH_MM and angle in ANGLE_DEG:
            self._units[connection] = Units(length, angle)

    def _r_SetMaxLinearSpeed(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        if req.args.get("reset") is True or str(req.args.get("reset", "")).lower() in ("true", "yes", "1", "on"):
            st.vmax_mm_s = None
        elif req.args.get("speed") is not None:
            st.vmax_mm_s = _num(req.args["speed"], 0.0) * req.units.lf or None

    def _frame(self, st: RobotState | None, frame: Any) -> np.ndarray | None:
        """Placement of a frame in the cell frame (mm): world, or a robot's base; None when unknown."""
        if frame is None or str(frame) == "world":
            return np.eye(4)
        other = self._robots.get(str(frame))
        if other is not None:
            return other.model.base
        return None

    def _r_AddBox(self, req: Req, reply: Reply, t: int, line: int) -> None:
        a = req.args
        name = str(a.get("box_name", ""))
        dims = _floats(a["size"] if "size" in a else a.get("dimensions"))
        if not name or dims is None or len(dims) != 3:
            return
        size = np.asarray(dims, dtype=float) * req.units.lf
        pose = _floats(a.get("pose")) or [0.0] * 6
        parent = self._frame(None, a.get("parent_frame"))
        if parent is None or len(pose) != 6:
            return  # a box on a frame the replay does not know: not modelled (docs/kinematics.md)
        m = parent @ xyzrpy_to_matrix(self._pose_in(pose, req.units))
        off = _floats(a.get("offset"))
        shift = np.zeros(3)
        if off is not None and len(off) == 3:
            shift += np.asarray(off) * req.units.lf
        if str(a.get("origin", "center")) == "corner":
            shift += size / 2.0
        if shift.any():
            m = m.copy()
            m[:3, 3] += m[:3, :3] @ shift
        self.scene = {**self.scene, name: (size, m)}

    def _r_RemoveBoxes(self, req: Req, reply: Reply, t: int, line: int) -> None:
        names = req.args.get("box_names")
        if isinstance(names, str):
            names = [names]
        if isinstance(names, list):
            self.scene = {k: v for k, v in self.scene.items() if k not in {str(n) for n in names}}

    # ------------------------------------------------------------------------------------------ targets

    def _r_CreateTarget(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        name = req.args.get("target_name")
        if st is None or name is None:
            return
        q = self._target_config(st, req)
        if q is not None:
            st.targets[str(name)] = q
        elif req.topic == "CreateTarget":
            st.targets.setdefault(str(name), np.full(st.model.n_joints, np.nan))  # exists, config unknown

    _r_UpdateTarget = _r_CreateTarget

    def _target_config(self, st: RobotState, req: Req) -> np.ndarray | None:
        a = req.args
        jc = _floats(a.get("joint_config"))
        if jc is not None and len(jc) == st.model.n_joints:
            return self._joints_in(st.model, jc, req.units)
        pose = _floats(a.get("pose"))
        if pose is not None and len(pose) == 6:
            m = self._pose_matrix(st, pose, a.get("ref_frame"), req.units)
            if m is not None:
                return self._ik(st, m, st.config)
        return None

    def _r_RenameTarget(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is not None and str(req.args.get("target_name")) in st.targets:
            st.targets[str(req.args.get("new_name"))] = st.targets.pop(str(req.args.get("target_name")))

    def _r_RemoveTarget(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is not None:
            st.targets.pop(str(req.args.get("target_name")), None)

    # ------------------------------------------------------------------------------------------ goals

    def _goals(self, req: Req) -> list[Goal]:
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
                            _num(s.get("speed", 1.0), 1.0)))
        return out

    def _pose_matrix(self, st: RobotState, pose: Sequence[float], ref: Any, u: Units) -> np.ndarray | None:
        """A pose argument as a 4x4 in the robot base frame (mm), or None for a frame the replay does not know."""
        m = xyzrpy_to_matrix(self._pose_in(pose, u))
        if ref is None or str(ref) == st.name:
            return m
        f = self._frame(st, ref)
        if f is None:
            return None
        return np.linalg.inv(st.model.base) @ f @ m

    def _ik(self, st: RobotState, m: np.ndarray, seed: np.ndarray | None) -> np.ndarray | None:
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

    def _check_goals(self, req: Req) -> None:
        """Request-time checks of a move's goals: RP408, RP409, RP401 (config goals), RP407 (pose goals)."""
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        model = st.model
        for g in self._goals(req):
            s = g.spec
            relative = str(s.get("relative", "false")).lower() in ("true", "yes", "1", "on")
            if "target" in s:
                name = str(s["target"])
                if name not in st.targets:
                    self._emit("unknown-target", f"{st.name}: target {name!r} is neither in the cell"
                               f" ({self.cell.path.name}) nor created in this session", req, Confidence.INFERRED,
                               key=f"{st.name}:{name}")
            elif "config" in s:
                vals = _floats(s["config"])
                if vals is None or len(vals) != model.n_joints:
                    continue
                self._units_check_config(req, st, vals)
                if relative:
                    continue
                q = self._joints_in(model, vals, req.units)
                bad = model.within_limits(q, self.safety.joint_tolerance)
                if bad:
                    self._emit("joint-limit-violation", f"{st.name}: config goal {_fmt(q)} outside the joint limits"
                               f" at {', '.join(bad)} ({self._limits_text(model, bad)})", req, Confidence.INFERRED,
                               key=f"{st.name}:goal:{','.join(bad)}")
            elif "pose" in s:
                pose = _floats(s["pose"])
                if pose is None or len(pose) != 6:
                    continue
                self._units_check_pose(req, pose, st.name)
                if relative:
                    continue
                m = self._pose_matrix(st, pose, s.get("ref_frame"), req.units)
                if m is None:
                    continue
                if self._ik(st, m, st.config) is None:
                    p = matrix_to_xyzrpy(m)
                    self._emit("unreachable-pose", f"{st.name}: no IK solution within the joint limits for pose"
                               f" {_fmt(p)} (mm/deg, base frame)", req, min(Confidence.INFERRED, self.pose_conf),
                               key=f"{st.name}:{_fmt(p)}")

    def _limits_text(self, model: RobotModel, names: Sequence[str]) -> str:
        parts = []
        for n in names:
            i = model.joint_names.index(n)
            parts.append(f"{n} limits [{model.lower[i]:g}, {model.upper[i]:g}]")
        return "; ".join(parts)

    # ------------------------------------------------------------------------------------------ RP409

    def _units_check_pose(self, req: Req, pose: Sequence[float], robot: str) -> None:
        u = req.units
        xyz = [abs(v) for v in pose[:3]]
        rpy = [abs(v) for v in pose[3:6]]
        reach = self.reach_mm(robot) if robot in self._robots else 1000.0
        msg = None
        if u.length == "mm" and 0 < max(xyz) < METRE_LOOKING_MM and reach > 20 * METRE_LOOKING_MM:
            msg = (f"pose position {_fmt(pose[:3])} is within {METRE_LOOKING_MM:g} of the origin while units say mm"
                   f" and {robot or 'the robot'} reaches about {reach:.0f} mm: metres sent as millimetres?")
        elif u.length != "mm" and max(xyz) * u.lf > 10 * reach:
            msg = (f"pose position {_fmt(pose[:3])} {u.length} is {max(xyz) * u.lf / 1000:.0f} m from the base, the"
                   f" robot reaches {reach:.0f} mm: millimetres sent as {u.length}?")
        elif u.angle == "deg" and _looks_like_radians(rpy):
            msg = f"pose angles {_fmt(pose[3:6])} look like radians (multiples of pi/2) while units say deg"
        elif u.angle == "rad" and max(rpy, default=0.0) > 2 * math.pi + 0.01:
            msg = f"pose angles {_fmt(pose[3:6])} exceed 2 pi while units say rad: degrees sent as radians?"
        if msg is not None:
            self._emit("suspicious-units", f"{robot}: {msg}", req, Confidence.INFERRED, key=f"{robot}:{msg[:30]}")

    def _units_check_config(self, req: Req, st: RobotState, vals: Sequence[float]) -> None:
        u = req.units
        rev = [abs(v) for v, k in zip(vals, st.model.kinds, strict=True) if k is not JointKind.PRISMATIC]
        msg = None
        if u.angle == "deg" and _looks_like_radians(rev):
            msg = f"config {_fmt(vals)} looks like radians (multiples of pi/2) while units say deg"
        elif u.angle == "rad" and max(rev, default=0.0) > 2 * math.pi + 0.01:
            msg = f"config {_fmt(vals)} exceeds 2 pi while units say rad: degrees sent as radians?"
        if msg is not None:
            self._emit("suspicious-units", f"{st.name}: {msg}", req, Confidence.INFERRED, key=f"{st.name}:{msg[:30]}")

    # ------------------------------------------------------------------------------------------ moves

    def _accept(self, req: Req, seq: int, t: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        run = MoveRun(req, st.name, seq, self._goals(req), t, self.scene)
        self._moves[seq] = run
        st.active.append(run)

    def _resolve(self, st: RobotState, g: Goal, req: Req, start: np.ndarray | None) -> tuple[np.ndarray | None,
                                                                                          Confidence]:
        s = g.spec
        model = st.model
        relative = str(s.get("relative", "false")).lower() in ("true", "yes", "1", "on")
        if "target" in s:
            q = st.targets.get(str(s["target"]))
            if q is None or np.isnan(q).any():
                return None, Confidence.INFERRED
            return q, Confidence.INFERRED
        if "config" in s:
            vals = _floats(s["config"])
            if vals is None or len(vals) != model.n_joints:
                return None, Confidence.INFERRED
            q = self._joints_in(model, vals, req.units)
            if relative:
                if start is None:
                    return None, Confidence.INFERRED
                q = start + q
            return q, Confidence.INFERRED
        if "pose" in s:
            pose = _floats(s["pose"])
            if pose is None or len(pose) != 6:
                return None, Confidence.INFERRED
            if relative:
                if start is None:
                    return None, Confidence.INFERRED
                m = model.tcp_pose(start) @ xyzrpy_to_matrix(self._pose_in(pose, req.units))
            else:
                m2 = self._pose_matrix(st, pose, s.get("ref_frame"), req.units)
                if m2 is None:
                    return None, Confidence.INFERRED
                m = m2
            return self._ik(st, m, start), min(Confidence.INFERRED, self.pose_conf)
        return None, Confidence.INFERRED

    def _start_of(self, st: RobotState, run: MoveRun) -> int:
        return max(run.accepted_ns, st.last_end_ns)

    def _finish(self, run: MoveRun, code: int, t_end: int, delayed_line: int) -> None:
        st = self._robots[run.robot]
        if run in st.active:
            st.active.remove(run)
        t_start = self._start_of(st, run)
        st.last_end_ns = t_end
        req = run.req
        a = st.config
        ok = code == 0
        st.expect = None
        for i, g in enumerate(run.goals):
            b, conf = self._resolve(st, g, req, a)
            last = i == len(run.goals) - 1
            seg_start = t_start if i == 0 else (run.feedback_ns[i - 1] if i - 1 < len(run.feedback_ns) else t_start)
            seg_end = t_end if last else (run.feedback_ns[i] if i < len(run.feedback_ns) else t_end)
            if not ok and (last or i >= len(run.feedback_ns)):  # this segment did not complete
                st.stopped = Stopped(run, a, b, conf, g.interp, g.move_type, delayed_line, seg_start)
                st.config = None
                st.reported = False
                return
            if b is None:
                st.config = None  # the goal is unknown to the replay: the next observation re-anchors
                st.reported = False
                return
            self._check_path(st, run, g, a, b, conf, seg_start, seg_end, delayed_line, observed=run.observed)
            a = b
        st.config = a
        st.config_ns = t_end
        st.reported = False
        st.moved_since_report = True
        if a is not None and run.goals:
            st.expect = (a, run, Confidence.INFERRED, "pose" in run.goals[-1].spec)

    def _check_path(self, st: RobotState, run: MoveRun, g: Goal, a: np.ndarray | None, b: np.ndarray,
                    conf: Confidence, t0: int, t1: int, delayed_line: int,
                    observed: Sequence[tuple[int, np.ndarray]] = (), stop: bool = False) -> None:
        """Check one segment a -> b (b: the goal, or where a stopped move ended)."""
        model = st.model
        req = run.req
        ck = self._checker(st.name, run.scene)
        margin = self.safety.clearance_margin_mm
        what = f"{st.name} move seq {run.seq}" + (" (stopped early)" if stop else "")
        bad = model.within_limits(b, self.safety.joint_tolerance)
        if bad:
            self._emit("joint-limit-violation", f"{what}: goal {_fmt(b)} outside the joint limits at"
                       f" {', '.join(bad)} ({self._limits_text(model, bad)})", req, conf, time_ns=t1,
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
                self._emit("path-not-observed", f"{what}: {_move_kind(g.move_type)} move, the path is the controller's and the"
                           " capture shows no configuration during it: only its endpoints were checked", req,
                           Confidence.DOCUMENTED, time_ns=t1, key=f"{st.name}:{g.move_type}",
                           related_line=delayed_line)
            elif direct and a is None:
                self._emit("path-not-observed", f"{what}: direct move from an unknown configuration (none observed"
                           " before it): only its goal was checked", req, Confidence.DOCUMENTED, time_ns=t1,
                           key=f"{st.name}:direct-unknown-start", related_line=delayed_line)
        if self.trace is not None and trace_pts:
            self._record_trace(st, run, ck, trace_pts, t0, t1, worst, stop, direct and a is not None)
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
                       f" {_fmt(q)}, {d_s}", req, c, time_ns=at,
                       key=f"{st.name}:{pair_s}", related_line=delayed_line)
        elif dist < margin:
            self._emit("clearance-below-margin", f"{what}: clearance {dist:.1f} mm < margin {margin:g} mm between"
                       f" {pair_s} on the {how} at t={t:.2f}, config {_fmt(q)}", req, c, time_ns=at,
                       key=f"{st.name}:{pair_s}", related_line=delayed_line)
        if st.vmax_mm_s:
            self._speed(st, run, g, a, b, observed, t0, t1, delayed_line, conf)

    def _record_trace(self, st: RobotState, run: MoveRun, ck: CollisionChecker,
                      pts: Sequence[tuple[float, np.ndarray]], t0: int, t1: int, worst: Any, stop: bool,
                      direct: bool = False) -> None:
        assert self.trace is not None
        times = [int(t0 + f * (t1 - t0)) for f, _ in pts]
        configs = np.array([q for _, q in pts], dtype=float)
        clear = []
        for q in configs:
            r = ck.check(q)
            clear.append(0.0 if r.collision else float(r.min_distance_mm))
        coll = closest = None
        if worst is not None and worst[0]:
            coll = (int(t0 + worst[3] * (t1 - t0)), np.asarray(worst[2]), worst[4])
        elif worst is not None:
            closest = (int(t0 + worst[3] * (t1 - t0)), np.asarray(worst[2]), worst[4], float(worst[1]))
        g = run.goals[0].spec if run.goals else {}
        goal = g.get("target") or ("pose" if "pose" in g else "config" if "config" in g else "?")
        label = f"{st.name} seq {run.seq} -> {goal}" + (" (stopped)" if stop else "")
        scene = tuple((n, sz, pose) for n, (sz, pose) in run.scene.items())
        self.trace.append(MoveTrace(st.name, run.seq, run.req.connection, times, configs, clear,
                                    self.safety.clearance_margin_mm, label, coll, scene, direct, closest))

    def _alt_interp_conf(self, st: RobotState, run: MoveRun, a: np.ndarray, b: np.ndarray, conf: Confidence,
                         t0: int, t1: int, delayed_line: int, c: Confidence) -> Confidence:
        """interp was defaulted (an assumption): if the other interpolation collides too, the finding does not
        rest on the assumption."""
        ck = self._checker(st.name, run.scene)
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

    # ------------------------------------------------------------------------------------------ observations

    def _r_GetJointConfiguration(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None or str(req.args.get("native", "false")).lower() in ("true", "yes", "1", "on"):
            return
        vals = _floats(reply.data.get("joints"))
        if vals is None or len(vals) != st.model.n_joints:
            return
        q = self._joints_in(st.model, vals, req.units)
        bad = st.model.within_limits(q, self.safety.joint_tolerance)
        if bad:
            self._emit("joint-limit-violation", f"{st.name}: reported configuration {_fmt(q)} outside the joint"
                       f" limits at {', '.join(bad)} ({self._limits_text(st.model, bad)})", req,
                       Confidence.INFERRED, time_ns=t, key=f"{st.name}:reported:{','.join(bad)}", related_line=line)
        if st.active:
            st.active[0].observed.append((t, q))
            return
        if st.stopped is not None:
            s = st.stopped
            st.stopped = None
            g = Goal({}, s.move_type, s.interp, True, 1.0)
            if s.move_type == "direct" and s.interp == "joint" and s.start is not None and s.goal is not None:
                # the stop point lies on the joint line: check the part of it travelled (conservatively to q)
                self._check_path(st, s.run, g, s.start, q, s.goal_conf, s.t_start, t, s.delayed_line, stop=True)
            else:
                self._check_path(st, s.run, Goal({}, "roadmap" if s.move_type == "direct" else s.move_type,
                                 s.interp, True, 1.0), s.start, q, s.goal_conf, s.t_start, t, s.delayed_line,
                                 observed=s.run.observed, stop=True)
        elif st.expect is not None:
            goal, run, conf, by_pose = st.expect
            diff = np.abs(q - goal)
            if by_pose:
                fk_q, fk_g = st.model.tcp_pose(q), st.model.tcp_pose(goal)
                dpos = float(np.linalg.norm(fk_q[:3, 3] - fk_g[:3, 3]))
                if dpos > self.safety.tcp_tolerance_mm:
                    self._emit("goal-not-reached", f"{st.name} move seq {run.seq}: reported {_fmt(q)} after the move"
                               f" succeeded puts the TCP {dpos:.2f} mm from the pose goal", run.req,
                               min(conf, self.pose_conf), time_ns=t, key=f"{st.name}:pose", related_line=line)
            elif float(diff.max(initial=0.0)) > self.safety.joint_tolerance:
                j = int(np.argmax(diff))
                self._emit("goal-not-reached", f"{st.name} move seq {run.seq}: reported {_fmt(q)} after the move"
                           f" succeeded, goal {_fmt(goal)} ({st.model.joint_names[j]} off by {diff[j]:.2f})",
                           run.req, conf, time_ns=t, key=f"{st.name}", related_line=line)
        st.expect = None
        st.config = q
        st.config_ns = t
        st.reported = True
        st.moved_since_report = False

    _r_GetJointAngles = _r_GetJointConfiguration

    def _r_GetTCPPose(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None or st.config is None or not st.reported or st.active or st.moved_since_report:
            return
        pose = _floats(reply.data.get("pose"))
        if pose is None or len(pose) != 6:
            return
        m = self._pose_matrix(st, pose, req.args.get("ref_frame"), req.units)
        if m is None:
            return
        fk = st.model.tcp_pose(st.config)
        dpos = float(np.linalg.norm(m[:3, 3] - fk[:3, 3]))
        cosang = (np.trace(fk[:3, :3].T @ m[:3, :3]) - 1.0) / 2.0
        dang = math.degrees(math.acos(max(-1.0, min(1.0, float(cosang)))))
        if dpos > self.safety.tcp_tolerance_mm or dang > self.safety.tcp_angle_tolerance_deg:
            self._emit("tcp-pose-mismatch", f"{st.name}: GetTCPPose {_fmt(matrix_to_xyzrpy(m))} vs FK of the last"
                       f" reported configuration {_fmt(matrix_to_xyzrpy(fk))}: {dpos:.2f} mm, {dang:.2f} deg apart"
                       f" (tolerance {self.safety.tcp_tolerance_mm:g} mm, {self.safety.tcp_angle_tolerance_deg:g}"
                       " deg): the cell model or TCP disagrees with the controller", req, self.pose_conf,
                       time_ns=t, key=st.name, related_line=line)


def _looks_like_radians(vals: Sequence[float]) -> bool:
    """All |v| <= 2 pi and at least one a non-zero multiple of pi/2 to 3 decimals (1.571, 3.142, 4.712)."""
    if not vals or max(vals) > 2 * math.pi + 0.01:
        return False
    for v in vals:
        k = round(v / (math.pi / 2))
        if k != 0 and abs(v - k * math.pi / 2) < 0.002 and abs(v - round(v)) > 0.01:
            return True
    return False


def _move_kind(move_type: str) -> str:
    """How a move type reads in a message: `roadmap`, or `move_type 0` for the integer codes a real cell sent."""
    return f"move_type {move_type}" if move_type.isdigit() else move_type
