from __future__ import annotations

from analyzer.commands import not_built


def export() -> None:
    """Export a capture as tables, or one direction of one connection as raw bytes."""
    not_built("export", 4)
