"""rules/, docs/ and the demo cell work from an installed wheel, not only from a checkout; without a C compiler
the build falls back to the pure-Python package and says so."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

from tests.conftest import ROOT

PROBE = """
import analyzer, sys
from pathlib import Path
from analyzer.protocol.loader import default_rules_dir
from analyzer.protocol.loader import load_spec
from analyzer.cell import demo_cell_path, load_cell
assert Path(analyzer.__file__).is_relative_to(Path(sys.argv[1])), analyzer.__file__
spec = load_spec()
assert default_rules_dir().is_relative_to(Path(sys.argv[1])), default_rules_dir()
assert spec.command("Move") is not None and spec.catalog.get("RP113") is not None
cell = load_cell()
assert demo_cell_path().is_relative_to(Path(sys.argv[1])) and "robot1" in cell.robots
print("ok", len(spec.commands))
"""


def test_wheel_ships_rules_and_demo_cell(tmp_path: Path) -> None:
    # No C compiler (CC names none): the pure-Python wheel, in seconds; `make test` tests the compiled one.
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-v", "-w", str(tmp_path / "dist"),
                            str(ROOT)], capture_output=True, text=True, timeout=600,
                           env={**os.environ, "CC": str(tmp_path / "no-such-cc"), "RAPIDPLAN_USE_MYPYC": ""})
    assert build.returncode == 0, build.stderr
    assert "cannot compile the core here (no C compiler" in build.stdout + build.stderr
    (wheel,) = (tmp_path / "dist").glob("*.whl")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        z.extractall(site)
    for name in ("analyzer/_rules/rapidplan-2.4.yaml", "analyzer/_rules/catalog.yaml", "analyzer/_docs/rules.md",
                 "analyzer/data/cells/demo/cell.yaml", "analyzer/report/templates/report.js",
                 "analyzer/foxglove/layout.json"):
        assert name in names, name
    assert not [n for n in names if n.endswith((".so", ".pyd"))]
    assert (site / "analyzer/_rules/rapidplan-2.4.yaml").read_bytes() == (ROOT / "rules/rapidplan-2.4.yaml").read_bytes()
    # Run from outside the checkout with the unpacked wheel first on the path.
    run = subprocess.run([sys.executable, "-c", PROBE, str(site)], capture_output=True, text=True, timeout=120,
                         cwd=tmp_path, env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"})
    assert run.returncode == 0, run.stderr
    assert run.stdout.startswith("ok")
    docs = subprocess.run([sys.executable, "-m", "analyzer", "docs", "rules"], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path, env={"PYTHONPATH": str(site), "PATH": "/usr/bin:/bin"})
    assert docs.returncode == 0, docs.stderr
    assert docs.stdout == (ROOT / "docs/rules.md").read_text(encoding="utf-8")
