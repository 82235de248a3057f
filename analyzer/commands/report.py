from __future__ import annotations

from analyzer.commands import not_built


def report() -> None:
    """Write a self-contained HTML report of a capture."""
    not_built("report", 7)
