"""The main job as a user runs it: `rapidplan-analyzer demo`, then its report in a real Chromium."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
DELIBERATE = {"RP113", "RP115", "RP306", "RP402"}  # the four mistakes analyzer/demo_script.py makes


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, str]:
    tmp = tmp_path_factory.mktemp("demo")
    proc = subprocess.run(
        [sys.executable, "-m", "analyzer", "demo", "--captures", str(tmp / "captures"), "--reports",
         str(tmp / "reports")], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    capture = Path(re.search(r"^capture: (\S+)", proc.stdout, re.M).group(1))  # type: ignore[union-attr]
    report = Path(re.search(r"^report:\s+(\S+)", proc.stdout, re.M).group(1))  # type: ignore[union-attr]
    return capture, report, proc.stdout


def test_demo_finds_its_deliberate_mistakes(demo_run: tuple[Path, Path, str]) -> None:
    capture, report, out = demo_run
    assert capture.is_file() and report.is_file()
    assert "verdict: FAIL" in out
    for code in DELIBERATE:
        assert code in out, code
    # The capture is an ordinary one: `check --cell` gives the same deliberate findings and exits 1.
    cell = ROOT / "analyzer" / "data" / "cells" / "demo" / "cell.yaml"
    proc = subprocess.run([sys.executable, "-m", "analyzer", "check", str(capture), "--cell", str(cell),
                           "--format", "json"], capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert proc.returncode == 1, proc.stderr
    codes = {f["code"] for f in json.loads(proc.stdout)["findings"]}
    assert codes >= DELIBERATE
    collision = next(f for f in json.loads(proc.stdout)["findings"] if f["code"] == "RP402")
    assert "gripper" in collision["message"] and "fixture" in collision["message"]


@pytest.mark.browser
@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} is not installed (system browser required)")
def test_demo_report_in_chromium(demo_run: tuple[Path, Path, str]) -> None:
    from playwright.sync_api import sync_playwright

    _, report, _ = demo_run
    artifacts = ROOT / "test-artifacts"
    artifacts.mkdir(exist_ok=True)
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1100})
        errors: list[str] = []
        requests: list[str] = []
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.on("request", lambda r: requests.append(r.url) if not r.url.startswith(("file:", "data:")) else None)
        page.goto(report.resolve().as_uri())
        body = page.inner_text("body")
        assert "FAIL" in body
        for code in DELIBERATE:
            assert code in body, code
        page.get_by_text("Kinematics", exact=True).first.click()
        kin = page.locator("#kinematics")
        kin.scroll_into_view_if_needed()
        # The panel opens on the move that clipped the fixture and draws the arm and the obstacle.
        assert "gripper / fixture" in kin.inner_text()
        assert kin.locator("svg").count() > 0
        page.screenshot(path=str(artifacts / "demo-kinematics.png"))
        browser.close()
    assert errors == []
    assert requests == []
