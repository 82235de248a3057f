"""The HTML report without a browser: data assembly, escaping, size strategy, the CLI."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from analyzer.cli import app
from analyzer.report import build_report_data, render_report, script_json
from analyzer.report.data import KIND_DELAYED, KIND_REQUEST, KIND_RESPONSE
from analyzer.report.render import build_payload
from analyzer.report.sample import (
    SESSION,
    XSS_SESSION,
    big_script,
    session_findings,
    write_script,
    xss_findings,
)


@pytest.fixture
def session(tmp_path: Path) -> Path:
    return write_script(tmp_path / "session.mcap", SESSION)


def _data_block(page: str) -> dict:
    m = re.search(r'<script type="application/json" id="rp-data">(.*?)</script>', page, re.S)
    assert m
    return json.loads(m.group(1))


def test_script_json_cannot_break_out() -> None:
    hostile = {"a": "</script><script>alert(1)</script>", "b": "<!-- x -->", "c": "]]>&amp;", "d": "\u2028"}
    text = script_json(hostile)
    for bad in ("</", "<!--", "<", ">", "&", "\u2028"):
        assert bad not in text
    assert json.loads(text) == hostile


def test_pairs_requests_replies_moves_and_modes(session: Path) -> None:
    d = build_report_data(str(session), session_findings())
    L = d.lines
    assert len(L) == len(SESSION)
    # the first Move: request, Response seq 3, Feedback, DelayedResponse all linked to the request row
    req = next(r for r in range(len(L)) if "id: 4," in L.text[r] and L.kind[r] == KIND_REQUEST)
    family = [r for r in range(len(L)) if L.related[r] == req]
    assert [L.kind[r] for r in family] == [KIND_RESPONSE, 2, KIND_DELAYED]
    assert {L.seq[r] for r in family} == {3}
    # CSV replies on connection 2 link through their seq too
    csv_done = L.text.index("MoveResult,0,4")
    assert L.related[csv_done] >= 0 and L.connection[L.related[csv_done]] == 2
    moves = {(m.robot, m.seq): m for m in d.moves}
    assert moves[("robot1", 3)].code == 0 and moves[("robot1", 5)].code == 3002
    assert moves[("robot2", 6)].end_ns is None  # never finished
    assert [iv.mode for iv in d.modes] == ["UNKNOWN", "CONFIG", "OPERATION"]
    rows = {f["code"]: f["row"] for f in d.findings}
    assert "collision_check: maybe" in L.text[rows["RP113"]]
    assert next(f for f in d.findings if f["code"] == "RP113")["robot"] == "robot1"


FAULT_SESSION = [
    *SESSION[:5],  # GetMode: CONFIG; LoadProject
    (1, "client", "{topic: EnterOperationMode, id: 3}"),
    (1, "controller", "{topic: EnterOperationMode, type: Response, id: 3}"),
    (1, "client", "{topic: Move, id: 4, data: {robot_name: robot1, target: home}}"),
    (1, "controller", "{topic: Move, type: Response, id: 4, error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}"),
    (1, "client", "{topic: Jog, id: 5, data: {robot_name: robot1}}"),
    (1, "controller", "{topic: Jog, type: Response, id: 5, error: {code: 1001, msg: UNKNOWN_TOPIC}}"),
    (1, "client", "{topic: ClearFaults, id: 6}"),
    (1, "controller", "{topic: ClearFaults, type: Response, id: 6}"),
    (1, "client", "{topic: GetMode, id: 7}"),
    (1, "controller", "{topic: GetMode, type: Response, id: 7, data: {mode: CONFIG}}"),
]


def test_mode_band_follows_the_mode_tracker(tmp_path: Path) -> None:
    """The band is the RP3xx tracker's mode: a refusal with the in-fault code is FAULT, ClearFaults is CONFIG."""
    from analyzer.report.sample import T0

    d = build_report_data(str(write_script(tmp_path / "f.mcap", FAULT_SESSION)))
    at = {text: d.lines.time_ns[r] for r, text in enumerate(d.lines.text)}
    band = [(iv.mode, iv.start_ns) for iv in d.modes]
    assert [m for m, _ in band] == ["UNKNOWN", "CONFIG", "OPERATION", "FAULT", "CONFIG"]
    assert band[0][1] == T0
    assert band[2][1] == at[FAULT_SESSION[6][2]]  # EnterOperationMode's Response (no seq: it took effect there)
    assert band[3][1] == at[FAULT_SESSION[8][2]]
    assert band[4][1] == at[FAULT_SESSION[12][2]]
    assert d.modes[-1].end_ns >= at[FAULT_SESSION[14][2]]
    assert [m.topic for m in d.moves] == ["Move"]  # Jog is no command of the API: not a move bar


def test_render_is_self_contained(session: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.html"
    page = render_report(build_report_data(str(session), session_findings()), out)
    assert out.read_text("utf-8") == page
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert "@import" not in page and "url(http" not in page
    data = _data_block(page)
    assert data["lines"]["x"][0] == "{topic: GetMode, id: 1}"
    assert len(data["findings"]) == 5 and data["findings"][0]["t"] >= 0


def test_every_tab_has_its_panel(session: Path) -> None:
    """The one list of tabs: each has a section in the page, a link in the bar and a script that registers its
    panel; no panel script is left without a tab."""
    from importlib import resources

    from analyzer.report.static import TABS

    templates = resources.files("analyzer.report").joinpath("templates")
    scripts = {p.name for p in templates.iterdir() if p.name.startswith("panel-")}
    assert scripts == {t.script for t in TABS}
    for t in TABS:
        assert f'panel("{t.id}", ' in templates.joinpath(t.script).read_text("utf-8"), t.script
    data = build_report_data(str(session), session_findings())
    for diff in (None, {"summary": {"differences": 0}, "differences": [], "old": "a", "new": "b"}):
        data.diff = diff
        page = render_report(data)
        shown = _data_block(page)["tabs"]
        assert shown == [t.id for t in TABS if t.id != "replay-diff" or diff is not None]
        nav = re.search(r'<div class="wrap" id="tabs">(.*?)</div>', page, re.S)
        assert nav and re.findall(r'href="#([\w-]+)"', nav.group(1)) == shown
        assert re.findall(r'<section class="panel" id="([\w-]+)"', page) == shown


def test_xss_strings_stay_inside_the_data(tmp_path: Path) -> None:
    cap = write_script(tmp_path / "x.mcap", XSS_SESSION, clients={1: '<img src=x onerror=alert("c")>:1'})
    page = render_report(build_report_data(str(cap), xss_findings()))
    # exactly our three script elements; outside them capture strings appear only escaped, as text
    assert page.count("<script") == 3 and page.count("</script>") == 3
    static = page.split('<script type="application/json"')[0]
    assert "<img" not in static and "<b>bold" not in static and "</script><script>" not in static
    assert "<svg onload" not in static and "<!-- " not in static
    assert "&lt;img src=x onerror=alert(&quot;c&quot;)&gt;" in static
    data = _data_block(page)
    assert any("</script>" in x for x in data["lines"]["x"])


def test_many_findings_are_capped_per_rule(session: Path) -> None:
    d = build_report_data(str(session))
    base = session_findings()[0]
    d.findings = [dict(base, time_ns=base["time_ns"] + i, row=-1) for i in range(1200)]
    payload, _ = build_payload(d, max_per_rule=500)
    assert len(payload["findings"]) == 500 and payload["omitted"] == {"RP113": 700}


def test_large_lines_are_compressed(tmp_path: Path) -> None:
    cap = write_script(tmp_path / "big.mcap", list(big_script(20_000)), step_ns=1_000_000)
    payload, packed = build_payload(build_report_data(str(cap)))
    assert payload["lines"] is None and packed
    assert re.fullmatch(r"[A-Za-z0-9+/=]+", packed)
    assert payload["nlines"] >= 20_000


def test_cli_writes_default_path(session: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    fj = tmp_path / "f.json"
    fj.write_text(json.dumps({"findings": session_findings()}))
    r = CliRunner().invoke(app, ["report", str(session), "--findings", str(fj)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "reports" / "session.html").is_file()
    assert "FAIL" in r.output


def test_cli_unreadable_capture_exits_2(tmp_path: Path) -> None:
    r = CliRunner().invoke(app, ["report", str(tmp_path / "nope.mcap")])
    assert r.exit_code == 2


def _repeat_script(n: int) -> list:
    """A client that sends the same bad boolean `n` times: one grouped RP113 finding with n occurrences."""
    steps = []
    for i in range(n):
        steps.append((1, "client", f"{{topic: ClearFaults, id: {i + 1}, data: {{reset_connection: maybe}}}}"))
        steps.append((1, "controller", f"{{topic: ClearFaults, type: Response, id: {i + 1}, error: {{code: 1002, msg: INVALID_ARGUMENT}}}}"))
    return steps


def test_static_page_has_verdict_who_findings_and_latency(session: Path) -> None:
    page = render_report(build_report_data(str(session)))
    body = page.split('<script type="application/json"')[0]
    assert 'id="verdict-badge">FAIL<' in body
    assert re.search(r'id="who-line">\d+ for the PLC / robot program, 1 for the controller\.<', body)
    assert body.count('class="finding"') >= 4 and 'class="ctx"' in body
    assert "Reproduce: </span><code class=\"repro\">rapidplan-analyzer check session.mcap --select RP113</code>" in body
    assert "rapidplan-analyzer export session.mcap --foxglove session.foxglove.mcap" in body
    assert 'id="latency-table"' in body and "DelayedResponse" in body
    assert str(session.parent) not in body  # nothing of the reporter's machine in the commands


def test_responsibility_in_payload_and_json(session: Path) -> None:
    data = build_report_data(str(session))
    payload, _ = build_payload(data)
    by_code = {f["code"]: f["responsibility"] for f in payload["findings"]}
    assert by_code["RP113"] == "client" and by_code["RP205"] == "controller"
    assert payload["responsibilities"]["controller"]["label"] == "the controller"
    r = CliRunner().invoke(app, ["check", str(session), "--format", "json"])
    doc = json.loads(r.stdout)
    assert {f["code"]: f["responsibility"] for f in doc["findings"]}["RP205"] == "controller"
    # saved findings without the field get it from the catalog
    old = [{k: v for k, v in f.items() if k != "responsibility"} for f in doc["findings"]]
    again = build_report_data(str(session), old)
    assert {f["code"]: f["responsibility"] for f in again.findings}["RP113"] == "client"


def test_latency_comes_from_the_lifecycle_pairs(session: Path) -> None:
    d = build_report_data(str(session))
    rows = {(r["topic"], r["kind"]): r for r in d.latency}
    move = rows[("Move", "DelayedResponse")]
    # Move seq 3: sent at step 8, done at step 13; seq 4 (CSV): 16 -> 20; seq 5: 18 -> 21 (50 ms per step)
    assert move["count"] == 3 and move["max"] == pytest.approx(250.0) and move["p50"] == pytest.approx(200.0)
    assert rows[("GetMode", "Response")]["count"] == 2
    slow = next(s for s in d.slowest if s["kind"] == "DelayedResponse")
    assert slow["ms"] == pytest.approx(250.0) and "id: 4," in d.lines.text[slow["row"]]


def test_every_occurrence_reaches_the_timeline(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from analyzer.report import render

    cap = write_script(tmp_path / "rep.mcap", _repeat_script(40))
    d = build_report_data(str(cap))
    f = next(f for f in d.findings if f["code"] == "RP113")
    assert f["count"] == 40 and len(f["occ"]) == 40 and all(r >= 0 for _, r in f["occ"])
    payload, _ = build_payload(d)
    occ = next(x for x in payload["findings"] if x["code"] == "RP113")["occ"]
    assert len(occ["t"]) == 40 and len(occ["r"]) == 40
    monkeypatch.setattr(render, "OCC_LIMIT", 10)
    payload, _ = build_payload(d)
    occ = next(x for x in payload["findings"] if x["code"] == "RP113")["occ"]
    assert sum(occ["bins"]) == 40 and len(occ["bins"]) == render.OCC_BINS and "t" not in occ


def test_cell_is_named_relative_to_the_capture(session: Path, tmp_path: Path) -> None:
    import shutil

    from analyzer.cell import demo_cell_path, load_cell
    from analyzer.cell.bundle import bundle_of

    cells = tmp_path / "cells"
    shutil.copytree(demo_cell_path().parent, cells)
    cell = load_cell(cells / "cell.yaml")
    b = bundle_of(cell)
    info = {"name": b.name, "digest": b.digest, "attached": False, "path": str(cells / "cell.yaml")}
    d = build_report_data(str(session), cell=cell, cell_arg=str(cells / "cell.yaml"), cell_info=info)
    assert d.cell == {"name": "cell.yaml", "digest": b.digest, "attached": False, "ref": "cells/cell.yaml"}
    assert b.digest == bundle_of(load_cell()).digest  # same files, same name, wherever they are
    page = render_report(d)
    assert "rapidplan-analyzer export session.mcap --foxglove session.foxglove.mcap --cell cells/cell.yaml" in page
    assert f"cell.yaml {b.digest}" in page and str(tmp_path) not in page.split('<script type="application/json"')[0]


def test_export_replies_table(session: Path, tmp_path: Path) -> None:
    import pandas as pd

    r = CliRunner().invoke(app, ["export", str(session), "--table", "replies", "-o", str(tmp_path / "t.parquet")])
    assert r.exit_code == 0, r.output
    df = pd.read_parquet(tmp_path / "t.replies.parquet")
    assert list(df.columns) == ["connection", "topic", "id", "kind", "code", "seq", "request_line", "reply_line",
                                "request_time", "reply_time", "latency_ms"]
    assert str(df["request_time"].dtype) == "datetime64[ns, UTC]"
    done = df[(df["kind"] == "DelayedResponse") & (df["seq"] == 5)].iloc[0]
    assert done["code"] == 3002 and done["topic"] == "Move" and done["latency_ms"] == pytest.approx(150.0)
    assert not (tmp_path / "t.lines.parquet").exists()
    r = CliRunner().invoke(app, ["export", str(session), "--table", "replys"])
    assert r.exit_code == 2 and "expected one of lines, connections, gaps, replies" in r.output
