"""What the replay keeps: the requests it follows, the moves and their goals, each robot's state, the findings.

Everything here is in the cell's units (mm / deg); values on the wire are converted when a request is taken in
(analyzer.motion.units); messages show values with `fmt`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from analyzer.cell import RobotModel
from analyzer.cell.units import Units
from analyzer.protocol.spec import Confidence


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


def emit(out: list[KinFinding], symbol: str, message: str, req: Req | None, conf: Confidence, *,
         time_ns: int | None = None, key: str = "", related_line: int | None = None) -> None:
    """Append a finding on `req`'s line (its time unless `time_ns`); `related_line`: a controller line."""
    out.append(KinFinding(
        symbol, message, conf, req.connection if req else None, req.line if req else None,
        time_ns if time_ns is not None else (req.time_ns if req else None), req.topic if req else None,
        req.id if req else None, req.text if req else None, key, related_line,
        "controller" if related_line is not None else None))


def floats(v: Any) -> list[float] | None:
    if isinstance(v, Mapping):
        v = list(v.values())
    if not isinstance(v, (list, tuple)):
        return None
    try:
        return [float(x) for x in v]
    except (TypeError, ValueError):
        return None


def fmt(q: Sequence[float] | np.ndarray) -> str:
    """Values as the messages show them: `[1.00, -20.50]`."""
    return "[" + ", ".join(f"{float(x):.2f}" for x in q) + "]"


def num(v: Any, default: float) -> float:
    try:
        return float(v)
    except (TypeError, ValueError):
        return default


def truthy(v: Any) -> bool:
    """A boolean argument as clients write it (`true`, `yes`, `1`, `on`, any case)."""
    return str(v).lower() in ("true", "yes", "1", "on")


def limits_text(model: RobotModel, names: Sequence[str]) -> str:
    parts = []
    for n in names:
        i = model.joint_names.index(n)
        parts.append(f"{n} limits [{model.lower[i]:g}, {model.upper[i]:g}]")
    return "; ".join(parts)
