from __future__ import annotations

from analyzer.commands import not_built


def record() -> None:
    """Record: a transparent TCP proxy that logs every line of both directions to MCAP."""
    not_built("record", 4)
