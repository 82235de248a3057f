"""spec-diff: a simulator session agrees with rules/ everywhere; written replies that disagree show up as rows."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from analyzer.checks.script import Script, write_capture
from analyzer.checks.specdiff import NO, YES, spec_diff
from analyzer.protocol.spec import ApiSpec

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "captures" / "golden"
# simulator captures recorded with profiles that change timing or pairing, not what the replies say
SIM_CLEAN = ["clean", "client-mistakes", "drop-delayed", "duplicate-seq", "slow", "wrong-id"]


def cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], capture_output=True, text=True, cwd=ROOT,
                          timeout=120)


@pytest.mark.parametrize("name", SIM_CLEAN)
def test_simulator_sessions_agree_everywhere(spec: ApiSpec, name: str) -> None:
    diff = spec_diff([GOLDEN / f"{name}.mcap"], spec)
    bad = [r for r in diff.rows if r.agrees == NO]
    assert not bad, bad
    assert sum(r.agrees == YES for r in diff.rows) > 10


def test_clean_session_covers_every_kind_of_fact(spec: ApiSpec) -> None:
    facts = {r.fact for r in spec_diff([GOLDEN / "clean.mcap"], spec).rows if r.agrees == YES}
    assert {"seq", "feedback", "modes (code 0 in)", "GetMode wire string", "replies.Response.yaml_keys",
            "replies.Response.csv_fields", "replies.DelayedResponse.yaml_keys"} <= facts, facts


def test_accept_in_wrong_mode_profile_disagrees(spec: ApiSpec) -> None:
    rows = [r for r in spec_diff([GOLDEN / "accept-in-wrong-mode.mcap"], spec).rows if r.agrees == NO]
    assert [(r.topic, r.fact, r.observed) for r in rows] == [("CancelMove", "modes (code 0 in)", "CONFIG x1")]


def _disagreeing(tmp: Path) -> Path:
    s = Script().open(1)
    s.client(1, "{topic: GetMode, id: 1}")
    s.controller(1, "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG, uptime: 5}}")  # extra key
    s.client(1, "{topic: EnterConfigurationMode, id: 2}")  # rules: OPERATION only; accepted in CONFIG
    s.controller(1, "{topic: EnterConfigurationMode, type: Response, id: 2}")
    s.client(1, "{topic: GetUnits, id: 3}")
    s.controller(1, "{topic: GetUnits, type: Response, id: 3, error: {code: 9999, msg: WEIRD_FAILURE}}")  # unknown
    s.client(1, "{topic: GetUnits, id: 4}")
    s.controller(1, "{topic: GetUnits, type: Response, id: 4, error: {code: 2003, msg: BAD_ARGS}}")  # other name
    s.client(1, "{topic: SetResponseType, id: 5, data: {response_type: csv}}")
    s.controller(1, "{topic: SetResponseType, type: Response, id: 5}")
    s.client(1, "{topic: GetMode, id: 6}")
    s.controller(1, "GetMode,0,CONFIG,extra")  # 2 CSV fields where rules say 1
    s.client(1, "{topic: GetUnits, id: 7}")
    s.controller(1, "GetUnits,0,mm,deg")
    s.close(1)
    s.open(2).client(2, "{topic: ClearFaults, id: 8}")
    s.controller(2, "{topic: ClearFaults, type: Response, id: 8, data: {seq: 17}}")  # a seq where rules say none
    s.close(2)
    return write_capture(tmp / "disagree.mcap", s.records)


def test_written_disagreements_are_rows(spec: ApiSpec, tmp_path: Path) -> None:
    rows = {(r.topic, r.fact): r for r in spec_diff([_disagreeing(tmp_path)], spec).rows}
    assert rows[("GetMode", "replies.Response.yaml_keys")].agrees == NO
    assert "[mode, uptime]" in rows[("GetMode", "replies.Response.yaml_keys")].observed
    assert rows[("GetMode", "replies.Response.csv_fields")].agrees == NO
    assert rows[("GetMode", "replies.Response.csv_fields")].observed == "2 fields x1"
    unknown = rows[("GetUnits", "error_codes[9999]")]
    assert (unknown.agrees, unknown.rules, unknown.observed) == (NO, "(unknown code)", "WEIRD_FAILURE x1")
    renamed = rows[("GetUnits", "error_codes[2003]")]
    assert (renamed.agrees, renamed.rules) == (NO, "ARGUMENTS_INVALID")
    assert rows[("ClearFaults", "seq")].agrees == NO
    mode = rows[("EnterConfigurationMode", "modes (code 0 in)")]
    assert (mode.agrees, mode.rules, mode.observed) == (NO, "OPERATION", "CONFIG x1")
    assert rows[("GetUnits", "replies.Response.csv_fields")].agrees == YES  # what agrees still agrees


def test_cli_exit_codes_and_formats(tmp_path: Path) -> None:
    ok = cli("spec-diff", str(GOLDEN / "clean.mcap"))
    assert ok.returncode == 0, ok.stderr
    assert "0 disagree" in ok.stdout and "[seq]" in ok.stdout  # brackets are text, not rich markup
    bad = cli("spec-diff", str(_disagreeing(tmp_path)), "--format", "json", "--output", str(tmp_path / "d.json"))
    assert bad.returncode == 1, bad.stderr
    doc = json.loads((tmp_path / "d.json").read_text())
    assert doc["summary"]["disagree"] >= 6
    assert doc["rows"][0]["agrees"] == "no"  # disagreements first
    text = cli("spec-diff", str(tmp_path / "disagree.mcap"))
    assert text.returncode == 1 and text.stdout.index(" no ") < text.stdout.index(" yes ")
    for args in (["/no/such.mcap"], [str(tmp_path / "d.json")], [str(GOLDEN / "clean.mcap"), "--format", "xml"]):
        r = cli("spec-diff", *args)
        assert r.returncode == 2, (args, r.stdout, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr, r.stderr
