from __future__ import annotations

from analyzer.commands import not_built


def replay() -> None:
    """Re-send a recorded session to a controller and record what it answers."""
    not_built("replay", 8)
