"""The cell model: robots (pinocchio), obstacles and safety settings from a cell.yaml, and the collision,
clearance and interpolation queries the kinematic replay (RP4xx) is built on. Sans-IO apart from loading
the cell files; see docs/cell-format.md.
"""

from .cell import Cell, SafetySettings, demo_cell_path, load_cell
from .collision import BatchResult, CollisionChecker, ConfigResult, SegmentResult
from .errors import CellError
from .geometry import Obstacle, Shape
from .interpolate import interpolate_joint, interpolate_linear
from .robot import JointKind, RobotModel
from .spatial import matrix_to_xyzrpy, xyzrpy_to_matrix

__all__ = [
    "BatchResult",
    "Cell",
    "CellError",
    "CollisionChecker",
    "ConfigResult",
    "JointKind",
    "Obstacle",
    "RobotModel",
    "SafetySettings",
    "SegmentResult",
    "Shape",
    "demo_cell_path",
    "interpolate_joint",
    "interpolate_linear",
    "load_cell",
    "matrix_to_xyzrpy",
    "xyzrpy_to_matrix",
]
