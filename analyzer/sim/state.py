"""The simulated RapidPlan 2.4 controller, sans-IO: request bytes in, timed reply bytes out.

How this works: the server calls `open(conn, peer, now)`, `receive(conn, data, now)`, `close(conn, now)` and
`poll(now)`; each returns the `Outgoing` events (`Send`, `Close`, `Stop`) whose time has come, and
`next_deadline()` says when to poll next. Nothing here reads a clock or touches a socket: `now` is seconds on any
monotonic clock the caller chooses (tests pass a fake one).

A client line goes through the shared protocol core: `LineFramer` (bounded lines), `check_line` (formation rules,
coerced arguments), then `analyzer.protocol.modes.refusal` (mode and state gating, the one transition table), then
the command's handler below. Every refusal answers with the code `error_policy` names for its situation. All
replies are scheduled on one timer heap, so a DelayedResponse, a Feedback and a late Response (fault `slow`) are
just entries with a due time; replies to one connection never overtake each other.

Controller-wide state: `api` (modes.ApiState), the persisted per-project store (targets, connections, presets,
object states: "on disk", in memory), the non-persistent session settings (speed limits, interrupt behaviour,
alternate locations, scene modelling; reset by LoadProject/UnloadProject), the robots' joint positions and move
queues, and the global seq counter. Per connection: framer, reply format and units.

Moves: each accepted Move/CombinedMove gets a fresh global seq. A robot runs one move at a time; later moves queue
behind it (per robot, in arrival order) and start when the previous one ends. A move's duration is the largest
joint distance / (joint velocity x speed), at least the TCP distance / SetMaxLinearSpeed when that is set, divided
by the speedup; joints move linearly in joint space (interp: linear is not simulated as a Cartesian path).
CancelMove stops the running move where it is and drops the queue: each of those moves ends with a DelayedResponse
carrying canceled_by_user. EnterConfigurationMode and faults cancel the same way.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import math
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from analyzer.protocol import modes
from analyzer.protocol.framer import Line, LineFramer
from analyzer.protocol.messages import ReplyFormat, ReplyKind, Request
from analyzer.protocol.spec import ApiSpec, CommandSpec, load_spec
from analyzer.protocol.validate import CheckedRequest, check_line
from analyzer.sim.encode import encode_reply
from analyzer.sim.faults import SLOW_RESPONSE_S, TCP_OFFSET_MM, Fault
from analyzer.sim.kinematics import (
    SimRobot,
    demo_cell_yaml,
    load_robots,
    matrix_to_xyzrpy,
    project_name_for,
    xyzrpy_to_matrix,
)

log = logging.getLogger("analyzer.sim")

# ------------------------------------------------------------------------------------------------- events


@dataclass(frozen=True, slots=True)
class Send:
    conn: int
    data: bytes


@dataclass(frozen=True, slots=True)
class Close:
    conn: int
    reason: str
    reset: bool = False  # abort with RST instead of an orderly FIN


@dataclass(frozen=True, slots=True)
class Stop:
    """The controller shut down (Shutdown succeeded): the server stops listening."""

    reason: str


Outgoing = Send | Close | Stop

# ------------------------------------------------------------------------------------------------- tables

# Simulated work time of the non-move commands that announce a seq (seconds before speedup).
SEQ_WORK_S: Mapping[str, float] = {
    "LoadProject": 0.2,
    "EnterOperationMode": 0.1,
    "CreateTarget": 0.05,
    "UpdateTarget": 0.05,
    "AddConnection": 0.05,
    "GenerateInterlockData": 0.2,
}

# Formation violation (catalog symbol) -> error_policy situation of the reply.
VIOLATION_SITUATION: Mapping[str, str] = {
    "not-inline-yaml": "not_inline_yaml",
    "missing-topic": "not_inline_yaml",
    "unknown-topic": "unknown_topic",
    "invalid-request-type": "invalid_request_type",
    "invalid-id": "invalid_argument",
    "missing-required-argument": "missing_argument",
    "invalid-argument-value": "invalid_argument",
    "argument-out-of-range": "out_of_range",
    "invalid-string-characters": "invalid_argument",
    "invalid-boolean": "invalid_argument",
    "non-ascii": "invalid_argument",
    "unsupported-move-combination": "unsupported_combination",
}

LENGTH_MM: Mapping[str, float] = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "ft": 304.8}
ANGLE_DEG: Mapping[str, float] = {"deg": 1.0, "rad": 180.0 / math.pi}

# What the demo project has that a cell.yaml does not describe (simulator assumptions, docs/simulator.md).
DEFAULT_PRESETS: tuple[str, ...] = ("default", "slow")
DEFAULT_STATEFUL_OBJECTS: Mapping[str, tuple[str, ...]] = {"gripper": ("open", "closed")}
UNKNOWN_TOPIC = "Unknown"

# ------------------------------------------------------------------------------------------------- state


@dataclass
class Units:
    length: str = "mm"
    angle: str = "deg"


@dataclass
class Conn:
    id: int
    ip: str
    framer: LineFramer
    fmt: ReplyFormat
    units: Units
    last_due: float = 0.0
    open: bool = True  # False: no more replies get scheduled (a Close is on its way)
    closed: bool = False  # the Close went out: anything still queued for it is dropped
    moves_started: int = 0


@dataclass
class Project:
    """One project the controller knows, with its stored-on-disk (persisted) state."""

    name: str
    robots: dict[str, SimRobot]
    models: list[str]
    targets: dict[str, dict[str, list[float]]] = field(default_factory=dict)  # robot -> target -> joints
    connections: dict[str, dict[tuple[str, str], str]] = field(default_factory=dict)  # robot -> (from,to) -> type
    active_preset: dict[str, str] = field(default_factory=dict)
    object_states: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for r, sr in self.robots.items():
            self.targets.setdefault(r, {k: list(v) for k, v in sr.targets.items()})
            self.connections.setdefault(r, {})
            self.active_preset.setdefault(r, DEFAULT_PRESETS[0])
        for o, states in DEFAULT_STATEFUL_OBJECTS.items():
            self.object_states.setdefault(o, states[0])


@dataclass
class Session:
    """Non-persistent settings of the loaded project: start over at every LoadProject / UnloadProject."""

    max_speed: dict[str, float] = field(default_factory=dict)  # robot -> mm/s
    max_accel: dict[str, float] = field(default_factory=dict)
    interrupt: dict[str, tuple[float | None, bool | None]] = field(default_factory=dict)
    alternate: dict[str, tuple[str, str, float | None]] = field(default_factory=dict)
    frames: dict[str, tuple[list[float], str]] = field(default_factory=dict)  # name -> (pose mm/deg, parent)
    boxes: dict[str, tuple[list[float], list[float], str]] = field(default_factory=dict)  # dims, pose, parent
    objects: dict[str, tuple[str, list[float], str]] = field(default_factory=dict)  # model, pose, parent


@dataclass
class Segment:
    q0: list[float]
    q1: list[float]
    t0: float
    t1: float


@dataclass
class MoveJob:
    """An accepted Move or CombinedMove: queued, then running, then finished or cancelled."""

    seq: int
    conn: int
    id: Any
    topic: str  # Move | CombinedMove
    robot: str
    goals: list[dict[str, Any]]  # one coerced Move argument mapping per segment
    units: Units
    segments: list[Segment] = field(default_factory=list)
    done: bool = False


@dataclass
class RobotRun:
    joints: list[float]
    job: MoveJob | None = None
    queue: deque[MoveJob] = field(default_factory=deque)

    def position(self, now: float) -> list[float]:
        job = self.job
        if job is None or not job.segments:
            return list(self.joints)
        for s in job.segments:
            if now < s.t1:
                if now <= s.t0:
                    return list(s.q0)
                u = (now - s.t0) / (s.t1 - s.t0)
                return [a + (b - a) * u for a, b in zip(s.q0, s.q1, strict=True)]
        return list(job.segments[-1].q1)


class Refused(Exception):
    """A handler refuses the request with an error_policy situation."""

    def __init__(self, situation: str) -> None:
        super().__init__(situation)
        self.situation = situation


@dataclass
class Accepted:
    data: dict[str, Any] = field(default_factory=dict)
    # seq commands: work seconds until the DelayedResponse, and what happens then (may raise Refused)
    work: float = 0.0
    finish: Callable[[float], None] | None = None
    # Move/CombinedMove: starts the job once its seq is known; the job sends its own DelayedResponse
    job: Callable[[int], None] | None = None


@dataclass(frozen=True, slots=True)
class Ctx:
    conn: Conn
    cmd: CommandSpec
    args: dict[str, Any]
    id: Any
    now: float


# ------------------------------------------------------------------------------------------------- controller


class ControllerState:
    """The whole controller; see the module docstring."""

    def __init__(
        self,
        spec: ApiSpec | None = None,
        cells: Sequence[Path | str] = (),
        faults: Iterable[Fault] = (),
        speedup: float = 1.0,
        include_demo: bool = True,
    ) -> None:
        self.spec = spec or load_spec()
        self.faults = frozenset(faults)
        self.speedup = speedup if speedup > 0 else 1.0
        self.projects: dict[str, Project] = {}
        paths: list[Path] = []
        if include_demo:
            paths.append(demo_cell_yaml())
        paths += [Path(c) for c in cells]
        for p in paths:
            robots, models = load_robots(p)
            name = project_name_for(p)
            self.projects[name] = Project(name, robots, models)
        self.default_project: str | None = None
        self.api = modes.ApiState()
        self.session = Session()
        self.runs: dict[str, RobotRun] = {}
        self.conns: dict[int, Conn] = {}
        self.ip_defaults: dict[str, tuple[ReplyFormat | None, Units | None]] = {}
        self._seq = 0
        self._seq_calls = 0
        self._busy: set[str] = set()  # seq commands whose work is in progress
        self._timers: list[tuple[float, int, Callable[[], None]]] = []
        self._tick = itertools.count()
        self._out: list[tuple[float, int, Outgoing]] = []
        self._now = 0.0
        self.stopped = False

    # --------------------------------------------------------------------------------------- public API

    def open(self, conn_id: int, peer: str | tuple[Any, ...], now: float) -> list[Outgoing]:
        ip = peer if isinstance(peer, str) else str(peer[0])
        fmt, units = self.ip_defaults.get(ip, (None, None))
        default_fmt = ReplyFormat(str(self._conv("default_response_type", "yaml")))
        du = self._conv("default_units", {"length": "mm", "angle": "deg"})
        base_units = Units(str(du.get("length", "mm")), str(du.get("angle", "deg")))
        self.conns[conn_id] = Conn(
            conn_id, ip, LineFramer(self.spec.formation.max_request_bytes.value),
            fmt or default_fmt, replace(units) if units else base_units, now,
        )
        return self.poll(now)

    def close(self, conn_id: int, now: float) -> list[Outgoing]:
        """The peer closed (or the server gave up on) the connection."""
        c = self.conns.pop(conn_id, None)
        if c is not None:
            c.open = False
            if not any(o.ip == c.ip for o in self.conns.values()):
                self.ip_defaults.pop(c.ip, None)  # set_ip_default lasts while the IP keeps a connection open
        return self.poll(now)

    def receive(self, conn_id: int, data: bytes, now: float) -> list[Outgoing]:
        self._run_timers(now)
        c = self.conns.get(conn_id)
        if c is None or not c.open:
            return self.poll(now)
        limit = self.spec.formation.max_request_bytes.value
        for line in c.framer.feed(data):
            if not c.open:
                break
            if line.oversize:
                self._drop_oversize(c, now)
                break
            self._line(c, line, now)
        if c.open and c.framer.buffered >= limit:
            self._drop_oversize(c, now)  # no need to wait for the terminator of a line already too long
        return self.poll(now)

    def poll(self, now: float) -> list[Outgoing]:
        self._run_timers(now)
        out: list[Outgoing] = []
        while self._out and self._out[0][0] <= now:
            _, _, ev = heapq.heappop(self._out)
            if isinstance(ev, (Send, Close)):
                c = self.conns.get(ev.conn)
                if c is None or c.closed:
                    continue
                if isinstance(ev, Close):
                    c.open = False
                    c.closed = True
            out.append(ev)
        return out

    def next_deadline(self) -> float | None:
        times = [t[0] for t in self._timers[:1]] + [o[0] for o in self._out[:1]]
        return min(times) if times else None

    def inject_fault(self, now: float) -> None:
        """A controller fault (e-stop, drive error): FAULT mode, moves cancelled, control lost."""
        self._run_timers(now)
        self._cancel_all(now)
        self.api = modes.enter_fault(self.api)

    def joints(self, robot: str, now: float) -> list[float]:
        return self._run(robot).position(now)

    # --------------------------------------------------------------------------------------- plumbing

    def _conv(self, name: str, default: Any) -> Any:
        f = self.spec.convention(name)
        return default if f is None else f.value

    def _run_timers(self, now: float) -> None:
        while self._timers and self._timers[0][0] <= now:
            due, _, fn = heapq.heappop(self._timers)
            self._now = due
            fn()
        self._now = now

    def _at(self, due: float, fn: Callable[[], None]) -> None:
        heapq.heappush(self._timers, (due, next(self._tick), fn))

    def _emit(self, due: float, ev: Outgoing) -> None:
        heapq.heappush(self._out, (due, next(self._tick), ev))

    def _send(self, c: Conn, line: bytes, due: float) -> None:
        if not c.open:
            return
        due = max(due, c.last_due)
        c.last_due = due
        self._emit(due, Send(c.id, line))

    def _reply(self, c: Conn, topic: str, kind: ReplyKind, req_id: Any, due: float, code: int = 0,
               data: Mapping[str, Any] | None = None) -> None:
        if kind is ReplyKind.DELAYED and Fault.DROP_DELAYED in self.faults:
            return
        fmt = c.fmt
        if Fault.YAML_IN_CSV_MODE in self.faults:
            fmt = ReplyFormat.YAML
        if kind is ReplyKind.RESPONSE and Fault.SLOW in self.faults:
            due += SLOW_RESPONSE_S / self.speedup
        if Fault.WRONG_ID in self.faults and req_id is not None:
            digits = str(req_id).lstrip("-")
            req_id = str(int(req_id) + 1000) if digits.isascii() and digits.isdigit() else f"{req_id}_x"
        self._send(c, encode_reply(self.spec, topic, kind, fmt, id=req_id, code=code, data=data), due)

    def _error(self, c: Conn, topic: str, kind: ReplyKind, req_id: Any, situation: str, due: float) -> None:
        self._reply(c, topic, kind, req_id, due, self.spec.policy_code(situation))

    def _next_seq(self) -> int:
        self._seq_calls += 1
        if Fault.DUPLICATE_SEQ in self.faults and self._seq_calls % 2 == 0 and self._seq > 0:
            return self._seq
        self._seq += 1
        return self._seq

    def _drop_oversize(self, c: Conn, now: float) -> None:
        log.info("conn %d: request of %d+ bytes dropped, connection closed (request-too-long)", c.id,
                 self.spec.formation.max_request_bytes.value)
        self._emit(max(now, c.last_due), Close(c.id, "request-too-long"))
        c.open = False

    # --------------------------------------------------------------------------------------- requests

    def _line(self, c: Conn, line: Line, now: float) -> None:
        checked = check_line(line, self.spec)
        req = checked.request
        if req is None and not checked.violations:
            return  # an empty line: nothing to answer
        req_id = req.id if req is not None and isinstance(req.id, str) else None
        if checked.rejected:
            v = checked.rejecting[0]
            situation = VIOLATION_SITUATION.get(v.rule, "invalid_argument")
            topic = checked.command.name if checked.command else self._echo_topic(req)
            log.info("conn %d: rejected %s: %s (%s)", c.id, topic, v.message, v.rule)
            self._error(c, topic, ReplyKind.RESPONSE, req_id, situation, now)
            return
        cmd = checked.command
        assert cmd is not None and req is not None
        self._command(c, cmd, checked, req_id, now)

    def _echo_topic(self, req: Request | None) -> str:
        t = req.topic_str if req is not None else None
        if t and self.spec.formation.string_pattern.value.match(t):
            return t
        return UNKNOWN_TOPIC

    def _command(self, c: Conn, cmd: CommandSpec, checked: CheckedRequest, req_id: Any, now: float) -> None:
        args = dict(checked.args)
        ctx = Ctx(c, cmd, args, req_id, now)
        situation = modes.refusal(self.api, cmd, args, self.spec)
        if situation is not None and Fault.ACCEPT_IN_WRONG_MODE in self.faults and \
                modes.mode_refusal(self.api.mode, cmd) is not None:
            self._fake_success(ctx)
            return
        if situation is not None:
            log.info("conn %d: refused %s in %s: %s", c.id, cmd.name, self.api.mode.value, situation)
            self._error(c, cmd.name, ReplyKind.RESPONSE, req_id, situation, now)
            return
        handler = getattr(self, "_h_" + cmd.name, None)
        try:
            if cmd.seq.value and cmd.name in self._busy:
                raise Refused("project_load_in_progress" if cmd.name == "LoadProject" else "already_executing")
            result = handler(ctx) if handler is not None else Accepted()
        except Refused as r:
            log.info("conn %d: refused %s: %s", c.id, cmd.name, r.situation)
            self._error(c, cmd.name, ReplyKind.RESPONSE, req_id, r.situation, now)
            return
        if not cmd.seq.value:
            self._apply(cmd.name, args)
            self._reply(c, cmd.name, ReplyKind.RESPONSE, req_id, now, data=result.data)
            if cmd.name == "Shutdown":
                self._shutdown(now)
            return
        seq = self._next_seq()
        self._reply(c, cmd.name, ReplyKind.RESPONSE, req_id, now, data={"seq": seq, **result.data})
        if result.job is not None:
            result.job(seq)
            return
        self._busy.add(cmd.name)
        due = now + result.work / self.speedup

        def done() -> None:
            self._busy.discard(cmd.name)
            try:
                if result.finish is not None:
                    result.finish(due)
            except Refused as r:
                self._error(c, cmd.name, ReplyKind.DELAYED, req_id, r.situation, due)
                return
            self._apply(cmd.name, args)
            self._reply(c, cmd.name, ReplyKind.DELAYED, req_id, due, data={"seq": seq})

        self._at(due, done)

    def _fake_success(self, ctx: Ctx) -> None:
        """Fault accept-in-wrong-mode: code 0 without acting (and a code-0 DelayedResponse for seq commands)."""
        c, cmd = ctx.conn, ctx.cmd
        if cmd.seq.value:
            seq = self._next_seq()
            self._reply(c, cmd.name, ReplyKind.RESPONSE, ctx.id, ctx.now, data={"seq": seq})
            self._reply(c, cmd.name, ReplyKind.DELAYED, ctx.id, ctx.now, data={"seq": seq})
        else:
            self._reply(c, cmd.name, ReplyKind.RESPONSE, ctx.id, ctx.now)

    def _apply(self, name: str, args: Mapping[str, Any]) -> None:
        robots = None
        if name == "LoadProject":
            robots = list(self.projects[str(args["project_name"])].robots)
        self.api = modes.apply_success(self.api, name, args, project_robots=robots)

    def _shutdown(self, now: float) -> None:
        self._cancel_all(now)
        for c in list(self.conns.values()):
            self._emit(max(now, c.last_due), Close(c.id, "controller shut down"))
        self._emit(now, Stop("Shutdown"))
        self.stopped = True

    # --------------------------------------------------------------------------------------- helpers

    @property
    def project(self) -> Project:
        assert self.api.project is not None
        return self.projects[self.api.project]

    def _robot(self, name: str) -> SimRobot:
        r = self.project.robots.get(name)
        if r is None:
            raise Refused("robot_not_found")
        return r

    def _run(self, name: str) -> RobotRun:
        run = self.runs.get(name)
        if run is None:
            robot = self._robot(name) if self.api.project else None
            start = list(robot.targets.get("home", [0.0] * len(robot.joint_names))) if robot else []
            run = self.runs[name] = RobotRun(start)
        return run

    def _targets(self, robot: str) -> dict[str, list[float]]:
        self._robot(robot)
        return self.project.targets[robot]

    def _target(self, robot: str, name: str) -> list[float]:
        t = self._targets(robot).get(name)
        if t is None:
            raise Refused("target_not_found")
        return t

    def _check_preset(self, robot: str, preset: Any) -> None:
        if preset is not None and preset not in DEFAULT_PRESETS:
            raise Refused("preset_not_found")

    # unit conversion: API values of a connection <-> internal mm / deg
    def _pose_in(self, u: Units, pose: Sequence[float]) -> list[float]:
        lf, af = LENGTH_MM[u.length], ANGLE_DEG[u.angle]
        return [pose[0] * lf, pose[1] * lf, pose[2] * lf, pose[3] * af, pose[4] * af, pose[5] * af]

    def _pose_out(self, u: Units, pose: Sequence[float]) -> list[float]:
        lf, af = LENGTH_MM[u.length], ANGLE_DEG[u.angle]
        return [pose[0] / lf, pose[1] / lf, pose[2] / lf, pose[3] / af, pose[4] / af, pose[5] / af]

    def _joints_in(self, u: Units, robot: SimRobot, q: Sequence[float]) -> list[float]:
        lf, af = LENGTH_MM[u.length], ANGLE_DEG[u.angle]
        return [v * (lf if p else af) for v, p in zip(q, robot.prismatic, strict=True)]

    def _joints_out(self, u: Units, robot: SimRobot, q: Sequence[float]) -> list[float]:
        lf, af = LENGTH_MM[u.length], ANGLE_DEG[u.angle]
        return [v / (lf if p else af) for v, p in zip(q, robot.prismatic, strict=True)]

    def _frame_world(self, name: str, depth: int = 0) -> np.ndarray:
        """A frame's placement in the world (mm): world, a robot's base, an added frame, box or object."""
        if name == "world":
            return np.eye(4)
        if self.api.project and name in self.project.robots:
            return self.project.robots[name].base
        s = self.session
        entry: tuple[list[float], str] | None = None
        if name in s.frames:
            entry = s.frames[name]
        elif name in s.boxes:
            entry = (s.boxes[name][1], s.boxes[name][2])
        elif name in s.objects:
            entry = (s.objects[name][1], s.objects[name][2])
        if entry is None or depth > 32:
            raise Refused("frame_not_found")
        return self._frame_world(entry[1], depth + 1) @ xyzrpy_to_matrix(entry[0])

    def _known_frame(self, name: str) -> bool:
        try:
            self._frame_world(name)
        except Refused:
            return False
        return True

    # --------------------------------------------------------------------------------------- project / modes

    def _h_SetResponseType(self, x: Ctx) -> Accepted:
        fmt = ReplyFormat(str(x.args["response_type"]))
        x.conn.fmt = fmt
        if x.args.get("set_ip_default"):
            old = self.ip_defaults.get(x.conn.ip, (None, None))
            self.ip_defaults[x.conn.ip] = (fmt, old[1])
        return Accepted()

    def _h_SetUnits(self, x: Ctx) -> Accepted:
        u = x.conn.units
        u.length = str(x.args.get("length", u.length))
        u.angle = str(x.args.get("angle", u.angle))
        if x.args.get("set_ip_default"):
            old = self.ip_defaults.get(x.conn.ip, (None, None))
            self.ip_defaults[x.conn.ip] = (old[0], replace(u))
        return Accepted()

    def _h_GetUnits(self, x: Ctx) -> Accepted:
        return Accepted({"length": x.conn.units.length, "angle": x.conn.units.angle})

    def _h_GetMode(self, x: Ctx) -> Accepted:
        return Accepted({"mode": self.api.mode.value})

    def _h_ClearFaults(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_GetLoadedProject(self, x: Ctx) -> Accepted:
        return Accepted({"project_name": self.api.project or ""})

    def _h_LoadProject(self, x: Ctx) -> Accepted:
        name = str(x.args["project_name"])
        if name not in self.projects:
            raise Refused("project_not_found")

        def finish(t: float) -> None:
            self._reset_session()

        return Accepted(work=SEQ_WORK_S["LoadProject"], finish=finish)

    def _h_UnloadProject(self, x: Ctx) -> Accepted:
        self._reset_session()
        return Accepted()

    def _reset_session(self) -> None:
        # the robots stay where they physically are; only the settings of the old project go
        self.session = Session()

    def _h_SetDefaultProject(self, x: Ctx) -> Accepted:
        name = x.args.get("project_name")
        if name is not None and name not in self.projects:
            raise Refused("project_not_found")
        self.default_project = name
        return Accepted()

    def _h_EnterOperationMode(self, x: Ctx) -> Accepted:
        return Accepted(work=SEQ_WORK_S["EnterOperationMode"])

    def _h_EnterConfigurationMode(self, x: Ctx) -> Accepted:
        self._cancel_all(x.now)
        return Accepted()

    def _h_GenerateInterlockData(self, x: Ctx) -> Accepted:
        return Accepted(work=SEQ_WORK_S["GenerateInterlockData"])

    # --------------------------------------------------------------------------------------- robots

    def _h_ActivateRobots(self, x: Ctx) -> Accepted:
        project = x.args.get("project_name")
        if project is not None and project != self.api.project:
            raise Refused("project_not_found")
        for r in x.args["robot_names"]:
            self._robot(r)
        return Accepted()

    def _h_DeactivateRobot(self, x: Ctx) -> Accepted:
        self._cancel_robot(str(x.args["robot_name"]), x.now)
        return Accepted()

    def _h_AcquireControl(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_ReleaseControl(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_SetMaxLinearSpeed(self, x: Ctx) -> Accepted:
        return self._limit(x, "speed", self.session.max_speed)

    def _h_SetMaxLinearAcceleration(self, x: Ctx) -> Accepted:
        return self._limit(x, "acceleration", self.session.max_accel)

    def _limit(self, x: Ctx, key: str, table: dict[str, float]) -> Accepted:
        robot = str(x.args["robot_name"])
        if x.args.get("reset"):
            table.pop(robot, None)
            return Accepted()
        value = x.args.get(key)
        if value is None:
            raise Refused("missing_argument")
        if value <= 0:
            raise Refused("out_of_range")
        table[robot] = float(value) * LENGTH_MM[x.conn.units.length]
        return Accepted()

    def _h_SetInterruptBehavior(self, x: Ctx) -> Accepted:
        self.session.interrupt[str(x.args["robot_name"])] = (x.args.get("timeout"), x.args.get("complete_move"))
        return Accepted()

    def _h_SetAlternateLocation(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        target = x.args.get("target_name", x.args.get("target"))
        if target is not None:
            self._target(robot, str(target))
        self.session.alternate[robot] = (str(target or ""), str(x.args.get("mode", "0")), x.args.get("timeout"))
        return Accepted()

    def _h_SetRobotPreset(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        self._check_preset(robot, x.args["preset_name"])
        self.project.active_preset[robot] = str(x.args["preset_name"])
        return Accepted()

    def _h_GetRobotPresets(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        self._robot(robot)
        return Accepted({"active_preset": self.project.active_preset[robot], "presets": list(DEFAULT_PRESETS)})

    def _h_GetJointConfiguration(self, x: Ctx) -> Accepted:
        robot = self._robot(str(x.args["robot_name"]))
        q = self._joints_out(x.conn.units, robot, self._run(robot.name).position(x.now))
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
            pose = matrix_to_xyzrpy(m)
        return Accepted({"pose": self._pose_out(x.conn.units, pose)})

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
            q = self._joints_in(job.units, robot, goal["config"])
            if goal.get("relative"):
                q = [a + b for a, b in zip(seed, q, strict=True)]
        else:
            pose = self._pose_in(job.units, goal["pose"])
            m = xyzrpy_to_matrix(pose)
            if goal.get("relative"):
                m = xyzrpy_to_matrix(robot.tcp(seed)) @ m
            elif goal.get("ref_frame") is not None and goal["ref_frame"] != robot.name:
                m = np.linalg.inv(robot.base) @ self._frame_world(str(goal["ref_frame"])) @ m
            sol = robot.ik(matrix_to_xyzrpy(m), seed)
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
            q = self._joints_in(x.conn.units, robot, q)
        elif x.args.get("pose") is not None:
            pose = self._pose_in(x.conn.units, x.args["pose"])
            m = xyzrpy_to_matrix(pose)
            ref = x.args.get("ref_frame")
            if ref is not None and ref != robot.name:
                m = np.linalg.inv(robot.base) @ self._frame_world(str(ref)) @ m
            sol = robot.ik(matrix_to_xyzrpy(m), self._run(robot.name).position(x.now))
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

    # --------------------------------------------------------------------------------------- scene

    def _h_GetObjectStates(self, x: Ctx) -> Accepted:
        return Accepted({"object_states": dict(self.project.object_states)})

    def _h_GetStatefulObjects(self, x: Ctx) -> Accepted:
        return Accepted({"objects": list(DEFAULT_STATEFUL_OBJECTS)})

    def _set_object_state(self, obj: Any, state: Any) -> None:
        states = DEFAULT_STATEFUL_OBJECTS.get(str(obj))
        if states is None:
            raise Refused("object_not_found")
        if str(state) not in states:
            raise Refused("object_state_not_found")

    def _h_SetObjectState(self, x: Ctx) -> Accepted:
        self._set_object_state(x.args["object_name"], x.args["state_name"])
        self.project.object_states[str(x.args["object_name"])] = str(x.args["state_name"])
        return Accepted()

    def _h_SetWorkcellState(self, x: Ctx) -> Accepted:
        presets = x.args.get("presets") or {}
        states = x.args.get("object_states") or {}
        if not isinstance(presets, dict) or not isinstance(states, dict):
            raise Refused("invalid_argument")
        for r, p in presets.items():  # check everything first: a refused command changes nothing
            self._robot(str(r))
            self._check_preset(str(r), p)
        for o, s in states.items():
            self._set_object_state(o, s)
        for r, p in presets.items():
            self.project.active_preset[str(r)] = str(p)
        for o, s in states.items():
            self.project.object_states[str(o)] = str(s)
        return Accepted()

    def _h_GetFrames(self, x: Ctx) -> Accepted:
        return Accepted({"frames": ["world", *self.project.robots, *self.session.frames]})

    def _name_taken(self, name: str) -> bool:
        s = self.session
        return name == "world" or name in self.project.robots or name in s.frames or name in s.boxes \
            or name in s.objects

    def _pose_arg(self, x: Ctx, key: str = "pose") -> list[float]:
        return self._pose_in(x.conn.units, x.args.get(key) or [0, 0, 0, 0, 0, 0])

    def _h_AddFrame(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["frame_name"]), str(x.args.get("parent_frame", "world"))
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        self.session.frames[name] = (self._pose_arg(x), parent)
        return Accepted()

    def _h_UpdateFrame(self, x: Ctx) -> Accepted:
        name = str(x.args["frame_name"])
        if name not in self.session.frames:
            raise Refused("frame_not_found")
        parent = str(x.args.get("parent_frame") or self.session.frames[name][1])
        self._frame_world(parent)
        pose = self._pose_arg(x) if "pose" in x.args else self.session.frames[name][0]
        self.session.frames[name] = (pose, parent)
        return Accepted()

    def _h_RemoveFrames(self, x: Ctx) -> Accepted:
        names = [str(n) for n in x.args.get("frame_names", list(self.session.frames))]  # none named: all
        if any(n not in self.session.frames for n in names):
            raise Refused("frame_not_found")
        for n in names:
            del self.session.frames[n]
        return Accepted()

    def _h_AddBox(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["box_name"]), str(x.args.get("parent_frame", "world"))
        dims = x.args["size"] if "size" in x.args else x.args["dimensions"]
        if len(dims) != 3 or any(d <= 0 for d in dims):
            raise Refused("invalid_argument")
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        lf = LENGTH_MM[x.conn.units.length]
        self.session.boxes[name] = ([d * lf for d in dims], self._pose_arg(x), parent)
        return Accepted()

    def _h_AddObject(self, x: Ctx) -> Accepted:
        name, parent = str(x.args["object_name"]), str(x.args.get("parent_frame", "world"))
        model = str(x.args["object_type"] if "object_type" in x.args else x.args["model_name"])
        if model not in self.project.models:
            raise Refused("model_not_found")
        if self._name_taken(name):
            raise Refused("name_already_exists")
        self._frame_world(parent)
        self.session.objects[name] = (model, self._pose_arg(x), parent)
        return Accepted()

    def _h_RemoveBoxes(self, x: Ctx) -> Accepted:
        names = [str(n) for n in x.args.get("box_names", list(self.session.boxes))]  # none named: all
        if any(n not in self.session.boxes for n in names):
            raise Refused("box_not_found")
        for n in names:
            del self.session.boxes[n]
        return Accepted()

    def _h_RemoveObjects(self, x: Ctx) -> Accepted:
        names = [str(n) for n in x.args.get("object_names", list(self.session.objects))]  # none named: all
        if any(n not in self.session.objects for n in names):
            raise Refused("object_not_found")
        for n in names:
            del self.session.objects[n]
        return Accepted()

    def _parent_of(self, name: str) -> str | None:
        s = self.session
        for t in (s.frames, s.boxes, s.objects):
            if name in t:
                return str(t[name][-1])
        return None

    def _h_Reparent(self, x: Ctx) -> Accepted:
        a = x.args
        child = str(a["box_name"] if "box_name" in a else a["child_name"])
        parent = str(a["parent_frame"] if "parent_frame" in a else a["parent_name"])
        s = self.session
        table: dict[str, Any] | None = next((t for t in (s.frames, s.boxes, s.objects) if child in t), None)
        if table is None:
            raise Refused("frame_not_found")
        parent_world = self._frame_world(parent)
        # a cycle would make the frame tree unusable: refuse a parent that hangs below the child
        p: str | None = parent
        for _ in range(64):
            if p is None:
                break
            if p == child:
                raise Refused("invalid_argument")
            p = self._parent_of(p)
        entry = table[child]
        pose = entry[0] if table is s.frames else entry[1]
        if x.args.get("keep_world_pose", True):
            pose = matrix_to_xyzrpy(np.linalg.inv(parent_world) @ self._frame_world(child))
        if table is s.frames:
            table[child] = (pose, parent)
        else:
            table[child] = (entry[0], pose, parent)
        return Accepted()


__all__ = ["Close", "ControllerState", "Outgoing", "Send", "Stop"]
