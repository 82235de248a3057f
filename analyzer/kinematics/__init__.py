"""Kinematic and collision replay of captured moves against a cell model (rules RP401-RP410).

`KinematicReplay(cell, spec)` is sans-IO: feed it requests and replies in capture order, read `findings`.
The checker wires it in through analyzer/checks/kinematics.py when a cell is given; see docs/kinematics.md.
"""

from .replay import KinematicReplay, KinFinding

__all__ = ["KinFinding", "KinematicReplay"]
