from __future__ import annotations

from analyzer.commands import not_built


def sim() -> None:
    """Run the RapidPlan 2.4 controller simulator."""
    not_built("sim", 3)
