"""The cell model: robots (pinocchio), obstacles and safety settings from a cell.yaml, and the collision,
clearance and interpolation queries the kinematic replay (RP4xx) is built on. Sans-IO apart from loading
the cell files; see docs/cell-format.md.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .cell import Cell, SafetySettings, demo_cell_path, load_cell
    from .collision import BatchResult, CollisionChecker, ConfigResult, SegmentResult
    from .errors import CellError
    from .geometry import Obstacle, Shape
    from .interpolate import interpolate_joint, interpolate_linear
    from .robot import JointKind, RobotModel
    from .spatial import matrix_to_xyzrpy, xyzrpy_to_matrix

# Loaded on first use (PEP 562): pinocchio and coal take most of a second to import, and a module of this
# package that needs neither (bundle.py: a capture's attached cell files) must not pay for them.
_WHERE = {
    "Cell": "cell", "SafetySettings": "cell", "demo_cell_path": "cell", "load_cell": "cell",
    "BatchResult": "collision", "CollisionChecker": "collision", "ConfigResult": "collision",
    "SegmentResult": "collision", "CellError": "errors", "Obstacle": "geometry", "Shape": "geometry",
    "interpolate_joint": "interpolate", "interpolate_linear": "interpolate", "JointKind": "robot",
    "RobotModel": "robot", "matrix_to_xyzrpy": "spatial", "xyzrpy_to_matrix": "spatial",
}


def __getattr__(name: str) -> Any:
    module = _WHERE.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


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
