"""The spec audit (docs/spec-audit.md): one row per normative sentence of the seed that has a fact in rules/ and
a rule but no test elsewhere. Each row is (audit row, conversation, expected rule, expected confidence), run
through the real Checker; a row whose rule is None is a sentence that says a request or reply is fine: it must
give no warning and no error.

A conversation is one request line (the capture ends after it, so only the line is judged) or a list of lines,
`> ` from the client and `< ` from the controller, on one connection that the client closes 10 s later.

The document itself is held to account too: every seed line after the contents is cited by a row, and every
test, row and rule it names exists.
"""

from __future__ import annotations

import re
from typing import NamedTuple

import pytest

from analyzer.checks import Checker
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script
from analyzer.protocol.spec import ApiSpec, Severity
from tests.conftest import ROOT, SHARED_SPEC

SEED = SHARED_SPEC / "rapidplan-2.4-ascii-api.seed.txt"


class Row(NamedTuple):
    row: str  # the row of docs/spec-audit.md
    lines: str | list[str]
    rule: str | None
    confidence: str | None


CSV = ["> {topic: SetResponseType, data: {response_type: csv}}", "< SetResponseType,0"]
SETUP = ["> {topic: GetMode, id: 1}", "< {topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}",
         "> {topic: LoadProject, id: 2, data: {project_name: cell_a}}",
         "< {topic: LoadProject, type: Response, id: 2, data: {seq: 1}}",
         "< {topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}",
         "> {topic: EnterOperationMode, id: 3}", "< {topic: EnterOperationMode, type: Response, id: 3}"]
RELOAD = ["> {topic: EnterConfigurationMode, id: 5}", "< {topic: EnterConfigurationMode, type: Response, id: 5}",
          "> {topic: UnloadProject, id: 6}", "< {topic: UnloadProject, type: Response, id: 6}",
          "> {topic: LoadProject, id: 7, data: {project_name: cell_a}}",
          "< {topic: LoadProject, type: Response, id: 7, data: {seq: 2}}",
          "< {topic: LoadProject, type: DelayedResponse, id: 7, data: {seq: 2}}",
          "> {topic: EnterOperationMode, id: 8}", "< {topic: EnterOperationMode, type: Response, id: 8}"]
MOVE = ["> {topic: Move, id: 9, data: {robot_name: robot1, target: pick_1}}",
        "< {topic: Move, type: Response, id: 9, data: {seq: 3}}",
        "< {topic: Move, type: DelayedResponse, id: 9, data: {seq: 3}}"]


def setting_then_reload(request: str) -> list[str]:
    topic = request.split("topic: ")[1].split(",")[0]
    return [*SETUP, f"> {request}", f"< {{topic: {topic}, type: Response, id: 4}}", *RELOAD, *MOVE]


ROWS = [
    # 3.1 Syntax
    Row("3.1-order", "{data: {project_name: cell_a}, topic: LoadProject}", None, None),
    Row("3.1-optional-omitted", "{topic: Move, data: {robot_name: robot1, target: pick_1}}", None, None),
    # 3.2 Requests
    Row("3.2-kvp", "{topic: Move, data: [robot1, pick_1]}", "RP110", "documented"),
    Row("3.2-data-optional", "{topic: GetMode}", None, None),
    Row("3.2-id-echo", ["> {topic: GetMode, id: 1}", "< {topic: GetMode, type: Response, data: {mode: CONFIG}}"],
        "RP204", "documented"),
    Row("3.2-csv-omits-id", [*CSV, "> {topic: GetMode, id: 5}", "< GetMode,0,CONFIG"], None, None),
    # 3.2.1 Formation rules
    Row("3.2.1-required-exact", "{topic: LoadProject, data: {Project_Name: cell_a}}", "RP109", "inferred"),
    # 3.2.2 Boolean values: the listed spellings and the integers 1 and 0
    Row("3.2.2-true", "{topic: ClearFaults, data: {reset_connection: ON}}", None, None),
    Row("3.2.2-true-int", "{topic: ClearFaults, data: {reset_connection: 1}}", None, None),
    Row("3.2.2-false", "{topic: ClearFaults, data: {reset_connection: Off}}", None, None),
    Row("3.2.2-false-int", "{topic: ClearFaults, data: {reset_connection: 0}}", None, None),
    # 3.3 Responses
    Row("3.3-csv-fixed", [*CSV, "> {topic: GetMode, id: 5}", "< GetMode,0,5,CONFIG"], "RP215", "assumed"),
    Row("3.3-csv-broken-out", [*CSV, "> {topic: GetJointConfiguration, data: {robot_name: robot1}}",
                               "< GetJointConfiguration,0,0,-20,0,0,110,0"], None, None),
    Row("3.3-default-yaml", ["> {topic: GetMode}", "< GetMode,0,CONFIG"], "RP209", "documented"),
    Row("3.3-error-dict", ["> {topic: GetMode, id: 1}", "< {topic: GetMode, type: Response, id: 1, error: 2003}"],
        "RP210", "documented"),
    Row("3.3-csv-code", [*CSV, "> {topic: GetMode}", "< GetMode,CONFIG"], "RP210", "documented"),
    Row("3.3-types", ["> {topic: GetMode, id: 1}",
                      "< {topic: GetMode, type: Answer, id: 1, data: {mode: CONFIG}}"], "RP210", "documented"),
    # 3.5 Commands stored on disk / not persistent
    Row("3.5-stored", setting_then_reload(
        "{topic: SetRobotPreset, id: 4, data: {robot_name: robot1, preset_name: gripper_open}}"), None, None),
    Row("3.5-not-persistent-units", setting_then_reload("{topic: SetUnits, id: 4, data: {length: m}}"),
        "RP306", "documented"),
    Row("3.5-not-persistent-acceleration", setting_then_reload(
        "{topic: SetMaxLinearAcceleration, id: 4, data: {robot_name: robot1, acceleration: 500}}"),
        "RP306", "documented"),
    Row("3.5-not-persistent-interrupt", setting_then_reload(
        "{topic: SetInterruptBehavior, id: 4, data: {robot_name: robot1, timeout: 30}}"), "RP306", "documented"),
    # 5 Move type and target type support
    Row("5-external-axes-target", "{topic: Move, data: {robot_name: robot1, target: pick_1, external_axes: "
        "{rail: 100}}}", "RP118", "documented"),
    Row("5-external-axes-pose", "{topic: Move, data: {robot_name: robot1, pose: [500, 0, 400, 180, 0, 0], "
        "external_axes: {rail: 100}}}", None, None),
    Row("5-config-direct", "{topic: Move, data: {robot_name: robot1, config: [0, 0, 0, 0, 90, 0], "
        "move_type: roadmap}}", None, None),
    Row("5-segments", "{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick_1}, "
        "{config: [0, 0, 0, 0, 90, 0], move_type: planning}]}}", "RP118", "documented"),
    # 6.2 GetUnits
    Row("6.2-units-reply", [*CSV, "> {topic: GetUnits}", "< GetUnits,0,mm"], "RP215", "assumed"),
    # 1 Revisions: removed topics are unknown, added arguments are known
    Row("1-setservos-removed", "{topic: SetServos, data: {robot_name: robot1}}", "RP105", "documented"),
    Row("1-update-inactive-removed", "{topic: UpdateInactiveRobotSettings, data: {robot_name: robot1}}",
        "RP105", "documented"),
    Row("1-move-arguments", "{topic: Move, data: {robot_name: robot1, target: pick_1, preset_name: p1, "
        "collision_check_dsm: false, shortest_path_only: true, costs: {a: 1}, relative: false}}", None, None),
    Row("1-joint-configuration-arguments", "{topic: GetJointConfiguration, data: {robot_name: robot1, native: true, "
        "with_joint_names: true}}", None, None),
    Row("1-enter-operation-connect", "{topic: EnterOperationMode, data: {connect: false}}", None, None),
    Row("1-load-project-upgrade", "{topic: LoadProject, data: {project_name: cell_a, upgrade: true}}", None, None),
    Row("1-default-project-optional", "{topic: SetDefaultProject}", None, None),
    Row("1-cancel-acceleration-factor", "{topic: CancelMove, data: {robot_name: robot1, acceleration_factor: 0.5}}",
        None, None),
    Row("1-deactivate-treat-as-obstacle", "{topic: DeactivateRobot, data: {robot_name: robot1, "
        "treat_as_obstacle: true}}", None, None),
    Row("1-linear-speed-reset", "{topic: SetMaxLinearSpeed, data: {robot_name: robot1, reset: true}}", None, None),
    Row("1-clear-faults-reset-connection", "{topic: ClearFaults, data: {reset_connection: true}}", None, None),
    Row("1-alt-location-timeout", "{topic: SetAlternateLocation, data: {robot_name: robot1, target: wait_1, mode: 1, "
        "timeout: 5}}", None, None),
    Row("1-activate-project", "{topic: ActivateRobots, data: {robot_names: [robot1], project_name: cell_a}}",
        None, None),
    Row("1-addbox-offset", "{topic: AddBox, data: {box_name: carton_1, dimensions: [400, 300, 250], "
        "pose: [1200, 300, 125, 0, 0, 0], offset: [0, 0, 125]}}", None, None),
    Row("1-update-target-args", "{topic: UpdateTarget, data: {robot_name: robot1, target_name: pick_2, "
        "joint_config: [0, 0, 0, 0, 90, 0], ref_frame: table}}", None, None),
    Row("1-update-target-states", "{topic: UpdateTarget, data: {robot_name: robot1, target_name: pick_2, "
        "pose: [650, -120, 300, 180, 0, 90], object_states: {gripper: open}}}", None, None),
]


def run(spec: ApiSpec, lines: str | list[str]) -> list[Finding]:
    if isinstance(lines, str):
        s = Script().open(1).client(1, lines)
    else:
        s = Script().open(1)
        for ln in lines:
            assert ln[:2] in ("> ", "< "), ln
            (s.client if ln[0] == ">" else s.controller)(1, ln[2:])
        s.end()
    ch = Checker(spec)
    return ch.feed_all(s.records) + ch.finish()


@pytest.mark.parametrize("row", ROWS, ids=[r.row for r in ROWS])
def test_sentence(spec: ApiSpec, row: Row) -> None:
    found = run(spec, row.lines)
    shown = [(f.code, f.confidence.label, f.message) for f in found]
    if row.rule is None:
        assert not [f for f in found if f.severity >= Severity.WARNING], shown
        return
    hits = [f for f in found if f.code == row.rule]
    assert hits, shown
    assert {f.confidence.label for f in hits} == {row.confidence}, shown


def test_rows_are_unique() -> None:
    assert len({r.row for r in ROWS}) == len(ROWS)


def test_audit_document_names_real_tests_rows_and_rules(spec: ApiSpec) -> None:
    """Every test, table row and rule docs/spec-audit.md names exists, and every row of this table is cited."""
    doc = (ROOT / "docs" / "spec-audit.md").read_text(encoding="utf-8")
    missing = [f"{f}::{name}" for f, name in re.findall(r"tests/(test_\w+\.py)::(\w+)", doc)
               if not re.search(rf"^def {name}\(", (ROOT / "tests" / f).read_text(encoding="utf-8"), re.M)]
    assert not missing
    rows = {r.row for r in ROWS}
    cited = {rid for seg in re.findall(r"test_sentence(\[[^`]+`(?:, `\[[^\]]+\]`)*)", doc)
             for rid in re.findall(r"\[([^\]]+)\]", seg)}
    assert cited - {"..."} <= rows and rows <= cited, (sorted(cited - rows), sorted(rows - cited))
    pending = {"RP218"}  # ip-default-through-proxy: being added with the proxy work at the same time
    assert set(re.findall(r"\bRP\d{3}\b", doc)) <= set(spec.catalog.by_code) | pending


def _cited_seed_lines(doc: str) -> set[int]:
    """The seed line numbers in the first two columns of the audit's tables ("166", "167-169", "74, 81")."""
    out: set[int] = set()
    for row in doc.splitlines():
        if not row.startswith("|"):
            continue
        for cell in [c.strip() for c in row.strip("|").split("|")][:2]:
            if re.fullmatch(r"\d+(-\d+)?(, \d+(-\d+)?)*", cell):
                for part in cell.split(", "):
                    lo, _, hi = part.partition("-")
                    out.update(range(int(lo), int(hi or lo) + 1))
    return out


@pytest.mark.skipif(not SEED.is_file(), reason=f"{SEED} not found")
def test_audit_document_cites_every_seed_line() -> None:
    """Every line of the seed after its table of contents is in a row (normative or background), headings
    (the contents' titles) excepted: a sentence without a row is a bug."""
    seed = SEED.read_text(encoding="utf-8").splitlines()
    titles = {re.sub(r"^- [\d.]+ ", "", t).strip() for t in seed[1:71]}
    cited = _cited_seed_lines((ROOT / "docs" / "spec-audit.md").read_text(encoding="utf-8"))
    missing = [(i, t) for i, t in enumerate(seed, 1)
               if i > 71 and t.strip() and i not in cited and t.strip() not in titles | {"Revisions"}]
    assert not missing
