"""Golden captures (captures/golden/, made by make_golden.py from the simulator) still give their findings."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from analyzer.checks.output import to_json
from analyzer.checks.run import check_capture
from analyzer.protocol.spec import ApiSpec

GOLDEN = Path(__file__).resolve().parents[1] / "captures" / "golden"
CASES = sorted(p.stem for p in GOLDEN.glob("*.mcap"))


@pytest.mark.parametrize("name", CASES)
def test_golden(spec: ApiSpec, name: str) -> None:
    path = GOLDEN / f"{name}.mcap"
    got = to_json(check_capture([path], spec, capture=path.name))
    got.pop("tool_version")
    want = json.loads((GOLDEN / f"{name}.findings.json").read_text())
    assert got == want


def test_vendor_client_session_has_no_error(spec: ApiSpec) -> None:
    """PyYAML flow dumps (keys sorted, topic last, no ids, true/false, 1.0, quoted '0001', data: {}, GetTcpPose)
    with the values a real 2022 cell sent (move_type: 0, smoothing: 10.0, interp: j) on two pooled sockets."""
    got = to_json(check_capture([GOLDEN / "vendor-client.mcap"], spec))
    assert got["summary"]["error"] == 0
    assert [f["code"] for f in got["findings"]] == ["RP116"]


def test_clean_session_has_no_warnings(spec: ApiSpec) -> None:
    got = to_json(check_capture([GOLDEN / "clean.mcap"], spec))
    assert got["summary"]["error"] == 0 and got["summary"]["warning"] == 0
    assert got["summary"]["connections"] == 2


@pytest.mark.parametrize("name,code", [("drop-delayed", "RP205"), ("wrong-id", "RP204"), ("duplicate-seq", "RP207"),
                                       ("yaml-in-csv-mode", "RP209"), ("slow", "RP214"), ("reset-mid-move", "RP501")])
def test_fault_profiles_found(spec: ApiSpec, name: str, code: str) -> None:
    got = to_json(check_capture([GOLDEN / f"{name}.mcap"], spec))
    assert code in {f["code"] for f in got["findings"]}


# Written by hand from what each scenario is made to provoke, not regenerated: a golden .findings.json rewritten
# by make_golden.py can pin a bug the simulator and the checker share; this table cannot.
EXPECTED_CODES = {
    "clean": set(),
    "vendor-client": {"RP116"},  # GetJointAngles is deprecated (documented): the only finding, a warning
    "client-mistakes": {"RP101", "RP102", "RP105", "RP111", "RP113", "RP114", "RP115", "RP116", "RP212", "RP301"},
    "drop-delayed": {"RP205", "RP501"},
    "wrong-id": {"RP204"},
    "duplicate-seq": {"RP207"},
    "yaml-in-csv-mode": {"RP209"},
    "accept-in-wrong-mode": {"RP302"},
    "slow": {"RP214"},
    "reset-mid-move": {"RP205", "RP501"},
}


@pytest.mark.parametrize("name", sorted(EXPECTED_CODES))
def test_each_scenario_provokes_what_it_is_made_for(name: str, spec: ApiSpec) -> None:
    path = GOLDEN / f"{name}.mcap"
    got = {f["code"] for f in to_json(check_capture([path], spec, capture=path.name))["findings"]}
    assert got == EXPECTED_CODES[name]
