from __future__ import annotations

from analyzer.commands import not_built


def rules() -> None:
    """List the rule catalog."""
    not_built("rules", 5)


def explain(code: str) -> None:
    """Print one rule with its bad and good example."""
    not_built("explain", 5)
