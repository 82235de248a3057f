"""The API's units (SetUnits: length and angle) and their conversion to the units of everything inside: mm, deg.

The one table of unit names and factors for the simulator and the kinematic replay. The rotation convention of
poses is in `spatial.py`; both describe what a value on the wire means.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

LENGTH_MM: Mapping[str, float] = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4, "ft": 304.8}
ANGLE_DEG: Mapping[str, float] = {"deg": 1.0, "rad": 180.0 / math.pi}


@dataclass(slots=True)
class Units:
    """The units in force on a connection (names as SetUnits takes them, keys of LENGTH_MM and ANGLE_DEG)."""

    length: str = "mm"
    angle: str = "deg"

    @property
    def lf(self) -> float:
        """mm per length unit."""
        return LENGTH_MM[self.length]

    @property
    def af(self) -> float:
        """degrees per angle unit."""
        return ANGLE_DEG[self.angle]

    def pose_in(self, pose: Sequence[float]) -> list[float]:
        """[x, y, z, r, p, y] in these units -> mm, deg."""
        lf, af = self.lf, self.af
        return [pose[0] * lf, pose[1] * lf, pose[2] * lf, pose[3] * af, pose[4] * af, pose[5] * af]

    def pose_out(self, pose: Sequence[float]) -> list[float]:
        """[x, y, z, r, p, y] in mm, deg -> these units."""
        lf, af = self.lf, self.af
        return [pose[0] / lf, pose[1] / lf, pose[2] / lf, pose[3] / af, pose[4] / af, pose[5] / af]

    def joints_in(self, q: Sequence[float], prismatic: Sequence[bool]) -> list[float]:
        """Joint values in these units (length for a prismatic joint, angle otherwise) -> mm, deg."""
        lf, af = self.lf, self.af
        return [v * (lf if p else af) for v, p in zip(q, prismatic, strict=True)]

    def joints_out(self, q: Sequence[float], prismatic: Sequence[bool]) -> list[float]:
        """Joint values in mm, deg -> these units."""
        lf, af = self.lf, self.af
        return [v / (lf if p else af) for v, p in zip(q, prismatic, strict=True)]
