"""Pose conversions at the API boundary: millimetres + degrees outside, metres + radians inside pinocchio.

Rotation convention (architecture.md): r, p, y are fixed-axis X-Y-Z, R = Rz(y) Ry(p) Rx(r). That is exactly
pinocchio's ``pin.rpy.rpyToMatrix`` / ``matrixToRpy``, so we use those rather than re-deriving them. This is the
one implementation of the convention (simulator and replay alike); the API's unit names are in `units.py`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

MM_PER_M = 1000.0


def xyzrpy_to_matrix(pose: Sequence[float] | np.ndarray) -> np.ndarray:
    """(x, y, z mm, r, p, y deg) -> 4x4 homogeneous transform in mm."""
    p = np.asarray(pose, dtype=float)
    if p.shape != (6,):
        raise ValueError(f"pose needs 6 values, got {p.size}")
    t = np.eye(4)
    t[:3, :3] = pin.rpy.rpyToMatrix(np.deg2rad(p[3:]))
    t[:3, 3] = p[:3]
    return t


def matrix_to_xyzrpy(t: np.ndarray) -> np.ndarray:
    """4x4 transform in mm -> (x, y, z mm, r, p, y deg)."""
    rpy = pin.rpy.matrixToRpy(np.asarray(t[:3, :3], dtype=float))
    return np.concatenate([np.asarray(t[:3, 3], dtype=float), np.rad2deg(rpy)])


def matrix_mm_to_se3(t: np.ndarray) -> pin.SE3:
    """4x4 in mm -> pin.SE3 in metres."""
    return pin.SE3(np.array(t[:3, :3], dtype=float), np.array(t[:3, 3], dtype=float) / MM_PER_M)


def se3_to_matrix_mm(m: pin.SE3) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3] = m.rotation
    t[:3, 3] = m.translation * MM_PER_M
    return t


def xyzrpy_to_se3(pose: Sequence[float] | np.ndarray) -> pin.SE3:
    return matrix_mm_to_se3(xyzrpy_to_matrix(pose))
