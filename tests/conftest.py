from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import pytest

from analyzer.protocol.loader import load_spec
from analyzer.protocol.spec import ApiSpec

if TYPE_CHECKING:
    from analyzer.cell import Cell

ROOT = Path(__file__).resolve().parents[1]
SHARED_SPEC = ROOT.parent / "shared" / "spec"


@pytest.fixture(scope="session")
def spec() -> ApiSpec:
    return load_spec()


@pytest.fixture(scope="module")
def cell() -> Cell:
    """The shipped demo cell (pinocchio model, obstacles); imported here, not above: most tests need no cell."""
    from analyzer.cell import load_cell

    return load_cell()
