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
  started: at its Response, or when the robot's previous move ended) to the goal, and the path is checked
  (analyzer.motion.paths). Any other code (cancelled, failed): the robot stopped somewhere; the next observed
  configuration says where, and the path to it is checked like the move's own;
- GetJointConfiguration: an observation (RP401 when outside the limits; RP405 when it follows a completed
  move and is not the move's goal); GetTCPPose: compared with FK of the last observation when the robot has
  not moved since (RP404).

Findings are collected as `KinFinding`s (`findings`); the RP4xx rule units (analyzer/checks/cellmodel.py) turn
them into the checker's Findings. Units: everything inside is mm / deg (the cell's units); values on the wire
are converted with the connection's SetUnits at the time of the request (analyzer.motion.units). Goals and IK:
analyzer.motion.goals; per-move samples for viewers (`trace`): analyzer.motion.trace.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from functools import partial
from typing import Any

import numpy as np

from analyzer.cell import Cell, Shape, matrix_to_xyzrpy, xyzrpy_to_matrix
from analyzer.cell.units import Units
from analyzer.motion.goals import GoalSolver, move_goals
from analyzer.motion.model import (
    Goal,
    KinFinding,
    MoveRun,
    Req,
    RobotState,
    Stopped,
    emit,
    floats,
    fmt,
    limits_text,
    num,
    truthy,
)
from analyzer.motion.paths import PathChecker
from analyzer.motion.trace import MoveTrace
from analyzer.motion.units import joints_in, parse_units, pose_in, suspicious_config, suspicious_pose
from analyzer.protocol.messages import MOVE_TOPICS, Reply, ReplyKind
from analyzer.protocol.spec import ApiSpec, Confidence


class KinematicReplay:
    """Feed requests and replies in capture order; read `findings`. One instance per checked capture."""

    def __init__(self, cell: Cell, spec: ApiSpec | None = None) -> None:
        self.cell = cell
        self.safety = cell.safety
        self.findings: list[KinFinding] = []
        self._emit = partial(emit, self.findings)
        self._robots: dict[str, RobotState] = {}
        for name, model in cell.robots.items():
            st = RobotState(name, model)
            st.targets = {k: np.asarray(v, dtype=float) for k, v in model.targets.items()}
            self._robots[name] = st
        # The scene: the cell's box obstacles are the project's boxes (by name, so the session can remove or
        # replace them); session AddBox boxes join them. Non-box obstacles stay static.
        self.scene: dict[str, tuple[np.ndarray, np.ndarray]] = {
            o.name: (np.asarray(o.size_mm, dtype=float), np.asarray(o.pose, dtype=float))
            for o in cell.obstacles if o.shape is Shape.BOX
        }
        self._units: dict[int, Units] = {}
        self._reqs: dict[tuple[int, int], Req] = {}
        self._moves: dict[int, MoveRun] = {}  # seq -> accepted move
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
        self._solver = GoalSolver(self._robots, self.pose_conf)
        # Each configuration a controller reply reported: (robot, time, mm/deg in API order, during a move?).
        # None (the default) records none; set it to [] to record them (the live Foxglove view, the export).
        self.observations: list[tuple[str, int, np.ndarray, bool]] | None = None
        self._paths = PathChecker(cell, [o for o in cell.obstacles if o.shape is not Shape.BOX], self.findings,
                                  self.interp_default_conf, self.pose_conf)

    @property
    def trace(self) -> list[MoveTrace] | None:
        """Per-move samples (the report's panel, the Foxglove export): None (the default) records none; set it
        to [] to record them."""
        return self._paths.trace

    @trace.setter
    def trace(self, value: list[MoveTrace] | None) -> None:
        self._paths.trace = value

    def _units_of(self, conn: int) -> Units:
        u = self._units.get(conn)
        if u is None:
            u = self._units[conn] = Units()
        return u

    def reach_mm(self, robot: str) -> float:
        """How far the robot's TCP reaches from its base (mm, sampled)."""
        return self._solver.reach_mm(robot)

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
            pose = floats(args.get("pose"))
            if pose is not None and len(pose) == 6:
                self._suspicious_pose(req, pose, str(args.get("robot_name", "")))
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
        u = parse_units(length, angle)
        if u is not None:
            self._units[connection] = u

    def _r_SetMaxLinearSpeed(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        if truthy(req.args.get("reset", "")):
            st.vmax_mm_s = None
        elif req.args.get("speed") is not None:
            st.vmax_mm_s = num(req.args["speed"], 0.0) * req.units.lf or None

    def _r_AddBox(self, req: Req, reply: Reply, t: int, line: int) -> None:
        a = req.args
        name = str(a.get("box_name", ""))
        dims = floats(a["size"] if "size" in a else a.get("dimensions"))
        if not name or dims is None or len(dims) != 3:
            return
        size = np.asarray(dims, dtype=float) * req.units.lf
        pose = floats(a.get("pose")) or [0.0] * 6
        parent = self._solver.frame(a.get("parent_frame"))
        if parent is None or len(pose) != 6:
            return  # a box on a frame the replay does not know: not modelled (docs/kinematics.md)
        m = parent @ xyzrpy_to_matrix(pose_in(pose, req.units))
        off = floats(a.get("offset"))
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
        q = self._solver.target_config(st, req)
        if q is not None:
            st.targets[str(name)] = q
        elif req.topic == "CreateTarget":
            st.targets.setdefault(str(name), np.full(st.model.n_joints, np.nan))  # exists, config unknown

    _r_UpdateTarget = _r_CreateTarget

    def _r_RenameTarget(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is not None and str(req.args.get("target_name")) in st.targets:
            st.targets[str(req.args.get("new_name"))] = st.targets.pop(str(req.args.get("target_name")))

    def _r_RemoveTarget(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is not None:
            st.targets.pop(str(req.args.get("target_name")), None)

    # ------------------------------------------------------------------------------------------ goals

    def _check_goals(self, req: Req) -> None:
        """Request-time checks of a move's goals: RP408, RP409, RP401 (config goals), RP407 (pose goals)."""
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        model = st.model
        for g in move_goals(req):
            s = g.spec
            relative = truthy(s.get("relative", "false"))
            if "target" in s:
                name = str(s["target"])
                if name not in st.targets:
                    self._emit("unknown-target", f"{st.name}: target {name!r} is neither in the cell"
                               f" ({self.cell.path.name}) nor created in this session", req, Confidence.INFERRED,
                               key=f"{st.name}:{name}")
            elif "config" in s:
                vals = floats(s["config"])
                if vals is None or len(vals) != model.n_joints:
                    continue
                self._suspicious_config(req, st, vals)
                if relative:
                    continue
                q = joints_in(model, vals, req.units)
                bad = model.within_limits(q, self.safety.joint_tolerance)
                if bad:
                    self._emit("joint-limit-violation", f"{st.name}: config goal {fmt(q)} outside the joint limits"
                               f" at {', '.join(bad)} ({limits_text(model, bad)})", req, Confidence.INFERRED,
                               key=f"{st.name}:goal:{','.join(bad)}")
            elif "pose" in s:
                pose = floats(s["pose"])
                if pose is None or len(pose) != 6:
                    continue
                self._suspicious_pose(req, pose, st.name)
                if relative:
                    continue
                m = self._solver.pose_matrix(st, pose, s.get("ref_frame"), req.units)
                if m is None:
                    continue
                if self._solver.ik(st, m, st.config) is None:
                    p = matrix_to_xyzrpy(m)
                    self._emit("unreachable-pose", f"{st.name}: no IK solution within the joint limits for pose"
                               f" {fmt(p)} (mm/deg, base frame)", req, min(Confidence.INFERRED, self.pose_conf),
                               key=f"{st.name}:{fmt(p)}")

    # ------------------------------------------------------------------------------------------ RP409

    def _suspicious_pose(self, req: Req, pose: Sequence[float], robot: str) -> None:
        reach = self._solver.reach_mm(robot) if robot in self._robots else 1000.0
        msg = suspicious_pose(pose, req.units, reach, robot)
        if msg is not None:
            self._emit("suspicious-units", f"{robot}: {msg}", req, Confidence.INFERRED, key=f"{robot}:{msg[:30]}")

    def _suspicious_config(self, req: Req, st: RobotState, vals: Sequence[float]) -> None:
        msg = suspicious_config(vals, st.model.kinds, req.units)
        if msg is not None:
            self._emit("suspicious-units", f"{st.name}: {msg}", req, Confidence.INFERRED, key=f"{st.name}:{msg[:30]}")

    # ------------------------------------------------------------------------------------------ moves

    def _accept(self, req: Req, seq: int, t: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None:
            return
        run = MoveRun(req, st.name, seq, move_goals(req), t, self.scene)
        self._moves[seq] = run
        st.active.append(run)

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
            b, conf = self._solver.resolve(st, g, req, a)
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
            self._paths.check(st, run, g, a, b, conf, seg_start, seg_end, delayed_line, observed=run.observed)
            a = b
        st.config = a
        st.config_ns = t_end
        st.reported = False
        st.moved_since_report = True
        if a is not None and run.goals:
            st.expect = (a, run, Confidence.INFERRED, "pose" in run.goals[-1].spec)

    # ------------------------------------------------------------------------------------------ observations

    def _r_GetJointConfiguration(self, req: Req, reply: Reply, t: int, line: int) -> None:
        st = self._robots.get(str(req.args.get("robot_name", "")))
        if st is None or truthy(req.args.get("native", "false")):
            return
        vals = floats(reply.data.get("joints"))
        if vals is None or len(vals) != st.model.n_joints:
            return
        q = joints_in(st.model, vals, req.units)
        if self.observations is not None:
            self.observations.append((st.name, t, q, bool(st.active)))
        bad = st.model.within_limits(q, self.safety.joint_tolerance)
        if bad:
            self._emit("joint-limit-violation", f"{st.name}: reported configuration {fmt(q)} outside the joint"
                       f" limits at {', '.join(bad)} ({limits_text(st.model, bad)})", req,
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
                self._paths.check(st, s.run, g, s.start, q, s.goal_conf, s.t_start, t, s.delayed_line, stop=True)
            else:
                self._paths.check(st, s.run, Goal({}, "roadmap" if s.move_type == "direct" else s.move_type,
                                 s.interp, True, 1.0), s.start, q, s.goal_conf, s.t_start, t, s.delayed_line,
                                 observed=s.run.observed, stop=True)
        elif st.expect is not None:
            goal, run, conf, by_pose = st.expect
            diff = np.abs(q - goal)
            if by_pose:
                fk_q, fk_g = st.model.tcp_pose(q), st.model.tcp_pose(goal)
                dpos = float(np.linalg.norm(fk_q[:3, 3] - fk_g[:3, 3]))
                if dpos > self.safety.tcp_tolerance_mm:
                    self._emit("goal-not-reached", f"{st.name} move seq {run.seq}: reported {fmt(q)} after the move"
                               f" succeeded puts the TCP {dpos:.2f} mm from the pose goal", run.req,
                               min(conf, self.pose_conf), time_ns=t, key=f"{st.name}:pose", related_line=line)
            elif float(diff.max(initial=0.0)) > self.safety.joint_tolerance:
                j = int(np.argmax(diff))
                self._emit("goal-not-reached", f"{st.name} move seq {run.seq}: reported {fmt(q)} after the move"
                           f" succeeded, goal {fmt(goal)} ({st.model.joint_names[j]} off by {diff[j]:.2f})",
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
        pose = floats(reply.data.get("pose"))
        if pose is None or len(pose) != 6:
            return
        m = self._solver.pose_matrix(st, pose, req.args.get("ref_frame"), req.units)
        if m is None:
            return
        fk = st.model.tcp_pose(st.config)
        dpos = float(np.linalg.norm(m[:3, 3] - fk[:3, 3]))
        cosang = (np.trace(fk[:3, :3].T @ m[:3, :3]) - 1.0) / 2.0
        dang = math.degrees(math.acos(max(-1.0, min(1.0, float(cosang)))))
        if dpos > self.safety.tcp_tolerance_mm or dang > self.safety.tcp_angle_tolerance_deg:
            self._emit("tcp-pose-mismatch", f"{st.name}: GetTCPPose {fmt(matrix_to_xyzrpy(m))} vs FK of the last"
                       f" reported configuration {fmt(matrix_to_xyzrpy(fk))}: {dpos:.2f} mm, {dang:.2f} deg apart"
                       f" (tolerance {self.safety.tcp_tolerance_mm:g} mm, {self.safety.tcp_angle_tolerance_deg:g}"
                       " deg): the cell model or TCP disagrees with the controller", req, self.pose_conf,
                       time_ns=t, key=st.name, related_line=line)


