"""Sampling of commanded moves: joint-space straight lines and Cartesian straight TCP lines (with IK)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from .robot import RobotModel
from .spatial import matrix_to_xyzrpy


def interpolate_joint(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, max_step_deg: float
) -> np.ndarray:
    """(K, n) samples from a to b inclusive, no joint stepping more than max_step_deg (deg or mm) at a time."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if max_step_deg <= 0:
        raise ValueError("max_step_deg must be > 0")
    steps = max(1, int(np.ceil(np.max(np.abs(b - a), initial=0.0) / max_step_deg)))
    t = np.linspace(0.0, 1.0, steps + 1)[:, None]
    return a + t * (b - a)


def interpolate_linear(
    a: Sequence[float] | np.ndarray, b: Sequence[float] | np.ndarray, robot: RobotModel, max_step_mm: float,
    max_step_deg: float = 2.0,
) -> list[np.ndarray | None]:
    """Configurations along the straight TCP line from FK(a) to FK(b) (orientation slerped), IK per step
    seeded with the previous solution; ``None`` where IK fails (the following steps re-seed from the last
    good one). The first entry is a itself and the last is the IK solution for FK(b).
    """
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if max_step_mm <= 0:
        raise ValueError("max_step_mm must be > 0")
    ta, tb = robot.tcp_pose(a), robot.tcp_pose(b)
    dist = float(np.linalg.norm(tb[:3, 3] - ta[:3, 3]))
    rel = pin.log3(ta[:3, :3].T @ tb[:3, :3])  # rotation vector a -> b, in the a frame
    angle = float(np.rad2deg(np.linalg.norm(rel)))
    steps = max(1, int(np.ceil(max(dist / max_step_mm, angle / max_step_deg))))
    out: list[np.ndarray | None] = [a.copy()]
    seed = a
    for k in range(1, steps + 1):
        s = k / steps
        t = np.eye(4)
        t[:3, :3] = ta[:3, :3] @ pin.exp3(s * rel)
        t[:3, 3] = ta[:3, 3] + s * (tb[:3, 3] - ta[:3, 3])
        sol = robot.ik(matrix_to_xyzrpy(t), seed)
        out.append(sol)
        if sol is not None:
            seed = sol
    return out
