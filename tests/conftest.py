from __future__ import annotations

from pathlib import Path

import pytest

from analyzer.protocol.spec import ApiSpec, load_spec

ROOT = Path(__file__).resolve().parents[1]
SHARED_SPEC = ROOT.parent / "shared" / "spec"


@pytest.fixture(scope="session")
def spec() -> ApiSpec:
    return load_spec()
