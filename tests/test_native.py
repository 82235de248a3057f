"""The compiled core (analyzer/native.py, built by setup.py into the wheel): an install that has it runs it, all
of it; RAPIDPLAN_PURE=1 runs the pure modules of the same install instead, all of them; a checkout (the
editable dev loop) never holds compiled files that could hide its sources."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import analyzer
from analyzer import native
from analyzer.protocol import parse

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("import analyzer, analyzer.native as n, analyzer.protocol.parse as p, analyzer.checks.checker as c, "
         "analyzer.checks.transport as t; print(n.state, n.is_compiled(p), n.is_compiled(c), n.is_compiled(t))")
PACKAGE = Path(analyzer.__file__).resolve().parent


def _probe(**env: str) -> list[str]:
    """Run PROBE on the analyzer package this test imported (the installed wheel under `make test`)."""
    out = subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, timeout=60,
                         cwd=PACKAGE.parent, env={**os.environ, native.PURE_ENV: "0", **env})
    assert out.returncode == 0, out.stderr
    assert out.stderr == ""
    return out.stdout.split()


def test_this_process_runs_what_select_decided() -> None:
    assert native.state in ("compiled", "pure", "forced-pure")
    assert native.is_compiled(parse) == (native.state == "compiled")
    if os.environ.get(native.PURE_ENV) == "1":
        assert native.state in ("forced-pure", "pure")


installed = pytest.mark.skipif(not native._installed(), reason="this install has no compiled core (make native)")


@installed
def test_an_install_with_the_compiled_core_runs_all_of_it() -> None:
    assert _probe() == ["compiled", "True", "True", "True"]


@installed
def test_pure_env_loads_every_module_from_source() -> None:
    assert _probe(**{native.PURE_ENV: "1"}) == ["forced-pure", "False", "False", "False"]


def test_version_says_which_core_runs() -> None:
    from analyzer.commands import version_line

    line = version_line()
    assert line.startswith(f"rapidplan-analyzer {analyzer.__version__} ")
    assert ("compiled core (mypyc" in line) == (native.state == "compiled"), line


def test_the_checkout_holds_no_compiled_files() -> None:
    # The dev loop imports analyzer/ from the checkout: an extension module there would hide the .py beside it
    # (setup.py never compiles an editable install; `make venv` removes what an older in-place build left).
    leftovers = [p for p in (ROOT / "analyzer").rglob("*") if p.name.endswith((".so", ".pyd"))]
    assert leftovers == [], "compiled files in the checkout (run `make clean venv`)"
