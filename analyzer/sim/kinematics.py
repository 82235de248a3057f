"""The one seam between the simulator and the cell model: robots, their targets, FK/IK and joint speeds.

`load_robots(cell_path)` returns `SimRobot`s. When `analyzer.cell` loads the cell, FK (GetTCPPose), IK (pose
goals) and joint velocities come from its pinocchio model; otherwise (package missing or failing) the cell.yaml is
read for joint names and targets only and the robot moves in joint space with a constant speed, TCP poses are
unavailable (all zeros) and pose goals fail. Everything here is in API units: mm and degrees, base frame.
"""

from __future__ import annotations

import importlib.resources
import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

log = logging.getLogger("analyzer.sim")

FALLBACK_VELOCITY = 90.0  # deg/s (or mm/s) per joint when the cell model cannot tell


@dataclass(eq=False)
class SimRobot:
    name: str
    joint_names: tuple[str, ...]
    targets: dict[str, list[float]]
    velocity: list[float]
    prismatic: tuple[bool, ...]
    base: np.ndarray = field(default_factory=lambda: np.eye(4))  # robot base in world, mm
    lower: list[float] | None = None
    upper: list[float] | None = None
    model: Any = None  # analyzer.cell.RobotModel when available

    @property
    def has_kinematics(self) -> bool:
        return self.model is not None

    def tcp(self, joints: Sequence[float]) -> list[float]:
        """TCP in the robot base frame, [x, y, z mm, r, p, y deg]; zeros without a cell model."""
        if self.model is None:
            return [0.0] * 6
        return [float(v) for v in self.model.tcp_pose_xyzrpy(list(joints))]

    def ik(self, pose: Sequence[float], seed: Sequence[float]) -> list[float] | None:
        if self.model is None:
            return None
        try:
            sol = self.model.ik(list(pose), list(seed))
        except Exception as exc:
            log.debug("ik failed: %s", exc)
            return None
        return None if sol is None else [float(v) for v in sol]

    def within_limits(self, joints: Sequence[float]) -> bool:
        if self.lower is None or self.upper is None:
            return True
        return all(lo - 1e-6 <= j <= hi + 1e-6 for j, lo, hi in zip(joints, self.lower, self.upper, strict=True))


def xyzrpy_to_matrix(p: Sequence[float]) -> np.ndarray:
    """[x, y, z, r, p, y] (mm, deg; fixed-axis X-Y-Z: R = Rz(y) Ry(p) Rx(r)) -> 4x4."""
    x, y, z = p[0], p[1], p[2]
    r, pi, ya = (math.radians(v) for v in p[3:6])
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(pi), math.sin(pi), math.cos(ya), math.sin(ya)
    m = np.eye(4)
    m[:3, :3] = [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
    m[:3, 3] = [x, y, z]
    return m


def matrix_to_xyzrpy(m: np.ndarray) -> list[float]:
    rot = m[:3, :3]
    sp = -float(rot[2, 0])
    sp = max(-1.0, min(1.0, sp))
    pitch = math.asin(sp)
    if abs(sp) < 1 - 1e-9:
        roll = math.atan2(rot[2, 1], rot[2, 2])
        yaw = math.atan2(rot[1, 0], rot[0, 0])
    else:  # gimbal lock: put everything in yaw
        roll = 0.0
        yaw = math.atan2(-rot[0, 1], rot[1, 1])
    return [float(m[0, 3]), float(m[1, 3]), float(m[2, 3]),
            math.degrees(roll), math.degrees(pitch), math.degrees(yaw)]


def demo_cell_yaml() -> Path:
    """The demo cell shipped as package data (the same file `analyzer.cell.demo_cell_path()` names)."""
    return Path(str(importlib.resources.files("analyzer") / "data" / "cells" / "demo" / "cell.yaml"))


def project_name_for(cell_path: Path) -> str:
    """The project a cell stands for: its directory name for a file called cell.yaml, else the file stem."""
    return cell_path.parent.name if cell_path.stem == "cell" else cell_path.stem


def _from_cell_model(path: Path) -> tuple[dict[str, SimRobot], list[str]]:
    from analyzer.cell import JointKind, load_cell

    cell = load_cell(path)
    robots: dict[str, SimRobot] = {}
    for name, rm in cell.robots.items():
        vel = list(rm.velocity) if rm.velocity is not None else [FALLBACK_VELOCITY] * rm.n_joints
        robots[name] = SimRobot(
            name,
            tuple(rm.joint_names),
            {t: [float(v) for v in q] for t, q in rm.targets.items()},
            [float(v) if v > 0 else FALLBACK_VELOCITY for v in vel],
            tuple(k is JointKind.PRISMATIC for k in rm.kinds),
            np.asarray(rm.base, dtype=float),
            [float(v) for v in rm.lower],
            [float(v) for v in rm.upper],
            rm,
        )
    models = [o.name for o in cell.obstacles]
    return robots, models


def load_robots(path: Path) -> tuple[dict[str, SimRobot], list[str]]:
    """Robots and model names of a cell, through the one cell loader (analyzer.cell). A bad cell raises
    CellError, whose message names the file and key: the simulator must not run a cell it misread."""
    return _from_cell_model(path)
