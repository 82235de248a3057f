"""The recorded motion replayed against a cell model: kinematics and collisions (the facts behind RP401-RP410).

`KinematicReplay(cell, spec)` is sans-IO: feed it requests and replies in capture order, read `findings`.
The RP4xx rule units (analyzer/checks/cellmodel.py) feed it when a cell is given; see docs/kinematics.md.
It knows the protocol and the cell model, never the rules or the report.

- replay.py: the replay itself (requests and replies in, per-robot state, observations, the move lifecycle)
- goals.py: a move's goals as configurations (targets, frames, poses through IK)
- paths.py: a move's path against the cell (collisions, clearance, linear reach, TCP speed)
- units.py: units on the wire and RP409's magnitude heuristics
- model.py: the state types and findings; trace.py: per-move samples for viewers
"""

from .model import KinFinding
from .replay import KinematicReplay
from .trace import MoveTrace

__all__ = ["KinFinding", "KinematicReplay", "MoveTrace"]
