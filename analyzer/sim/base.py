"""What every part of the simulated controller shares: its state, the one timer heap, and the reply plumbing.

`ControllerBase` holds the controller-wide state (`api`, the projects with their persisted store, the session
settings, the robots' runs, the connections, the seq counter) and the timer heap every reply goes through: a
handler schedules with `_at(due, fn)` and answers with `_reply`, which applies the reply faults (slow, wrong id,
YAML in CSV mode, dropped DelayedResponse) and keeps the replies of one connection in order (`Conn.last_due`).
`poll(now)` hands out what is due. The handlers live in `scene.py`, `motion.py` and `state.py`, each a subclass
of the one before: ControllerBase <- Scene <- Motion <- ControllerState.
"""

from __future__ import annotations

import heapq
import itertools
import logging
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analyzer.cell import demo_cell_path
from analyzer.cell.units import Units
from analyzer.protocol import modes
from analyzer.protocol.framer import LineFramer
from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import ReplyFormat, ReplyKind
from analyzer.protocol.spec import ApiSpec, CommandSpec
from analyzer.sim.encode import encode_reply
from analyzer.sim.faults import SLOW_RESPONSE_S, Fault
from analyzer.sim.robots import SimRobot, load_robots, project_name_for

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

# What the demo project has that a cell.yaml does not describe (simulator assumptions, docs/simulator.md).
DEFAULT_PRESETS: tuple[str, ...] = ("default", "slow")
DEFAULT_STATEFUL_OBJECTS: Mapping[str, tuple[str, ...]] = {"gripper": ("open", "closed")}

# ------------------------------------------------------------------------------------------------- state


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


# ------------------------------------------------------------------------------------------------- base


class ControllerBase:
    """State, timer heap and reply plumbing; see the module docstring."""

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
            paths.append(demo_cell_path())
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

    # --------------------------------------------------------------------------------------- schedule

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

    # --------------------------------------------------------------------------------------- lookups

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

