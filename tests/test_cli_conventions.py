"""The CLI behaves like a good Unix tool: --version, shipped docs, NO_COLOR/FORCE_COLOR/TERM=dumb, plain output
and no progress bar when not on a terminal, correct plurals."""

from __future__ import annotations

import io
import os
import subprocess
import sys

import pytest

import analyzer
from analyzer import term
from tests.conftest import ROOT

GOLDEN = ROOT / "captures" / "golden"


def _cli(*args: str, **env: str) -> subprocess.CompletedProcess[str]:
    clean = {k: v for k, v in os.environ.items() if k not in ("NO_COLOR", "FORCE_COLOR", "TERM")}
    return subprocess.run([sys.executable, "-m", "analyzer", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120, env={**clean, **env})


class _Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_version_names_the_tool_the_api_and_the_core() -> None:
    r = _cli("--version")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith(f"rapidplan-analyzer {analyzer.__version__} (RapidPlan API {analyzer.API_VERSION}; ")
    assert "core" in r.stdout


def test_docs_lists_the_topics_and_prints_one() -> None:
    r = _cli("docs")
    assert r.returncode == 0, r.stderr
    assert "capture-format" in r.stdout and "rules" in r.stdout
    r = _cli("docs", "capture-format")
    assert r.returncode == 0
    assert r.stdout == (ROOT / "docs" / "capture-format.md").read_text(encoding="utf-8")
    r = _cli("docs", "no-such-topic")
    assert r.returncode == 2
    assert len(r.stderr.strip().splitlines()) == 1 and "no documentation topic 'no-such-topic'" in r.stderr


def test_help_sends_nobody_to_files_they_do_not_have() -> None:
    for cmd in ("sim", "spec-diff"):
        r = _cli(cmd, "--help")
        assert "docs/" not in r.stdout, cmd


@pytest.mark.parametrize(("env", "tty", "color"), [
    ({}, False, False), ({}, True, True), ({"NO_COLOR": "1"}, True, False), ({"FORCE_COLOR": "1"}, False, True),
    ({"TERM": "dumb"}, True, False), ({"NO_COLOR": ""}, True, True),
])
def test_color_follows_the_environment(monkeypatch: pytest.MonkeyPatch, env: dict[str, str], tty: bool,
                                       color: bool) -> None:
    for k in ("NO_COLOR", "FORCE_COLOR", "TERM"):
        monkeypatch.delenv(k, raising=False)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    stream = _Tty() if tty else io.StringIO()
    assert term.use_color(stream) is color


def test_check_colours_a_pipe_only_when_forced() -> None:
    capture = str(GOLDEN / "client-mistakes.mcap")
    assert "\x1b[" not in _cli("check", capture).stdout
    assert "\x1b[" in _cli("check", capture, FORCE_COLOR="1").stdout
    assert "\x1b[" not in _cli("check", capture, FORCE_COLOR="1", NO_COLOR="1").stdout


def test_plurals() -> None:
    assert term.plural(1, "error") == "1 error"
    assert term.plural(0, "error") == "0 errors"
    assert term.plural(2, "connection") == "2 connections"
    out = _cli("check", str(GOLDEN / "clean.mcap")).stdout
    assert " 1 connections" not in out and " 1 errors" not in out and " 1 warnings" not in out


def test_progress_passes_every_item_through_and_draws_only_on_a_terminal() -> None:
    bar = term.Progress("checking", total=lambda: 5000, delay=0.0, every=100)
    assert bar.enabled is term.is_interactive(sys.stderr)
    bar.enabled = True  # as on a terminal: the bar opens on stderr, and is removed at the end
    assert list(bar.track(range(5000))) == list(range(5000))
    assert bar.count == 5000 and bar.total == 5000
    r = _cli("check", str(GOLDEN / "clean.mcap"), "--format", "json")
    # stderr is a pipe here: no bar, no escape codes; only the plain note that the RP4xx rules need a cell
    assert "\x1b" not in r.stderr and "\r" not in r.stderr
    assert [ln for ln in r.stderr.splitlines() if "kinematic rules did not run" not in ln] == []
