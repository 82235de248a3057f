"""The compiled core (analyzer/native.py): it loads only when complete and newer than its sources, and the
pure-Python modules stand in otherwise, all of them at once, saying so."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from analyzer import native
from analyzer.protocol import parse

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("import analyzer.native as n, analyzer.protocol.parse as p, analyzer.checks.checker as c; "
         "print(n.state, n.is_compiled(p), n.is_compiled(c))")


def _probe(**env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", PROBE], capture_output=True, text=True, cwd=ROOT, timeout=60,
                          env={**os.environ, **env})


def test_this_process_runs_what_select_decided() -> None:
    assert native.state in ("compiled", "pure", "forced-pure", "stale")
    assert native.is_compiled(parse) == (native.state == "compiled")
    if os.environ.get(native.PURE_ENV) == "1":
        assert native.state in ("forced-pure", "pure")


built = pytest.mark.skipif(native.shared_library() is None, reason="no compiled core here (make native)")


@built
def test_pure_env_loads_every_module_from_source() -> None:
    out = _probe(**{native.PURE_ENV: "1"})
    assert out.stdout.split() == ["forced-pure", "False", "False"], out.stderr
    assert out.stderr == ""


@built
def test_an_edit_after_the_build_runs_the_pure_modules_and_says_so() -> None:
    if native.stale_modules():
        pytest.skip("the compiled core is already out of date here")
    src = native.source_path("analyzer.checks.modes")
    st = src.stat()
    try:
        os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns + 3_600_000_000_000))  # "edited" an hour later
        out = _probe(**{native.PURE_ENV: "0"})
        # all or none: parse.py did not change, but it calls the compiled modes/checker directly when compiled
        assert out.stdout.split() == ["stale", "False", "False"], out.stderr
        assert "compiled core is out of date (modes.py changed" in out.stderr
    finally:
        os.utime(src, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert native.stale_modules() == []
    assert _probe(**{native.PURE_ENV: "0"}).stdout.split() == ["compiled", "True", "True"]
