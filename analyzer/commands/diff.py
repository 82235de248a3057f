from __future__ import annotations

from analyzer.commands import not_built


def diff() -> None:
    """Diff two captures request by request."""
    not_built("diff", 8)
