"""What the report shows of the recorded motion (check --cell): per move the joint series, clearance and
collision snapshots, already in the API's units. Plain data without numpy or pinocchio: built by
report/kinematics.py from the kinematic replay, drawn by the report's kinematics panel."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class JointSeries:
    name: str
    lower: float
    upper: float
    values: Sequence[float]  # one per MoveKinematics.times_ns entry
    unit: str = "deg"  # deg (revolute) or mm (prismatic), as the API and cell.yaml write them


@dataclass(frozen=True, slots=True)
class CollisionSnapshot:
    """The robot and what it hits at one instant, already projected to 2D (millimetres in the view plane).

    `segments` are robot links (x1, y1, x2, y2); `boxes` obstacles (x, y, width, height); `contact` the point of
    contact or closest approach, if known.
    """

    time_ns: int
    label: str
    segments: Sequence[tuple[float, float, float, float]]
    boxes: Sequence[tuple[float, float, float, float]]
    contact: tuple[float, float] | None = None
    view: str = "XZ"  # XZ: side view (x right, z up); XY: top view (x right, y up)
    names: Sequence[str] = ()  # the obstacle name of each box
    obstacle: str | None = None  # the obstacle hit (one of names); None: self collision or not known


@dataclass(frozen=True, slots=True)
class MoveKinematics:
    robot: str
    seq: int | None
    connection: int
    times_ns: Sequence[int]
    joints: Sequence[JointSeries]
    clearance: Sequence[float] | None = None  # minimum distance (mm) per time
    margin: float | None = None
    collisions: Sequence[CollisionSnapshot] = ()
    label: str = ""


@dataclass(frozen=True, slots=True)
class Kinematics:
    cell: str
    moves: Sequence[MoveKinematics]
