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


def test_render_is_self_contained(session: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.html"
    page = render_report(build_report_data(str(session), session_findings()), out)
    assert out.read_text("utf-8") == page
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert "@import" not in page and "url(http" not in page
    data = _data_block(page)
    assert data["lines"]["x"][0] == "{topic: GetMode, id: 1}"
    assert len(data["findings"]) == 5 and data["findings"][0]["t"] >= 0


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
