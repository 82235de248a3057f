"""Units on the wire as the replay reads them: SetUnits' names and aliases, joint values and poses to mm / deg as
arrays (the factors are cell/units.py's), and RP409's heuristics (magnitudes that suggest metres sent as
millimetres, radians as degrees, or the reverse).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from analyzer.cell import JointKind, RobotModel
from analyzer.cell.units import ANGLE_DEG, LENGTH_MM, Units
from analyzer.motion.model import fmt

_LENGTH_ALIASES = {"0": "m", "1": "cm", "2": "mm", "3": "ft", "4": "in", "meter": "m", "meters": "m",
                   "centimeter": "cm", "millimeter": "mm", "foot": "ft", "inch": "in"}
_ANGLE_ALIASES = {"0": "rad", "1": "deg", "degree": "deg", "degrees": "deg", "degs": "deg", "radian": "rad",
                  "radians": "rad", "rads": "rad", "\xb0": "deg"}
METRE_LOOKING_MM = 5.0  # |x|, |y|, |z| all below this while units say mm (and the robot reaches much further)


def parse_units(length: str, angle: str) -> Units | None:
    """SetUnits' values as written (names, numeric codes, aliases); None when either is not a unit we know."""
    length, angle = length.strip().lower(), angle.strip().lower()
    length = _LENGTH_ALIASES.get(length, length)
    angle = _ANGLE_ALIASES.get(angle, angle)
    if length in LENGTH_MM and angle in ANGLE_DEG:
        return Units(length, angle)
    return None


def joints_in(model: RobotModel, values: Sequence[float], u: Units) -> np.ndarray:
    """Joint values in `u` as mm (prismatic) / deg (revolute)."""
    f = np.array([u.lf if k is JointKind.PRISMATIC else u.af for k in model.kinds])
    return np.asarray(values, dtype=float) * f


def pose_in(pose: Sequence[float], u: Units) -> np.ndarray:
    """x, y, z, r, p, y in `u` as mm / deg."""
    p = np.asarray(pose, dtype=float).copy()
    p[:3] *= u.lf
    p[3:] *= u.af
    return p


def looks_like_radians(vals: Sequence[float]) -> bool:
    """All |v| <= 2 pi and at least one a non-zero multiple of pi/2 to 3 decimals (1.571, 3.142, 4.712)."""
    if not vals or max(vals) > 2 * math.pi + 0.01:
        return False
    for v in vals:
        k = round(v / (math.pi / 2))
        if k != 0 and abs(v - k * math.pi / 2) < 0.002 and abs(v - round(v)) > 0.01:
            return True
    return False


def suspicious_pose(pose: Sequence[float], u: Units, reach_mm: float, robot: str) -> str | None:
    """What looks wrong with a pose's magnitudes under units `u` (the robot reaching `reach_mm`), or None."""
    xyz = [abs(v) for v in pose[:3]]
    rpy = [abs(v) for v in pose[3:6]]
    if u.length == "mm" and 0 < max(xyz) < METRE_LOOKING_MM and reach_mm > 20 * METRE_LOOKING_MM:
        return (f"pose position {fmt(pose[:3])} is within {METRE_LOOKING_MM:g} of the origin while units say mm"
                f" and {robot or 'the robot'} reaches about {reach_mm:.0f} mm: metres sent as millimetres?")
    if u.length != "mm" and max(xyz) * u.lf > 10 * reach_mm:
        return (f"pose position {fmt(pose[:3])} {u.length} is {max(xyz) * u.lf / 1000:.0f} m from the base, the"
                f" robot reaches {reach_mm:.0f} mm: millimetres sent as {u.length}?")
    if u.angle == "deg" and looks_like_radians(rpy):
        return f"pose angles {fmt(pose[3:6])} look like radians (multiples of pi/2) while units say deg"
    if u.angle == "rad" and max(rpy, default=0.0) > 2 * math.pi + 0.01:
        return f"pose angles {fmt(pose[3:6])} exceed 2 pi while units say rad: degrees sent as radians?"
    return None


def suspicious_config(vals: Sequence[float], kinds: Sequence[JointKind], u: Units) -> str | None:
    """What looks wrong with a joint configuration's angles under units `u`, or None."""
    rev = [abs(v) for v, k in zip(vals, kinds, strict=True) if k is not JointKind.PRISMATIC]
    if u.angle == "deg" and looks_like_radians(rev):
        return f"config {fmt(vals)} looks like radians (multiples of pi/2) while units say deg"
    if u.angle == "rad" and max(rev, default=0.0) > 2 * math.pi + 0.01:
        return f"config {fmt(vals)} exceeds 2 pi while units say rad: degrees sent as radians?"
    return None
