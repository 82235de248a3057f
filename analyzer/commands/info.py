from __future__ import annotations

from analyzer.commands import not_built


def info() -> None:
    """Summarise a capture: duration, connections, lines, topics."""
    not_built("info", 4)
