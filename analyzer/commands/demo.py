from __future__ import annotations

from analyzer.commands import not_built


def demo() -> None:
    """The whole main job on the embedded demo cell: sim, proxy, scripted client, check, report."""
    not_built("demo", 7)
