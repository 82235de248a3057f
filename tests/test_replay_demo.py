"""record -> replay -> diff round-trips on the demo session with zero differences, and a fault
profile shows up as a readable diff. Real processes, real sockets, the in-process simulator."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], capture_output=True, text=True, timeout=300,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def demo_capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("demo")
    proc = _run("demo", "--captures", str(tmp), "--reports", str(tmp))
    assert proc.returncode == 0, proc.stderr
    return Path(re.search(r"^capture: (\S+)", proc.stdout, re.M).group(1))  # type: ignore[union-attr]


def test_demo_round_trips_with_zero_differences(demo_capture: Path, tmp_path: Path) -> None:
    proc = _run("replay", str(demo_capture), "--upstream", "sim", "--out", str(tmp_path / "new.mcap"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "no differences" in proc.stdout
    again = _run("diff", str(demo_capture), str(tmp_path / "new.mcap"))
    assert again.returncode == 0 and "no differences" in again.stdout


def test_a_fault_profile_is_a_readable_diff(demo_capture: Path, tmp_path: Path) -> None:
    proc = _run("replay", str(demo_capture), "--upstream", "sim", "--fault", "wrong-id", "--out",
                str(tmp_path / "new.mcap"))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert re.search(r"Response id '2' -> '1002'", proc.stdout), proc.stdout
    assert "by topic:" in proc.stdout
