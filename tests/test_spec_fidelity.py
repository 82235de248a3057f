"""Spec fidelity: what the seed says, enforced; a finding as sure as its weakest fact; the controller's replies
outweigh our guesses; a site's overlay teaches the validator its firmware (docs/spec-audit.md points here)."""

from __future__ import annotations

from pathlib import Path

import pytest

from analyzer.checks import CheckConfig, Checker
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script, write_capture
from analyzer.checks.specdiff import overlay_document, spec_diff
from analyzer.protocol.loader import load_spec
from analyzer.protocol.overlay import OverlayError, apply_overlay
from analyzer.protocol.spec import ApiSpec, Confidence, Severity, SpecError
from tests.harness import run_checker


def by_code(findings: list[Finding], code: str) -> list[Finding]:
    return [f for f in findings if f.code == code]


def one_request(spec: ApiSpec, line: str) -> list[Finding]:
    """The request alone, no reply: nothing outweighs the rules."""
    return run_checker(spec, Script().open(1).client(1, line).close(1))


# ------------------------------------------------------------------------- normative sentences of the seed


@pytest.mark.parametrize("value", ["tRuE", "YeS", "oN", "y", "1", "FALSE", "nO", "Off", "0"])
def test_boolean_case_insensitive(spec: ApiSpec, value: str) -> None:
    """3.2.2: "the acceptable values are integers or case insensitive strings"."""
    out = one_request(spec, f"{{topic: SetUnits, data: {{length: mm, set_ip_default: {value}}}}}")
    assert not by_code(out, "RP113")
    bad = one_request(spec, "{topic: SetUnits, data: {length: mm, set_ip_default: maybe}}")
    assert [(f.severity, f.confidence) for f in by_code(bad, "RP113")] == [(Severity.ERROR, Confidence.DOCUMENTED)]
    # an integer other than 0/1: the seed lists only those two, so what 2 means is inferred at best
    two = one_request(spec, "{topic: SetUnits, data: {length: mm, set_ip_default: 2}}")
    assert [f.confidence for f in by_code(two, "RP113")] == [Confidence.INFERRED]


def test_boolean_accepted_by_controller_is_not_rp211(spec: ApiSpec) -> None:
    s = (Script().open(1).client(1, "{topic: SetUnits, id: 1, data: {length: mm, set_ip_default: tRuE}}")
         .controller(1, "{topic: SetUnits, type: Response, id: 1}").close(1))
    assert not {f.code for f in run_checker(spec, s)} & {"RP113", "RP211"}


@pytest.mark.parametrize("topic", ["OverrideInspectError", "ToggleMonitorFaults", "Calibrate", "calibrate"])
def test_revision_topics_known(spec: ApiSpec, topic: str) -> None:
    """Revision 2022/08/30 adds OverrideInspectError, ToggleMonitorFaults and Calibrate: known topics whose
    arguments are not known, so neither RP105 nor RP115."""
    out = one_request(spec, f"{{topic: {topic}, id: 3, data: {{anything: 1}}}}")
    assert not by_code(out, "RP105") and not by_code(out, "RP115")


def test_two_zero_topics_named_as_such(spec: ApiSpec) -> None:
    (f,) = by_code(one_request(spec, "{topic: ChoreographyRun, data: {speed_factor: 1.0}}"), "RP105")
    assert "2.0 topic" in f.message and f.confidence is Confidence.INFERRED
    # a 2.4 controller that still answers it: the controller wins, one warning, no RP211
    s = (Script().open(1).client(1, "{topic: ClearDSM, id: 4}").controller(1, "{topic: ClearDSM, type: Response, id: 4}")
         .close(1))
    out = run_checker(spec, s)
    assert [f.severity for f in by_code(out, "RP105")] == [Severity.WARNING] and not by_code(out, "RP211")


def test_data_on_error_reply(spec: ApiSpec) -> None:
    """3.3: "If an error occurs, data will not be returned"; error holds code and msg (RP216)."""
    def reply(line: str) -> list[Finding]:
        return run_checker(spec, Script().open(1).client(1, "{topic: GetMode, id: 1}").controller(1, line).close(1))

    (f,) = by_code(reply("{topic: GetMode, type: Response, id: 1, error: {code: 1001, msg: X}, data: {mode: CONFIG}}"),
                   "RP216")
    assert f.severity is Severity.WARNING and f.confidence is Confidence.DOCUMENTED and f.direction == "controller"
    assert by_code(reply("{topic: GetMode, type: Response, id: 1, error: {code: 1001}}"), "RP216")
    assert not by_code(reply("{topic: GetMode, type: Response, id: 1, error: {code: 1001, msg: X}}"), "RP216")
    # a failed DelayedResponse keeps its seq (the pairing key, not data): no RP216, no RP217
    s = (Script().open(1).client(1, "{topic: LoadProject, id: 2, data: {project_name: a}}")
         .controller(1, "{topic: LoadProject, type: Response, id: 2, data: {seq: 5}}")
         .controller(1, "{topic: LoadProject, type: DelayedResponse, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}, "
                        "data: {seq: 5}}").close(1))
    assert not {f.code for f in run_checker(spec, s)} & {"RP216", "RP217", "RP206"}


@pytest.mark.parametrize("delayed", [
    "{topic: LoadProject, type: DelayedResponse, id: 2}",
    "{topic: LoadProject, type: DelayedResponse, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}}",
    "LoadProjectResult,0",
    "LoadProjectResult,3002",
])
def test_delayed_without_seq(spec: ApiSpec, delayed: str) -> None:
    """3.3: "Both the immediate and delayed responses will have a globally unique sequence number" (RP217)."""
    csv = not delayed.startswith("{")
    s = Script().open(1)
    if csv:
        s.client(1, "{topic: SetResponseType, data: {response_type: csv}}").controller(1, "SetResponseType,0")
    s.client(1, "{topic: LoadProject, id: 2, data: {project_name: a}}")
    s.controller(1, "LoadProject,0,5" if csv else "{topic: LoadProject, type: Response, id: 2, data: {seq: 5}}")
    s.controller(1, delayed).close(1)
    (f,) = by_code(run_checker(spec, s), "RP217")
    assert f.severity is Severity.ERROR and f.confidence is Confidence.DOCUMENTED and "seq 5" in f.message


def test_set_ip_default_units_carried(spec: ApiSpec) -> None:
    """6.3 with revision 2022/05/04: SetUnits' set_ip_default reaches NEW connections from the same IP (while that
    IP keeps one open), as SetResponseType's does. Seen through the kinematic replay, which converts poses."""
    from analyzer.cell import demo_cell_path, load_cell
    from analyzer.checks.cellmodel import motion_replay

    cell = load_cell(demo_cell_path())
    seen: list[tuple[int, tuple[str, ...]]] = []
    ch = Checker(spec, CheckConfig(), cell=cell)
    ch._hooks.setdefault("setting", []).append(lambda ctx, ev: seen.append((ev.connection, ev.value)))
    s = (Script().open(1, "10.1.1.1:4000")
         .client(1, "{topic: SetUnits, id: 1, data: {length: m, angle: rad, set_ip_default: YES}}")
         .controller(1, "{topic: SetUnits, type: Response, id: 1}")
         .open(2, "10.1.1.1:4001").open(3, "10.9.9.9:4002").close(2).close(3).close(1)
         .open(4, "10.1.1.1:4003").close(4))
    ch.feed_all(s.records)
    assert seen == [(2, ("m", "rad"))]  # not another IP, not after the IP's last connection closed
    replay = motion_replay(ch.ctx)
    assert replay is not None and replay._units[2].length == "m"


def test_id_echo_in_later_replies(spec: ApiSpec) -> None:
    """3.3: "If a client provided an id, the same id will be returned in the responses": Feedback and
    DelayedResponse too (documented, so an error)."""
    s = (Script().open(1).client(1, "{topic: LoadProject, id: 7, data: {project_name: a}}")
         .controller(1, "{topic: LoadProject, type: Response, id: 7, data: {seq: 1}}")
         .controller(1, "{topic: LoadProject, type: DelayedResponse, id: 8, data: {seq: 1}}").close(1))
    (f,) = by_code(run_checker(spec, s), "RP204")
    assert f.confidence is Confidence.DOCUMENTED and f.severity is Severity.ERROR


def test_clean_csv_session_has_no_warning(spec: ApiSpec) -> None:
    """EnterOperationMode and Connect have no DelayedResponse (vendor client): a clean CSV session is clean."""
    s = Script().open(1)
    for req, rep in [
        ("{topic: SetResponseType, data: {response_type: csv}}", "SetResponseType,0"),
        ("{topic: GetMode}", "GetMode,0,CONFIG"),
        ("{topic: LoadProject, data: {project_name: demo}}", "LoadProject,0,1"),
        (None, "LoadProjectResult,0,1"),
        ("{topic: Connect, data: {}}", "Connect,0"),
        ("{topic: EnterOperationMode}", "EnterOperationMode,0"),
        ("{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick}, {target: home}]}}",
         "CombinedMove,0,2"),
        (None, "CombinedMoveFeedback,0,0,2"),
        (None, "CombinedMoveFeedback,0,1,2"),
        (None, "CombinedMoveResult,0,2"),
        ("{topic: Move, data: {robot_name: robot1, target: pick}}", "Move,0,3"),
        (None, "MoveResult,2002,3"),  # cancelled: the failed DelayedResponse keeps its seq
        ("{topic: EnterConfigurationMode}", "EnterConfigurationMode,0"),
    ]:
        if req is not None:
            s.client(1, req)
        s.controller(1, rep)
    out = [f for f in run_checker(spec, s.close(1)) if f.severity >= Severity.WARNING]
    assert out == []


def test_slow_connect_threshold_is_the_vendor_clients(spec: ApiSpec) -> None:
    def s(topic: str, after: float) -> Script:
        return (Script().open(1).client(1, f"{{topic: {topic}, id: 1}}")
                .controller(1, f"{{topic: {topic}, type: Response, id: 1}}", after=after).close(1))

    assert not by_code(run_checker(spec, s("EnterOperationMode", 20.0)), "RP214")
    assert not by_code(run_checker(spec, s("Connect", 20.0)), "RP214")
    assert by_code(run_checker(spec, s("Connect", 61.0)), "RP214")
    assert by_code(run_checker(spec, s("GetMode", 3.0)), "RP214")


# ------------------------------------------------------------------------- confidence = weakest fact

# (request line, rule expected, confidence expected): one row per rule family of formation, with no reply, so
# the rules alone speak. A finding on an assumed fact is capped at warning.
CONFIDENCE_TABLE = [
    ("{topic: GetModes}", "RP105", Confidence.DOCUMENTED),
    ("{topic: GetMode, type: Query}", "RP107", Confidence.DOCUMENTED),
    ("{topic: LoadProject, data: {upgrade: yes}}", "RP109", Confidence.INFERRED),  # 'required' is inferred
    ("{topic: UserLog, data: {}}", "RP109", Confidence.ASSUMED),  # the key `message` is ours
    ("{topic: SetUnits, data: {length: yards}}", "RP110", Confidence.DOCUMENTED),  # documented value list
    ("{topic: Move, data: {robot_name: r, target: t, move_type: teleport}}", "RP110", Confidence.INFERRED),
    ("{topic: Move, data: {robot_name: r, target: t, interp: circular}}", "RP110", Confidence.ASSUMED),
    ("{topic: Move, data: {robot_name: r, target: t, speed: 1.5}}", "RP111", Confidence.INFERRED),
    ("{topic: Move, data: {robot_name: r, target: t, smoothing: -1}}", "RP111", Confidence.ASSUMED),
    ("{topic: CancelMove, data: {robot_name: r, acceleration_factor: 2}}", "RP111", Confidence.ASSUMED),  # our range
    ("{topic: LoadProject, data: {project_name: my project}}", "RP112", Confidence.DOCUMENTED),
    ("{topic: ClearFaults, data: {reset_connection: maybe}}", "RP113", Confidence.DOCUMENTED),
    ("{topic: LoadProject, data: {project_name: NULL}}", "RP114", Confidence.DOCUMENTED),
    ("{topic: Move, data: {robot_name: r, target: t, sped: 0.2}}", "RP115", Confidence.ASSUMED),  # arg list ours
    ("{topic: Connect, data: {robot: r}}", "RP115", Confidence.INFERRED),  # the vendor client's list
    ("{topic: GetJointAngles, data: {robot_name: r}}", "RP116", Confidence.DOCUMENTED),
    ("{topic: Move, data: {robot_name: r, config: [0, 0, 0, 0, 0, 0], move_type: planning}}", "RP118",
     Confidence.DOCUMENTED),
    ("{topic: SetRobotPreset, data: {robot_name: r}}", "RP109", Confidence.INFERRED),
]


@pytest.mark.parametrize("line,code,conf", CONFIDENCE_TABLE, ids=[f"{c}-{i}" for i, (_, c, _x) in
                                                                  enumerate(CONFIDENCE_TABLE)])
def test_confidence_is_the_weakest_fact(spec: ApiSpec, line: str, code: str, conf: Confidence) -> None:
    fs = by_code(one_request(spec, line), code)
    assert fs, line
    assert {f.confidence for f in fs} == {conf}
    meta = spec.catalog.get(code)
    assert meta is not None
    if conf is Confidence.ASSUMED:
        assert all(f.severity <= Severity.WARNING for f in fs)
    else:
        assert all(f.severity == meta.severity for f in fs)


def test_real_cell_values_are_not_errors(spec: ApiSpec) -> None:
    """What the real 2022 cell sent (vendor-client-2.0-facts.md) must not be an error without a documented fact."""
    lines = [
        "{data: {moves: [{interp: j, move_type: 0, pose: [127.775, -50.649, 201.619, 1.724, -179.921, -179.977], "
        "relative: false, robot_name: UR5, smoothing: 10.0, speed: 1.0}], robot_name: UR5}, topic: CombinedMove}",
        "{data: {collision_check: true, collision_check_dsm: true, interp: j, move_type: planning, pose: [0, 0, -19, 0,"
        " 0, 0], relative: true, robot_name: UR5, smoothing: 0.0, speed: 0.08}, topic: Move}",
        "{data: {preset_name: Vaccum_Pick, robot_name: UR5}, topic: SetRobotPreset}",
        "{data: {object_name: gripper, state_name: Suppressed}, topic: SetObjectState}",
        "{data: {robot_name: UR5}, topic: GetTcpPose}",
        "{data: {}, topic: Connect}",
        "{data: {}, topic: RemoveBoxes}",
        "{data: {box_name: part, size: [10.0, 10.0, 10.0], parent_frame: UR5_default_tcp}, topic: AddBox}",
        "{data: {box_name: part, parent_frame: world}, topic: Reparent}",
        "{data: {enabled: true, mode: 0, robot_name: UR5, target_name: home}, topic: SetAlternateLocation}",
        "{data: {max_replans: 10, robot_name: UR5, timeout: 30.0}, topic: SetInterruptBehavior}",
        "{data: {response_type: CSV}, topic: SetResponseType}",
        "{id: '0001', topic: GetMode}",
    ]
    for line in lines:
        out = [f for f in one_request(spec, line) if f.severity is Severity.ERROR]
        assert out == [], (line, [f.message for f in out])


# ------------------------------------------------------------------------- the controller as witness


def _accepted(spec: ApiSpec, request: str, topic: str = "Move") -> list[Finding]:
    return run_checker(spec, Script().open(1).client(1, request)
               .controller(1, f"{{topic: {topic}, type: Response, id: 1, data: {{seq: 9}}}}")
               .controller(1, f"{{topic: {topic}, type: DelayedResponse, id: 1, data: {{seq: 9}}}}").close(1))


def test_inferred_rule_accepted_by_controller_is_one_warning(spec: ApiSpec) -> None:
    out = _accepted(spec, "{topic: Move, id: 1, data: {robot_name: r, target: t, speed: 1.5}}")
    (f,) = by_code(out, "RP111")
    assert f.severity is Severity.WARNING and "accepted" in f.message and "inferred" in f.message
    assert not by_code(out, "RP211")


def test_failed_delayed_response_keeps_the_error(spec: ApiSpec) -> None:
    s = (Script().open(1).client(1, "{topic: Move, id: 1, data: {robot_name: r, target: t, speed: 1.5}}")
         .controller(1, "{topic: Move, type: Response, id: 1, data: {seq: 9}}")
         .controller(1, "{topic: Move, type: DelayedResponse, id: 1, error: {code: 2003, msg: ARGUMENTS_INVALID}, "
                        "data: {seq: 9}}").close(1))
    assert [f.severity for f in by_code(run_checker(spec, s), "RP111")] == [Severity.ERROR]


def test_documented_rule_accepted_keeps_error_and_rp211(spec: ApiSpec) -> None:
    out = _accepted(spec, "{topic: Move, id: 1, data: {robot_name: r, config: [0, 0, 0, 0, 0, 0], move_type: planning}}")
    assert [f.severity for f in by_code(out, "RP118")] == [Severity.ERROR]
    assert by_code(out, "RP211")


# ------------------------------------------------------------------------- overlays


def _site_capture(tmp_path: Path) -> Path:
    s = Script().open(1)
    s.client(1, "{data: {interp: c, move_type: 7, robot_name: robot1, speed: 1.5, target: pick}, id: 1, topic: Move}")
    s.controller(1, "{topic: Move, type: Response, id: 1, data: {seq: 1}}")
    s.controller(1, "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 1}}")
    s.client(1, "{topic: GetMode, id: 2, data: {verbose: yes}}")  # an ignored key: nothing to learn
    s.controller(1, "{topic: GetMode, type: Response, id: 2, data: {mode: OPERATION}}")
    s.client(1, "{topic: GetUnits, id: 3}")  # our rules accept it; this firmware refuses it as invalid
    s.controller(1, "{topic: GetUnits, type: Response, id: 3, error: {code: 2003, msg: ARGUMENTS_INVALID}}")
    return write_capture(tmp_path / "site.mcap", s.close(1).records)


def test_spec_diff_lists_what_the_controller_accepted_and_refused(spec: ApiSpec, tmp_path: Path) -> None:
    diff = spec_diff([_site_capture(tmp_path)], spec, "site.mcap")
    rows = {(r.topic, r.fact): r for r in diff.rows if r.fact.startswith("formation")}
    assert rows[("Move", "formation: speed argument-out-of-range")].agrees == "no"
    assert rows[("Move", "formation: interp invalid-argument-value")].observed == "accepted 'c'"
    assert ("GetUnits", "formation (refused)") in rows
    facts = {(f["topic"], f.get("key")): f for f in diff.overlay_facts}
    assert facts[("Move", "speed")]["range"] == [0.01, 1.5]
    assert facts[("Move", "interp")]["accepted"] == ["c"] and facts[("Move", "move_type")]["accepted"] == ["7"]
    assert all(f["confidence"] == "observed" and "site.mcap connection 1 line" in f["source"]
               for f in diff.overlay_facts)


def test_overlay_turns_accepted_values_into_observed_facts(spec: ApiSpec, tmp_path: Path) -> None:
    import yaml

    cap = _site_capture(tmp_path)
    doc = overlay_document(spec_diff([cap], spec, "site.mcap"), spec, "test")
    overlay = tmp_path / "site.yaml"
    overlay.write_text(yaml.safe_dump(doc))
    site = load_spec(None, overlay)
    assert site.overlay is not None
    move = site.command("Move")
    assert move is not None
    speed = move.arg("speed")
    assert speed is not None and speed.range == (0.01, 1.5) and speed.conf("range") is Confidence.OBSERVED
    out = run_checker(site, Script().open(1).client(1, "{topic: Move, data: {robot_name: r, target: t, speed: 1.5, "
                                              "interp: c, move_type: 7}}").close(1))
    assert not {f.code for f in out} & {"RP110", "RP111"}
    still = run_checker(site, Script().open(1).client(1, "{topic: Move, data: {robot_name: r, target: t, speed: 1.7}}").close(1))
    assert [f.confidence for f in by_code(still, "RP111")] == [Confidence.OBSERVED]
    again = spec_diff([cap], site, "site.mcap")
    assert not [r for r in again.rows if r.fact.startswith("formation:")]


@pytest.mark.parametrize("doc,where", [
    ("facts: []", "rapidplan_rules_overlay"),
    ("rapidplan_rules_overlay: 1\nfacts: [{key: speed}]", "facts[0].topic"),
    ("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, range: [1]}]", "facts[0].range"),
    ("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, accepted: [x]}]", "facts[0]"),
    ("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, colour: red}]", "facts[0].colour"),
    ("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, required: true}]", "facts[0].required"),
    ("rapidplan_rules_overlay: [", "not valid YAML"),
])
def test_malformed_overlay_is_one_line(tmp_path: Path, doc: str, where: str) -> None:
    p = tmp_path / "bad.yaml"
    p.write_text(doc)
    with pytest.raises(SpecError) as e:
        load_spec(None, p)
    assert where in str(e.value) and "bad.yaml" in str(e.value) and "\n" not in str(e.value)


def test_overlay_never_edits_its_input(spec: ApiSpec) -> None:
    raw = {"commands": {"Move": {"args": [{"key": "speed", "type": "float", "range": [0, 1]}]}}}
    out = apply_overlay(raw, {"rapidplan_rules_overlay": 1, "facts": [{"topic": "Move", "key": "speed",
                                                                         "range": [0, 2]}]}, "o.yaml")
    assert raw["commands"]["Move"]["args"][0]["range"] == [0, 1]
    assert out["commands"]["Move"]["args"][0]["range"] == [0, 2]  # type: ignore[index]
    with pytest.raises(OverlayError):
        apply_overlay(raw, {"rapidplan_rules_overlay": 2}, "o.yaml")


def test_accepted_in_wrong_mode_rests_on_the_mode_facts(spec: ApiSpec) -> None:
    def session(topic: str, data: str = "") -> list[Finding]:
        s = (Script().open(1).client(1, "{topic: GetMode, id: 1}")
             .controller(1, "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}")
             .client(1, f"{{topic: {topic}, id: 2{data}}}").controller(1, f"{{topic: {topic}, type: Response, id: 2}}")
             .close(1))
        return by_code(run_checker(spec, s), "RP302")

    # CancelMove is only accepted in OPERATION mode (documented, revision 2022/05/12), but that the controller was
    # in CONFIG rests on how GetMode reports the mode (not documented): the weakest fact decides, so a warning.
    (doc,) = session("CancelMove", ", data: {robot_name: robot1}")
    assert doc.severity is Severity.WARNING and doc.confidence < Confidence.DOCUMENTED and "spec-diff" in doc.message
    # AcquireControl's OPERATION-only is our assumption
    (guess,) = session("AcquireControl", ", data: {robot_name: robot1}")
    assert guess.severity is Severity.WARNING and guess.confidence is Confidence.ASSUMED
