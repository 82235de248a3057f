"""The report's "Replay diff" section: data embedded in the page, old -> new line mapping, the CLI options, and the
section in a real headless Chromium (a wrong-id replay against the in-process simulator)."""

from __future__ import annotations

import asyncio
import json
import os
import re
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.cli import app
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.driver import ReplayResult, connection_order, event_loop_factory, replay_to
from analyzer.replay.plan import Timing, WaitPolicy, plan_replay
from analyzer.replay.source import load_capture
from analyzer.report import build_report_data, render_report
from analyzer.report.diffsection import compare_captures
from analyzer.sim.faults import Fault
from tests.harness import SPEEDUP, record_session, run_async
from tests.test_report_browser import assert_every_tab_has_its_panel

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"
FAST = WaitPolicy(factor=4.0, min_s=0.3, max_s=5.0)
HOSTILE = '</script><img src=x onerror=alert("diff")><b>bold</b>'


def _replay(spec: ApiSpec, capture: Path, out: Path, faults: Sequence[Fault] = (),
            connections: Sequence[int] | None = None) -> ReplayResult:
    plan = plan_replay(load_capture(str(capture), spec).conversation, str(capture), connections, Timing.LOCKSTEP,
                       1.0, FAST)
    order = connection_order(plan)

    def open_writer(upstream: str) -> CaptureWriter:
        return CaptureWriter(out, metadata_for("replay", upstream, replay_of=str(capture),
                                               replay_connections=",".join(map(str, order))))

    with asyncio.Runner(loop_factory=event_loop_factory(plan)) as runner:
        return runner.run(asyncio.wait_for(
            replay_to(plan, None, open_writer, spec, sim_faults=faults, sim_speedup=SPEEDUP), 30))


@pytest.fixture(scope="module")
def captures(tmp_path_factory: pytest.TempPathFactory, spec: ApiSpec) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("rdiff")
    orig = run_async(record_session(d / "orig.mcap", spec, odd=True), 20.0)
    _replay(spec, orig, d / "wrong.mcap", [Fault.WRONG_ID])
    _replay(spec, orig, d / "same.mcap")
    return {"orig": orig, "wrong": d / "wrong.mcap", "same": d / "same.mcap"}


def _payload(page: str) -> dict[str, Any]:
    m = re.search(r'<script type="application/json" id="rp-data">(.*?)</script>', page, re.S)
    assert m
    return json.loads(m.group(1))


def _report(captures: dict[str, Path], new: str, out: Path, extra: Sequence[dict[str, Any]] = ()) -> tuple[Path, Any]:
    data = build_report_data(str(captures[new]))
    data.diff = compare_captures(str(captures["orig"]), str(captures[new]))
    data.diff["differences"].extend(extra)
    return out, render_report(data, out)


# -- data ---------------------------------------------------------------------------------------------------------


def test_the_diff_section_data_is_embedded_with_links_to_new_request_rows(captures: dict[str, Path],
                                                                          tmp_path: Path) -> None:
    _, page = _report(captures, "wrong", tmp_path / "r.html")
    D = _payload(page)
    diff = D["diff"]
    assert diff["summary"]["differences"] > 0 and set(diff["summary"]["by_kind"]) == {"id"}
    assert diff["old"] == str(captures["orig"]) and diff["new"] == str(captures["wrong"])
    lines = D["lines"]
    for d in diff["differences"]:
        assert d["kind"] == "id" and d["row"] >= 0, d
        r = d["row"]
        # the row is a client line of the new capture: the same request (same connection, same line, same id)
        assert lines["d"][r] == 0 and lines["c"][r] == d["new_connection"] and lines["i"][r] == d["new_line"]
        assert d["old_line"] == d["line"]
        assert f"id: {d['id']}" in lines["x"][r]
    first = {(d["connection"], d["line"], d["reply"]): (d["old"], d["new"]) for d in diff["differences"]}
    assert first[(1, 1, "response")] == ("1", "1001")


def test_new_lines_follow_the_connection_map_of_a_partial_replay(spec: ApiSpec, captures: dict[str, Path],
                                                                 tmp_path: Path) -> None:
    # replaying only original connection 3 makes it new connection 1: links must go to #1, not #3
    orig = captures["orig"]
    new = tmp_path / "c3.mcap"
    _replay(spec, orig, new, [Fault.WRONG_ID], [3])
    sec = compare_captures(str(orig), str(new))
    diffs = [d for d in sec["differences"] if d["kind"] == "id"]
    assert diffs and all(d["connection"] == 3 and d["new_connection"] == 1 and d["new_line"] == d["line"]
                         for d in diffs)


def test_no_diff_means_no_section_and_strings_are_escaped(captures: dict[str, Path], tmp_path: Path) -> None:
    data = build_report_data(str(captures["same"]))
    assert _payload(render_report(data))["diff"] is None
    hostile = {"kind": "id", "connection": 1, "new_connection": 1, "line": 1, "old_line": 1, "new_line": 1,
               "topic": HOSTILE, "id": HOSTILE, "reply": "response", "key": "id", "old": HOSTILE, "new": "<!--",
               "message": HOSTILE}
    _, page = _report(captures, "same", tmp_path / "h.html", [hostile])
    assert "<img" not in page and "<!--" not in page.split('id="rp-data">', 1)[1].split("</script>", 1)[0]
    D = _payload(page)
    assert D["diff"]["summary"]["differences"] == 0 and D["diff"]["differences"][-1]["message"] == HOSTILE


def test_cli_report_baseline_and_diff_html(captures: dict[str, Path], tmp_path: Path) -> None:
    out = tmp_path / "b.html"
    r = CliRunner().invoke(app, ["report", str(captures["wrong"]), "--baseline", str(captures["orig"]), "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert "replay diff:" in r.output and re.search(r"\d+ differences?\b", r.output)
    assert _payload(out.read_text())["diff"]["summary"]["by_kind"].keys() == {"id"}
    html = tmp_path / "d.html"
    r = CliRunner().invoke(app, ["diff", str(captures["orig"]), str(captures["same"]), "--html", str(html)])
    assert r.exit_code == 0, r.output
    assert "no differences" in r.output
    D = _payload(html.read_text())
    assert D["diff"]["summary"]["differences"] == 0 and D["capture"] == "same.mcap"
    r = CliRunner().invoke(app, ["report", str(captures["wrong"]), "--baseline", str(tmp_path / "nope.mcap"),
                                 "-o", str(tmp_path / "x.html")])
    assert r.exit_code == 2 and "--baseline" in r.output and "Traceback" not in r.output


# -- browser ------------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    if not os.path.exists(CHROMIUM):
        pytest.skip(f"{CHROMIUM} is not installed")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


def _open(browser: Any, path: Path) -> tuple[Any, Any, dict[str, list[str]]]:
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = ctx.new_page()
    seen: dict[str, list[str]] = {"errors": [], "dialogs": [], "requests": []}
    url = path.resolve().as_uri()
    page.on("console", lambda m: m.type == "error" and seen["errors"].append(m.text))
    page.on("pageerror", lambda e: seen["errors"].append(str(e)))
    page.on("dialog", lambda d: (seen["dialogs"].append(d.message), d.dismiss()))
    page.on("request", lambda r: r.url != url and seen["requests"].append(r.url))
    page.goto(url)
    page.wait_for_selector("#replay-diff")
    page.wait_for_function("document.querySelectorAll('#conv-view .cv-row').length > 0")
    return ctx, page, seen


@pytest.mark.browser
@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} is not installed")
def test_wrong_id_diff_in_browser(browser: Any, captures: dict[str, Path], tmp_path: Path) -> None:
    hostile = {"kind": "data-value", "connection": 1, "new_connection": 1, "line": 2, "old_line": 2, "new_line": 2,
               "topic": HOSTILE, "id": HOSTILE, "reply": "response", "key": HOSTILE, "old": HOSTILE, "new": "<!--",
               "message": HOSTILE}
    out, _ = _report(captures, "wrong", tmp_path / "w.html", [hostile])
    ctx, page, seen = _open(browser, out)
    try:
        assert page.inner_text("#diff-verdict") == "DIFFERENT"
        assert "id" in page.inner_text("#diff-by-kind")
        assert page.locator("#diff-by-topic td", has_text="Move").count() >= 1
        items = page.locator("#diff-list .df-item[data-kind=id]")
        assert items.count() >= 5
        first = items.first
        assert first.locator(".df-old").inner_text() == "1" and first.locator(".df-new").inner_text() == "1001"
        assert "Response id '1' -> '1001'" in first.inner_text()
        row = first.get_attribute("data-row")
        assert row is not None and int(row) >= 0
        first.locator("button.goto").click()
        target = page.locator(f'#conv-view .cv-row[data-row="{row}"]')
        target.wait_for()
        assert "hl" in (target.get_attribute("class") or "")
        assert "id: 1" in target.inner_text() and "GetMode" in target.inner_text()
        assert "client line 1 of connection #1" in page.inner_text("#conv-detail")
        # a later one (line 5 of #1: a Move's DelayedResponse) links to that line
        item = page.locator("#diff-list .df-item", has_text="DelayedResponse id '5' -> '1005'").first
        item.locator("button.goto").click()
        assert "client line 5 of connection #1" in page.inner_text("#conv-detail")
        # the kind filter
        page.select_option("#diff-kind", "data-value")
        assert page.locator("#diff-list .df-item").count() == 1
        # hostile strings are text
        assert seen["dialogs"] == []
        assert page.evaluate("document.querySelectorAll('img, iframe, object, embed').length") == 0
        assert page.evaluate("[...document.querySelectorAll('b')].filter(b => b.textContent === 'bold').length") == 0
        assert page.evaluate("document.querySelectorAll('script').length") == 3
        txt = page.inner_text("#replay-diff")
        assert HOSTILE in txt and "<!--" in txt
        ARTIFACTS.mkdir(exist_ok=True)
        page.locator("#replay-diff").screenshot(path=str(ARTIFACTS / "report-diff.png"))
        assert seen["errors"] == [] and seen["requests"] == []
    finally:
        ctx.close()


@pytest.mark.browser
@pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} is not installed")
def test_a_diff_without_differences_says_so(browser: Any, captures: dict[str, Path], tmp_path: Path) -> None:
    out, _ = _report(captures, "same", tmp_path / "s.html")
    ctx, page, seen = _open(browser, out)
    try:
        assert page.inner_text("#diff-verdict") == "SAME"
        assert page.inner_text("#diff-summary").startswith("No differences")
        assert page.locator("#diff-list").count() == 0
        assert page.locator("nav.tabs a[href='#replay-diff']").count() == 1
        assert_every_tab_has_its_panel(page)
        assert seen["errors"] == [] and seen["requests"] == []
    finally:
        ctx.close()
