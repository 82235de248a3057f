"""The HTML report in a real headless Chromium (/usr/bin/chromium): verdict, filters, links, no network, XSS."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

from analyzer.report import build_report_data, render_report
from analyzer.report.sample import SESSION, XSS, XSS_ATTR, XSS_SESSION, big_script, write_script, xss_findings

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
ARTIFACTS = Path(__file__).resolve().parents[1] / "test-artifacts"

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not os.path.exists(CHROMIUM), reason=f"{CHROMIUM} is not installed (system browser required)"),
]


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        yield b
        b.close()


class Page:
    """A page that records console errors, page errors, dialogs and every request other than the file itself."""

    def __init__(self, browser: object, path: Path) -> None:
        self.ctx = browser.new_context(viewport={"width": 1400, "height": 1000})  # type: ignore[attr-defined]
        self.page = self.ctx.new_page()
        self.errors: list[str] = []
        self.dialogs: list[str] = []
        self.requests: list[str] = []
        url = path.resolve().as_uri()
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("dialog", lambda d: (self.dialogs.append(d.message), d.dismiss()))
        self.page.on("request", lambda r: r.url != url and self.requests.append(r.url))
        self.page.goto(url)
        self.page.wait_for_selector("#verdict-badge")
        self.page.wait_for_function("document.querySelectorAll('#conv-view .cv-row').length > 0")

    def close(self) -> None:
        self.ctx.close()


def assert_every_tab_has_its_panel(page: object) -> None:
    """Each link of the tab bar leads to a panel the script drew (no placeholder left)."""
    tabs = page.eval_on_selector_all("nav.tabs a", "els => els.map(a => a.getAttribute('href'))")  # type: ignore[attr-defined]
    assert tabs and tabs[:2] == ["#findings", "#latency"]
    for href in tabs:
        assert page.locator(f"main > section.panel{href}").count() == 1, href  # type: ignore[attr-defined]
        assert page.locator(f"{href} .needs-js").count() == 0, href  # type: ignore[attr-defined]


def _render(tmp_path: Path, name: str, script: list, extra: list | None = None, **kw: object) -> Path:
    cap = write_script(tmp_path / f"{name}.mcap", script, **kw)  # type: ignore[arg-type]
    data = build_report_data(str(cap))
    if extra:
        data = build_report_data(str(cap), [*data.findings, *extra])
    out = tmp_path / f"{name}.html"
    render_report(data, out)
    return out


def test_report_in_browser(browser: object, tmp_path: Path) -> None:
    pg = Page(browser, _render(tmp_path, "session", SESSION))
    page = pg.page
    try:
        assert page.inner_text("#verdict-badge") == "FAIL"
        assert "error" in page.inner_text("#counts")
        all_cards = page.locator(".finding").count()
        assert all_cards >= 4
        page.click("#sev-filter button[data-sev=warning]")
        sevs = page.eval_on_selector_all(".finding:not([hidden])", "els => els.map(e => e.dataset.sev)")
        assert sevs and set(sevs) == {"warning"} and len(sevs) < all_cards
        page.click("#sev-filter button[data-sev=error]")
        card = page.locator(".finding[data-code=RP113]").first
        row = card.get_attribute("data-row")
        card.locator("button.goto").click()
        target = page.locator(f'#conv-view .cv-row[data-row="{row}"]')
        target.wait_for()
        assert "hl" in (target.get_attribute("class") or "")
        assert "collision_check: maybe" in target.inner_text()
        box = target.bounding_box()
        assert box is not None and box["y"] >= 0 and box["y"] + box["height"] <= 1000, box
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "report-session-jump.png"))
        page.evaluate("window.scrollTo(0, 0)")
        page.screenshot(path=str(ARTIFACTS / "report-session.png"), full_page=True)
        # the timeline draws bars and markers, and zooms
        assert page.locator("#timeline-svg .tl-move").count() >= 3
        assert page.locator("#timeline-svg .tl-finding").count() >= 3
        page.click("text=Zoom in")
        assert page.locator("#timeline-svg").count() == 1
        assert "no cell model given (use --cell)" in page.inner_text("#kinematics")
        assert_every_tab_has_its_panel(page)
        assert pg.errors == [] and pg.requests == [] and pg.dialogs == []
    finally:
        pg.close()


def test_xss_capture_renders_inert(browser: object, tmp_path: Path) -> None:
    out = _render(tmp_path, "xss", XSS_SESSION, xss_findings(), clients={1: '<img src=x onerror=alert("c")>:1'})
    pg = Page(browser, out)
    page = pg.page
    try:
        page.wait_for_timeout(300)
        assert pg.dialogs == []
        assert page.evaluate("document.querySelectorAll('img, iframe, object, embed').length") == 0
        assert page.evaluate("[...document.querySelectorAll('b')].filter(b => b.textContent === 'bold').length") == 0
        assert page.evaluate("document.querySelectorAll('script').length") == 3
        assert page.evaluate("document.querySelectorAll('#app svg [onload], #app [onerror]').length") == 0
        text = page.inner_text("body")
        assert XSS in text and XSS_ATTR in text and "<b>bold</b>" in text
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "report-xss.png"), full_page=True)
        assert pg.errors == [] and pg.requests == []
    finally:
        pg.close()


def test_compressed_lines_unpack(browser: object, tmp_path: Path) -> None:
    out = _render(tmp_path, "big", list(big_script(30_000)), step_ns=2_000_000)
    assert 'id="rp-lines">{' not in out.read_text()
    pg = Page(browser, out)
    page = pg.page
    try:
        status = page.inner_text("#conv-status")
        assert status.endswith("lines") and "30,0" in status
        page.select_option("#conv-conn", "2")
        assert page.locator("#conv-view .cv-row .cn").first.inner_text() == "#2"
        assert pg.errors == [] and pg.requests == []
    finally:
        pg.close()


def test_kinematics_panel_draws_when_given(browser: object, tmp_path: Path) -> None:
    import math

    from analyzer.report import CollisionSnapshot, JointSeries, Kinematics, MoveKinematics
    from analyzer.report.sample import T0

    cap = write_script(tmp_path / "k.mcap", SESSION)
    data = build_report_data(str(cap))
    times = [T0 + 500_000_000 + i * 10_000_000 for i in range(21)]
    joints = [JointSeries(f"joint_{j + 1}", -170.0, 170.0 if j != 2 else 60.0,
                          [80 * math.sin(i / 6 + j) for i in range(21)]) for j in range(6)]
    snap = CollisionSnapshot(times[12], "link_5 hits fence", [(0, 0, 0, 400), (0, 400, 350, 650), (350, 650, 620, 560)],
                             [(560, 0, 120, 900), (-400, 0, 100, 300)], (610, 560), "XZ", ["fence", "table"], "fence")
    top = CollisionSnapshot(times[12], "link_5 hits fence", [(0, 0, 0, 0), (0, 0, 350, 40), (350, 40, 620, 90)],
                            [(560, -300, 120, 600), (-400, -200, 100, 400)], (610, 90), "XY", ["fence", "table"], "fence")
    data.kinematics = Kinematics("demo", [MoveKinematics("robot1", 3, 1, times, joints,
                                                         [120 - 6 * i for i in range(21)], 40.0, [snap, top],
                                                         "Move seq 3")])
    out = tmp_path / "k.html"
    render_report(data, out)
    pg = Page(browser, out)
    try:
        page = pg.page
        assert page.locator("#kin-view .km-chart").count() == 6 + 1 + 2
        # joint_3 goes above its 60 limit and the clearance falls below the 40 mm margin
        assert page.locator("#kin-view .km-chart.over").count() == 2
        # units on the axes, and a tooltip with time and value under the pointer
        first = page.locator("#kin-view .km-chart svg.chart").first
        assert first.locator("text", has_text="deg").count() >= 1
        assert page.locator("#kin-view svg.chart").nth(6).locator("text", has_text="mm").count() >= 1
        first.scroll_into_view_if_needed()
        box = first.bounding_box()
        assert box is not None
        page.mouse.move(box["x"] + box["width"] * 0.6, box["y"] + box["height"] / 2)
        tip = first.locator("g.tip")
        text = tip.locator("text").text_content() or ""
        assert tip.get_attribute("visibility") == "visible" and text.endswith(" deg") and text.startswith("+0.")
        # both projections of the collision, the obstacle named
        views = page.locator("#kin-view .km-chart[data-view]")
        assert views.count() == 2 and "side view XZ · hits fence" in views.nth(0).inner_text()
        assert "top view XY · hits fence" in views.nth(1).inner_text()
        assert views.nth(0).locator("svg.snap text", has_text="fence").count() == 1
        page.locator("#kinematics").scroll_into_view_if_needed()
        ARTIFACTS.mkdir(exist_ok=True)
        page.locator("#kinematics").screenshot(path=str(ARTIFACTS / "report-kinematics.png"))
        assert pg.errors == [] and pg.requests == []
    finally:
        pg.close()


def test_script_free_view(browser: object, tmp_path: Path) -> None:
    """JavaScript off (a mail preview, a ticket viewer): verdict, who must fix what, findings, latency."""
    out = _render(tmp_path, "nojs", SESSION)
    ctx = browser.new_context(viewport={"width": 1400, "height": 1000}, java_script_enabled=False)  # type: ignore[attr-defined]
    page = ctx.new_page()
    requests: list[str] = []
    page.on("request", lambda r: r.url != out.resolve().as_uri() and requests.append(r.url))
    try:
        page.goto(out.resolve().as_uri())
        assert page.inner_text("#verdict-badge") == "FAIL"
        assert "2 errors" in page.inner_text("#counts")
        who = page.inner_text("#who-line")
        assert "for the PLC / robot program" in who and "1 for the controller" in who
        assert page.locator(".finding").count() >= 4 and page.locator(".finding").first.is_visible()
        card = page.locator(".finding[data-code=RP113]").first
        assert "collision_check: maybe" in card.locator(".ctx").inner_text()
        assert "rapidplan-analyzer check session.mcap" not in card.inner_text()  # the capture here is nojs.mcap
        assert "rapidplan-analyzer check nojs.mcap --select RP113" in card.inner_text()
        assert page.locator("#latency-table tbody tr").count() >= 5
        assert "needs scripts" in page.inner_text("#timeline")
        assert "Scripts are off" in page.inner_text("body")
        assert "Loading report" not in page.inner_text("body")
        ARTIFACTS.mkdir(exist_ok=True)
        page.screenshot(path=str(ARTIFACTS / "report-no-js.png"), full_page=True)
        assert requests == []
    finally:
        ctx.close()


def _repeats(n: int) -> list:
    steps = list(SESSION)
    for i in range(n):
        steps.append((1, "client", f"{{topic: ClearFaults, id: {100 + i}, data: {{reset_connection: maybe}}}}"))
        steps.append((1, "controller", f"{{topic: ClearFaults, type: Response, id: {100 + i}, error: {{code: 1002, msg: INVALID_ARGUMENT}}}}"))
    return steps


def test_latency_links_and_timeline_occurrences(browser: object, tmp_path: Path) -> None:
    pg = Page(browser, _render(tmp_path, "many", _repeats(400), step_ns=5_000_000))
    page = pg.page
    try:
        # the slowest request links into the conversation
        link = page.locator("#slowest a.row-link").first
        row = link.get_attribute("data-row")
        link.click()
        target = page.locator(f'#conv-view .cv-row[data-row="{row}"]')
        target.wait_for()
        assert "hl" in (target.get_attribute("class") or "")
        # 400 repeats of one grouped finding: drawn as density bands on its own lane, not as two markers
        assert page.locator("#timeline-svg text", has_text="RP113 invalid-bo").count() == 1
        assert page.locator("#timeline-svg .tl-band").count() >= 20
        page.click("text=Zoom in")
        page.click("text=Zoom in")
        page.click("text=Zoom in")
        assert page.locator("#timeline-svg .tl-finding").count() >= 10
        # filters: the responsibility filter keeps only the controller's findings
        page.select_option("#resp-filter", "controller")
        codes = page.eval_on_selector_all(".finding:not([hidden])", "els => els.map(e => e.dataset.code)")
        assert codes and set(codes) == {"RP205"}
        page.locator("#timeline").screenshot(path=str(ARTIFACTS / "report-timeline-bands.png"))
        assert pg.errors == [] and pg.requests == []
    finally:
        pg.close()
