"""The simulator's robots, read from a cell through the one cell loader: targets, limits, FK/IK, joint speeds.

`load_robots(cell_path)` returns `SimRobot`s. FK (GetTCPPose), IK (pose goals) and joint velocities come from the
cell's pinocchio model (`analyzer.cell`); a joint without a velocity moves at FALLBACK_VELOCITY. Everything here
is in mm and degrees, in the robot's base frame.
"""

from __future__ import annotations

import logging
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
