"""One robot of the cell: joint mapping between API units and pinocchio, forward kinematics and IK.

How this works: the URDF is loaded into a pinocchio ``model`` (metres, radians); joints the API does not
report are locked at zero with ``pin.buildReducedModel``; a ``tcp`` frame (flange x TCP offset) is added
to the model so FK and the frame Jacobian come straight from pinocchio. The API speaks degrees (revolute)
and millimetres (prismatic) in the order of ``joint_names``; ``to_q``/``from_q`` are the only places that
convert. Each RobotModel keeps one ``data`` scratch buffer, so a RobotModel is not thread-safe.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np
import pinocchio as pin

from .spatial import MM_PER_M, matrix_to_xyzrpy, se3_to_matrix_mm, xyzrpy_to_se3


class JointKind(Enum):
    REVOLUTE = "revolute"  # API degrees, one q value in radians
    CONTINUOUS = "continuous"  # API degrees, q is (cos, sin)
    PRISMATIC = "prismatic"  # API millimetres, one q value in metres


@dataclass(frozen=True, eq=False)
class RobotModel:
    """Kinematics of one robot. Arrays are in API units (degrees / millimetres), API joint order."""

    name: str
    urdf: Path
    joint_names: tuple[str, ...]
    kinds: tuple[JointKind, ...]
    q_index: tuple[int, ...]  # index of each API joint in pinocchio's q
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray | None
    targets: Mapping[str, np.ndarray]
    base: np.ndarray  # 4x4, mm: robot base in the cell (world) frame
    tcp_offset: np.ndarray  # 4x4, mm: flange -> TCP
    model: pin.Model
    collision_model: pin.GeometryModel  # the robot's own links only
    tcp_frame_id: int
    disabled_pairs: frozenset[tuple[str, str]] = frozenset()
    data: pin.Data = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "data", self.model.createData())

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    # --- unit conversion -------------------------------------------------------------------------------
    def to_q(self, config_api: Sequence[float] | np.ndarray) -> np.ndarray:
        """API configuration (deg / mm) -> pinocchio q (rad / m)."""
        c = np.asarray(config_api, dtype=float)
        if c.shape != (self.n_joints,):
            raise ValueError(f"{self.name}: {c.size} values, robot has {self.n_joints} joints")
        return self.to_q_many(c[None, :])[:, 0]

    def to_q_many(self, configs_api: np.ndarray) -> np.ndarray:
        """(N, n_joints) API configurations -> (nq, N) pinocchio q, the layout the batch calls take."""
        c = np.asarray(configs_api, dtype=float)
        if c.ndim != 2 or c.shape[1] != self.n_joints:
            raise ValueError(f"{self.name}: configs must be (N, {self.n_joints}), got {c.shape}")
        q = np.zeros((self.model.nq, c.shape[0]))
        for i, (kind, k) in enumerate(zip(self.kinds, self.q_index, strict=True)):
            if kind is JointKind.PRISMATIC:
                q[k] = c[:, i] / MM_PER_M
            elif kind is JointKind.REVOLUTE:
                q[k] = np.deg2rad(c[:, i])
            else:
                a = np.deg2rad(c[:, i])
                q[k], q[k + 1] = np.cos(a), np.sin(a)
        return q

    def from_q(self, q: np.ndarray) -> np.ndarray:
        out = np.empty(self.n_joints)
        for i, (kind, k) in enumerate(zip(self.kinds, self.q_index, strict=True)):
            if kind is JointKind.PRISMATIC:
                out[i] = q[k] * MM_PER_M
            elif kind is JointKind.REVOLUTE:
                out[i] = np.rad2deg(q[k])
            else:
                out[i] = np.rad2deg(np.arctan2(q[k + 1], q[k]))
        return out

    # --- limits ----------------------------------------------------------------------------------------
    def within_limits(self, config: Sequence[float] | np.ndarray, tolerance: float = 0.0) -> list[str]:
        """Names of the joints outside [lower - tolerance, upper + tolerance] (API units)."""
        c = np.asarray(config, dtype=float)
        bad = (c < self.lower - tolerance) | (c > self.upper + tolerance)
        return [n for n, b in zip(self.joint_names, bad, strict=True) if b]

    # --- kinematics ------------------------------------------------------------------------------------
    def tcp_pose(self, config_api: Sequence[float] | np.ndarray) -> np.ndarray:
        """TCP in the robot base frame, 4x4 in mm."""
        return se3_to_matrix_mm(self._tcp_se3(self.to_q(config_api)))

    def tcp_pose_xyzrpy(self, config_api: Sequence[float] | np.ndarray) -> np.ndarray:
        """TCP in the robot base frame as (x, y, z mm, r, p, y deg), R = Rz(y) Ry(p) Rx(r)."""
        return matrix_to_xyzrpy(self.tcp_pose(config_api))

    def _tcp_se3(self, q: np.ndarray) -> pin.SE3:
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self.tcp_frame_id]

    def ik(
        self,
        pose_xyzrpy: Sequence[float] | np.ndarray,
        seed_config: Sequence[float] | np.ndarray,
        *,
        tol_mm: float = 0.01,
        tol_deg: float = 0.01,
        max_iter: int = 500,
    ) -> np.ndarray | None:
        """Damped-least-squares IK for the TCP (base frame pose, mm/deg); a configuration within limits or None.

        Joints are clamped to their limits at every step, so the solver walks along a limit rather than
        returning an out-of-range answer. Converges to the solution nearest the seed in practice.
        """
        target = xyzrpy_to_se3(pose_xyzrpy)
        q = self.to_q(seed_config)
        lo_q, hi_q = self._q_bounds()
        tol_m, tol_rad = tol_mm / MM_PER_M, np.deg2rad(tol_deg)
        damping = 1e-4
        max_step_rad = 0.2
        for _ in range(max_iter):
            current = self._tcp_se3(q)
            err = pin.log6(current.actInv(target)).vector  # in the TCP (LOCAL) frame
            if np.linalg.norm(err[:3]) < tol_m and np.linalg.norm(err[3:]) < tol_rad:
                config = self.from_q(q)
                return config if not self.within_limits(config, 1e-9) else None
            jac = pin.computeFrameJacobian(self.model, self.data, q, self.tcp_frame_id, pin.LOCAL)
            dv = jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(6), err)
            # Far from the goal the linearisation is poor: cap the step so the solver walks instead of jumps.
            norm = float(np.linalg.norm(dv))
            if norm > max_step_rad:
                dv *= max_step_rad / norm
            q = pin.integrate(self.model, q, dv)
            q = np.clip(q, lo_q, hi_q)
        return None

    def _q_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-q-entry clamping bounds; continuous joints (cos, sin) are left free."""
        lo = np.full(self.model.nq, -np.inf)
        hi = np.full(self.model.nq, np.inf)
        for i, (kind, k) in enumerate(zip(self.kinds, self.q_index, strict=True)):
            if kind is JointKind.CONTINUOUS:
                continue
            scale = 1.0 / MM_PER_M if kind is JointKind.PRISMATIC else np.pi / 180.0
            lo[k], hi[k] = self.lower[i] * scale, self.upper[i] * scale
        return lo, hi
