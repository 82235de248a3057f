from __future__ import annotations

from analyzer.commands import not_built


def check() -> None:
    """Check a capture against the rule catalog."""
    not_built("check", 5)


def spec_diff() -> None:
    """Report what the controller did where rules/ says assumed or inferred."""
    not_built("spec-diff", 5)
