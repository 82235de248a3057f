"""The compiled core (analyzer/native.py): it loads only when its manifest matches every source, and the
pure-Python modules stand in otherwise, all of them at once, saying so. The staleness tests work on a copy of
the package, never on the checkout's own files."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from analyzer import native
from analyzer.protocol import parse

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("import analyzer, analyzer.native as n, analyzer.protocol.parse as p, analyzer.checks.checker as c, "
         "analyzer.checks.transport as t; print(n.state, n.is_compiled(p), n.is_compiled(c), n.is_compiled(t), "
         "analyzer.__file__)")


def _probe(root: Path, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=root, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(root), native.PURE_ENV: "0", **env})


def test_this_process_runs_what_select_decided() -> None:
    assert native.state in ("compiled", "pure", "forced-pure", "stale")
    assert native.is_compiled(parse) == (native.state == "compiled")
    if os.environ.get(native.PURE_ENV) == "1":
        assert native.state in ("forced-pure", "pure")


built = pytest.mark.skipif(native.stale_modules() != [], reason="no up-to-date compiled core here (make native)")


@pytest.fixture
def copy(tmp_path: Path) -> Path:
    """The package (with its compiled files and manifest) and rules/, copied: the checkout is never touched."""
    shutil.copytree(ROOT / "analyzer", tmp_path / "analyzer", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(ROOT / "rules", tmp_path / "rules")
    out = _probe(tmp_path)
    assert out.stdout.split()[:4] == ["compiled", "True", "True", "True"], out.stderr
    assert out.stdout.split()[4].startswith(str(tmp_path)), "the probe imported the checkout, not the copy"
    return tmp_path


@built
def test_pure_env_loads_every_module_from_source(copy: Path) -> None:
    out = _probe(copy, **{native.PURE_ENV: "1"})
    assert out.stdout.split()[:4] == ["forced-pure", "False", "False", "False"], out.stderr
    assert out.stderr == ""


@built
def test_an_edited_source_runs_the_pure_modules_all_of_them_and_says_so(copy: Path) -> None:
    src = copy / "analyzer" / "checks" / "modes.py"
    st = src.stat()
    src.write_text(src.read_text() + "\n# edited after the build\n")
    os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns))  # even with its old mtime (a copy that kept times)
    out = _probe(copy)
    # all or none: parse.py did not change, but compiled it would call the compiled rule units directly
    assert out.stdout.split()[:4] == ["stale", "False", "False", "False"], out.stderr
    assert "compiled core is out of date (modes.py changed" in out.stderr


@built
def test_a_deleted_source_is_not_replaced_by_its_leftover_compiled_file(copy: Path) -> None:
    (copy / "analyzer" / "checks" / "transport.py").unlink()
    out = _probe(copy)
    assert out.returncode != 0
    assert "No module named 'analyzer.checks.transport'" in out.stderr
    assert "compiled core is out of date" in out.stderr


@built
def test_an_incomplete_build_is_not_used(copy: Path) -> None:
    (copy / "analyzer" / "_native.json").unlink()  # what an interrupted or failed build leaves
    out = _probe(copy)
    assert out.stdout.split()[:4] == ["stale", "False", "False", "False"], out.stderr
