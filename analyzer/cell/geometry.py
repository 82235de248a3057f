"""Obstacle shapes and their coal geometry. Sizes in millimetres; coal works in metres."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path

import coal
import numpy as np

from .spatial import MM_PER_M


class Shape(Enum):
    BOX = "box"  # size: (x, y, z) edge lengths, centred on the pose
    CYLINDER = "cylinder"  # size: (radius, length), axis = pose z, centred on the pose
    SPHERE = "sphere"  # size: (radius,)
    MESH = "mesh"  # mesh file (STL/OBJ/DAE, read by coal/assimp), vertices scaled by `scale` to mm


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A static obstacle of the cell (or a scene box added at run time); pose in the cell (world) frame."""

    name: str
    shape: Shape
    size_mm: tuple[float, ...]
    pose: np.ndarray  # 4x4, mm
    mesh: Path | None = None
    scale: float = 1.0  # mesh units -> mm

    def make_geometry(self) -> coal.CollisionGeometry:
        s = [v / MM_PER_M for v in self.size_mm]
        if self.shape is Shape.BOX:
            return coal.Box(*s)
        if self.shape is Shape.CYLINDER:
            return coal.Cylinder(s[0], s[1])
        if self.shape is Shape.SPHERE:
            return coal.Sphere(s[0])
        assert self.mesh is not None
        scale = self.scale / MM_PER_M
        return coal.MeshLoader().load(str(self.mesh), np.array([scale, scale, scale]))
