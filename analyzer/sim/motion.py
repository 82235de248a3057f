"""Simulated motion: moves and their queues, targets, and the joint and TCP queries.

Each accepted Move/CombinedMove gets a fresh global seq. A robot runs one move at a time; later moves queue
behind it (per robot, in arrival order) and start when the previous one ends. A move's duration is the largest
joint distance / (joint velocity x speed), at least the TCP distance / SetMaxLinearSpeed when that is set, divided
by the speedup; joints move linearly in joint space (interp: linear is not simulated as a Cartesian path).
CancelMove stops the running move where it is and drops the queue: each of those moves ends with a DelayedResponse
carrying canceled_by_user. EnterConfigurationMode and faults cancel the same way.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from analyzer.cell.spatial import matrix_to_xyzrpy, xyzrpy_to_matrix
from analyzer.protocol.messages import ReplyKind
from analyzer.sim.base import SEQ_WORK_S, Accepted, Close, Conn, Ctx, MoveJob, Refused, Segment
from analyzer.sim.faults import TCP_OFFSET_MM, Fault
from analyzer.sim.robots import SimRobot
from analyzer.sim.scene import Scene


class Motion(Scene):
    """Moves, targets and the robots' positions."""

    # --------------------------------------------------------------------------------------- positions

    def _h_GetJointConfiguration(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        q = x.conn.units.joints_out(self._run(robot.name).position(x.now), robot.prismatic)
        if x.args.get("with_joint_names"):
            return Accepted({"joints": dict(zip(robot.joint_names, q, strict=True))})
        return Accepted({"joints": q})

    def _h_GetJointAngles(self, x: Ctx) -> Accepted:
        return self._h_GetJointConfiguration(x)

    def _h_GetTCPPose(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        pose = robot.tcp(self._run(robot.name).position(x.now))
        if Fault.TCP_OFFSET in self.faults:
            pose = [pose[0] + TCP_OFFSET_MM[0], pose[1] + TCP_OFFSET_MM[1], pose[2] + TCP_OFFSET_MM[2], *pose[3:]]
        ref = x.args.get("ref_frame")
        if ref is not None and ref != robot.name:
            m = np.linalg.inv(self._frame_world(str(ref))) @ robot.base @ xyzrpy_to_matrix(pose)
            pose = matrix_to_xyzrpy(m).tolist()
        return Accepted({"pose": x.conn.units.pose_out(pose)})

    # --------------------------------------------------------------------------------------- motion

    def _h_Move(self, x: Ctx) -> Accepted:
        goal = {k: v for k, v in x.args.items() if k != "robot_name"}
        return self._accept_move(x, [goal])

    def _h_CombinedMove(self, x: Ctx) -> Accepted:
        # check_line validated every segment as Move data (rules: `moves` are Move segments) and filled in
        # Move's defaults, so a segment is a goal as it stands; the CombinedMove's preset is each one's default.
        preset = x.args.get("preset_name")
        goals = [dict(seg) if preset is None or "preset_name" in seg else {**seg, "preset_name": preset}
                 for seg in x.args["moves"]]
        return self._accept_move(x, goals)

    def _accept_move(self, x: Ctx, goals: list[dict[str, Any]]) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        for g in goals:  # what can be decided now is refused now; reachability is decided when the move starts
            self._check_preset(robot.name, g.get("preset_name"))
            if "target" in g:
                self._target(robot.name, str(g["target"]))
            if "config" in g and len(g["config"]) != len(robot.joint_names):
                raise Refused("invalid_argument")
            if g.get("ref_frame") is not None and not self._known_frame(str(g["ref_frame"])):
                raise Refused("frame_not_found")
        units = replace(x.conn.units)

        def start(seq: int) -> None:
            job = MoveJob(seq, x.conn.id, x.id, x.cmd.name, robot.name, goals, units)
            run = self._run(robot.name)
            if run.job is None:
                self._start_job(job, x.now)
            else:
                run.queue.append(job)

        return Accepted(job=start)

    def _goal_joints(self, job: MoveJob, robot: SimRobot, goal: Mapping[str, Any], seed: list[float]) -> list[float]:
        if "target" in goal:
            q = list(self.project.targets[robot.name][str(goal["target"])])
        elif "config" in goal:
            q = job.units.joints_in(goal["config"], robot.prismatic)
            if goal.get("relative"):
                q = [a + b for a, b in zip(seed, q, strict=True)]
        else:
            pose = job.units.pose_in(goal["pose"])
            m = xyzrpy_to_matrix(pose)
            if goal.get("relative"):
                m = xyzrpy_to_matrix(robot.tcp(seed)) @ m
            elif goal.get("ref_frame") is not None and goal["ref_frame"] != robot.name:
                m = np.linalg.inv(robot.base) @ self._frame_world(str(goal["ref_frame"])) @ m
            sol = robot.ik(matrix_to_xyzrpy(m).tolist(), seed)
            if sol is None:
                raise Refused("no_path")
            q = sol
        if not robot.within_limits(q):
            raise Refused("no_path")
        return q

    def _duration(self, robot: SimRobot, q0: list[float], q1: list[float], speed: float) -> float:
        speed = max(float(speed), 1e-3)
        t = max((abs(b - a) / (v * speed) for a, b, v in zip(q0, q1, robot.velocity, strict=True)), default=0.0)
        vmax = self.session.max_speed.get(robot.name)
        if vmax and robot.has_kinematics:
            p0, p1 = robot.tcp(q0), robot.tcp(q1)
            t = max(t, math.dist(p0[:3], p1[:3]) / vmax)
        return t / self.speedup

    def _start_job(self, job: MoveJob, now: float) -> None:
        """Plan every segment from where the robot is, schedule the Feedbacks and the DelayedResponse."""
        robot = self.project.robots[job.robot]
        run = self._run(job.robot)
        c = self.conns.get(job.conn)
        run.job = job
        q = run.position(now)
        t = now
        try:
            for g in job.goals:
                q1 = self._goal_joints(job, robot, g, q)
                d = self._duration(robot, q, q1, float(g.get("speed", 1.0)))
                job.segments.append(Segment(q, q1, t, t + d))
                q, t = q1, t + d
        except Refused as r:  # unreachable: the move fails at once, the robot stays, the queue goes on
            job.segments = []
            job.done = True
            run.job = None
            if c is not None:
                self._error(c, job.topic, ReplyKind.DELAYED, job.id, r.situation, now)
            self._next_job(job.robot, now)
            return
        if c is not None:
            c.moves_started += 1
            if Fault.RESET_MID_MOVE in self.faults and c.moves_started == 1:
                mid = (now + t) / 2

                def reset(conn: Conn = c) -> None:
                    if conn.open:
                        self._emit(max(mid, conn.last_due), Close(conn.id, "reset-mid-move fault", reset=True))
                        conn.open = False

                self._at(mid, reset)
        job_cmd = self.spec.command(job.topic)
        feedback = job_cmd is not None and job_cmd.feedback.value
        for i, s in enumerate(job.segments):
            last = i == len(job.segments) - 1

            def seg_done(i: int = i, end: float = s.t1, last: bool = last) -> None:
                if job.done:
                    return
                conn = self.conns.get(job.conn)
                if feedback and conn is not None:
                    self._reply(conn, job.topic, ReplyKind.FEEDBACK, job.id, end, data={"seq": job.seq, "segment": i})
                if last:
                    self._finish_job(job, end, 0)

            self._at(s.t1, seg_done)

    def _finish_job(self, job: MoveJob, now: float, code: int) -> None:
        run = self._run(job.robot)
        job.done = True
        if run.job is job:
            run.joints = run.position(now)
            run.job = None
        conn = self.conns.get(job.conn)
        if conn is not None:
            self._reply(conn, job.topic, ReplyKind.DELAYED, job.id, now, code, {"seq": job.seq})
        if code == 0:
            self._next_job(job.robot, now)

    def _next_job(self, robot: str, now: float) -> None:
        run = self._run(robot)
        if run.job is None and run.queue:
            self._start_job(run.queue.popleft(), now)

    def _cancel_robot(self, robot: str, now: float) -> None:
        run = self.runs.get(robot)
        if run is None:
            return
        code = self.spec.policy_code("canceled_by_user")
        pending = [run.job] if run.job is not None else []
        pending += list(run.queue)
        run.queue.clear()
        for job in pending:
            self._finish_job(job, now, code)

    def _cancel_all(self, now: float) -> None:
        for r in list(self.runs):
            self._cancel_robot(r, now)

    def _h_CancelMove(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        self._cancel_robot(robot.name, x.now)
        return Accepted()

    # --------------------------------------------------------------------------------------- targets

    def _h_GetTargets(self, x: Ctx) -> Accepted:
        return Accepted({"targets": list(self._targets(str(x.args["robot_name"])))})

    def _target_joints(self, x: Ctx, robot: SimRobot) -> list[float] | None:
        if x.args.get("joint_config") is not None:
            q = x.args["joint_config"]
            if len(q) != len(robot.joint_names):
                raise Refused("invalid_argument")
            q = x.conn.units.joints_in(q, robot.prismatic)
        elif x.args.get("pose") is not None:
            pose = x.conn.units.pose_in(x.args["pose"])
            m = xyzrpy_to_matrix(pose)
            ref = x.args.get("ref_frame")
            if ref is not None and ref != robot.name:
                m = np.linalg.inv(robot.base) @ self._frame_world(str(ref)) @ m
            sol = robot.ik(matrix_to_xyzrpy(m).tolist(), self._run(robot.name).position(x.now))
            if sol is None:
                raise Refused("no_path")
            q = sol
        else:
            return None
        if not robot.within_limits(q):
            raise Refused("out_of_range")
        return list(q)

    def _h_CreateTarget(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        name = str(x.args["target_name"])
        targets = self.project.targets[robot.name]
        if name in targets:
            raise Refused("name_already_exists")
        self._check_preset(robot.name, x.args.get("preset_name"))
        q = self._target_joints(x, robot)
        if q is None:
            raise Refused("missing_argument")

        def finish(t: float) -> None:
            targets[name] = q

        return Accepted(work=SEQ_WORK_S["CreateTarget"], finish=finish)

    def _h_UpdateTarget(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        name = str(x.args["target_name"])
        self._target(robot.name, name)
        q = self._target_joints(x, robot)

        def finish(t: float) -> None:
            if q is not None:
                self.project.targets[robot.name][name] = q

        return Accepted(work=SEQ_WORK_S["UpdateTarget"], finish=finish)

    def _h_RenameTarget(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        old, new = str(x.args["target_name"]), str(x.args["new_name"])
        q = self._target(robot, old)
        targets = self.project.targets[robot]
        if new in targets:
            raise Refused("name_already_exists")
        targets[new] = q
        del targets[old]
        conns = self.project.connections[robot]
        for (a, b), kind in list(conns.items()):
            if old in (a, b):
                del conns[(a, b)]
                conns[(new if a == old else a, new if b == old else b)] = kind
        return Accepted()

    def _h_RemoveTarget(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        name = str(x.args["target_name"])
        self._target(robot, name)
        del self.project.targets[robot][name]
        conns = self.project.connections[robot]
        for key in [k for k in conns if name in k]:
            del conns[key]
        return Accepted()

    def _h_AddConnection(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        a, b = str(x.args["from_target"]), str(x.args["to_target"])
        self._target(robot, a)
        self._target(robot, b)
        kind = str(x.args.get("connection_type", "joint"))

        def finish(t: float) -> None:
            self.project.connections[robot][(a, b)] = kind

        return Accepted(work=SEQ_WORK_S["AddConnection"], finish=finish)

    def _h_RemoveConnection(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        a, b = str(x.args["from_target"]), str(x.args["to_target"])
        self._robot(robot)
        conns = self.project.connections[robot]
        key = (a, b) if (a, b) in conns else (b, a)
        if key not in conns:
            raise Refused("connection_not_found")
        del conns[key]
        return Accepted()
