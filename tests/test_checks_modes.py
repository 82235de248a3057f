"""RP3xx modes and state: every catalog conversation, each rule on a scripted session and its near miss,
mid-session captures, and a clean simulator session at zero warnings (MCAP round trip)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from analyzer.capture.reader import read_records
from analyzer.checks import CheckConfig, Checker
from analyzer.checks.config import Thresholds
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script, write_capture
from analyzer.protocol.loader import load_spec
from analyzer.protocol.spec import ApiSpec, Confidence, Severity
from tests.harness import run_checker

_CATALOG = load_spec().catalog.rules
RP3_CONV = [m for m in _CATALOG if m.code.startswith("RP3") and isinstance(m.bad, list)]

SETUP = [
    ("{topic: GetMode, id: 1}", "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"),
    ("{topic: LoadProject, id: 2, data: {project_name: cell_a}}",
     "{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}",
     "{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}"),
    ("{topic: EnterOperationMode, id: 3}", "{topic: EnterOperationMode, type: Response, id: 3, data: {seq: 2}}",
     "{topic: EnterOperationMode, type: DelayedResponse, id: 3, data: {seq: 2}}"),
]



def rp3(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.code.startswith("RP3")]


def session(*exchanges: tuple[str, ...], conn: int = 1, s: Script | None = None, setup: bool = True) -> Script:
    s = s or Script().open(conn)
    for ex in ([*SETUP] if setup else []) + list(exchanges):
        s.client(conn, ex[0])
        for reply in ex[1:]:
            s.controller(conn, reply)
    return s


@pytest.mark.parametrize("meta", RP3_CONV, ids=[m.code for m in RP3_CONV])
def test_catalog_conversations(spec: ApiSpec, meta) -> None:  # type: ignore[no-untyped-def]
    bad = run_checker(spec, Script().open(1).conversation(1, meta.bad).wait(10).close(1))
    assert meta.code in {f.code for f in bad}, bad
    good = run_checker(spec, Script().open(1).conversation(1, meta.good).wait(10).close(1))
    assert not [f for f in good if f.severity >= Severity.WARNING], good


def test_rp301_unknown_mode_is_not_flagged(spec: ApiSpec) -> None:
    """Mid-session capture: no GetMode, no transition seen -> the mode is unknown, nothing is claimed."""
    s = session(("{topic: CancelMove, id: 2, data: {robot_name: robot1}}",
                 "{topic: CancelMove, type: Response, id: 2, error: {code: 2001, msg: SERVER_NOT_IN_OPERATION_MODE}}"),
                setup=False)
    assert not rp3(run_checker(spec, s))


def test_rp302_is_error_only_when_strict_and_effect_not_applied(spec: ApiSpec) -> None:
    s = session(("{topic: GetMode, id: 1}", "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"),
                ("{topic: EnterConfigurationMode, id: 2}", "{topic: EnterConfigurationMode, type: Response, id: 2}"),
                ("{topic: GetMode, id: 3}", "{topic: GetMode, type: Response, id: 3, data: {mode: CONFIG}}"),
                setup=False)
    f = rp3(run_checker(spec, s))
    assert [x.code for x in f] == ["RP302"], f
    assert f[0].confidence is Confidence.ASSUMED and f[0].severity is Severity.WARNING
    assert f[0].line == 2 and f[0].related_line == 2
    strict = rp3(run_checker(spec, s, CheckConfig(strict=True)))
    assert strict[0].severity is Severity.ERROR


def test_rp303_resynchronises_to_the_controller(spec: ApiSpec) -> None:
    s = session(("{topic: GetMode, id: 4}", "{topic: GetMode, type: Response, id: 4, data: {mode: CONFIG}}"),
                ("{topic: GetMode, id: 5}", "{topic: GetMode, type: Response, id: 5, data: {mode: CONFIG}}"),
                ("{topic: LoadProject, id: 6, data: {project_name: b}}",
                 "{topic: LoadProject, type: Response, id: 6, data: {seq: 9}}",
                 "{topic: LoadProject, type: DelayedResponse, id: 6, data: {seq: 9}}"))
    f = rp3(run_checker(spec, s))
    assert [x.code for x in f] == ["RP303"], f  # once; after it CONFIG is believed, LoadProject is fine


def test_rp303_not_during_a_transition_nor_for_a_fault(spec: ApiSpec) -> None:
    s = Script().open(1)
    session(SETUP[0], SETUP[1], s=s, setup=False)
    s.client(1, "{topic: EnterOperationMode, id: 3}")
    s.controller(1, "{topic: EnterOperationMode, type: Response, id: 3, data: {seq: 2}}")
    s.open(2).client(2, "{topic: GetMode, id: 1}").controller(2, "{topic: GetMode, type: Response, id: 1, "
                                                               "data: {mode: CONFIG}}")
    s.controller(1, "{topic: EnterOperationMode, type: DelayedResponse, id: 3, data: {seq: 2}}")
    session(("{topic: GetMode, id: 7}", "{topic: GetMode, type: Response, id: 7, data: {mode: FAULT}}"),
            ("{topic: GetMode, id: 8}", "{topic: GetMode, type: Response, id: 8, data: {mode: FAULT}}"),
            s=s, setup=False)
    assert not rp3(run_checker(spec, s))


def test_rp304_release_then_move_and_reacquire_near_miss(spec: ApiSpec) -> None:
    rel = ("{topic: ReleaseControl, id: 4, data: {robot_name: robot1}}", "{topic: ReleaseControl, type: Response, id: 4}")
    move = ("{topic: Move, id: 5, data: {robot_name: robot1, target: pick_1}}",
            "{topic: Move, type: Response, id: 5, error: {code: 2103, msg: ROBOT_NOT_IN_CONTROL}}")
    assert [f.code for f in rp3(run_checker(spec, session(rel, move)))] == ["RP304"]
    acq = ("{topic: AcquireControl, id: 6, data: {robot_name: robot1}}", "{topic: AcquireControl, type: Response, id: 6}")
    ok = ("{topic: Move, id: 7, data: {robot_name: robot1, target: pick_1}}",
          "{topic: Move, type: Response, id: 7, data: {seq: 3}}", "{topic: Move, type: DelayedResponse, id: 7, data: {seq: 3}}")
    assert not rp3(run_checker(spec, session(rel, acq, ok)))
    # another robot was not released
    other = ("{topic: Move, id: 8, data: {robot_name: robot2, target: pick_1}}",
             "{topic: Move, type: Response, id: 8, data: {seq: 4}}", "{topic: Move, type: DelayedResponse, id: 8, data: {seq: 4}}")
    assert not rp3(run_checker(spec, session(rel, other)))


def test_rp304_from_refusal_code_mid_session(spec: ApiSpec) -> None:
    """Robot state unknown, but the controller says ROBOT_NOT_IN_CONTROL: that is evidence enough."""
    s = session(("{topic: Move, id: 5, data: {robot_name: robot1, target: pick_1}}",
                 "{topic: Move, type: Response, id: 5, error: {code: 2103, msg: ROBOT_NOT_IN_CONTROL}}"), setup=False)
    assert [f.code for f in rp3(run_checker(spec, s))] == ["RP304"]


def test_rp305_axes_learnt_from_joint_configuration(spec: ApiSpec) -> None:
    def gj(i: int, n: int) -> tuple[str, str]:
        joints = ", ".join(["0"] * n)
        return (f"{{topic: GetJointConfiguration, id: {i}, data: {{robot_name: robot1}}}}",
                f"{{topic: GetJointConfiguration, type: Response, id: {i}, data: {{joints: [{joints}]}}}}")

    def preset(i: int, name: str) -> tuple[str, str]:
        return (f"{{topic: SetRobotPreset, id: {i}, data: {{robot_name: robot1, preset_name: {name}}}}}",
                f"{{topic: SetRobotPreset, type: Response, id: {i}}}")

    rel = ("{topic: ReleaseControl, id: 30, data: {robot_name: robot1}}", "{topic: ReleaseControl, type: Response, id: 30}")
    acq = ("{topic: AcquireControl, id: 31, data: {robot_name: robot1}}", "{topic: AcquireControl, type: Response, id: 31}")
    learn = [preset(10, "no_rail"), gj(11, 6), rel, preset(12, "on_rail"), acq, gj(13, 7)]
    bad = session(*learn, preset(14, "no_rail"))
    f = rp3(run_checker(spec, bad))
    assert [x.code for x in f] == ["RP305"] and f[0].line == len(SETUP) + 7, f
    good = session(*learn, ("{topic: ReleaseControl, id: 40, data: {robot_name: robot1}}",
                            "{topic: ReleaseControl, type: Response, id: 40}"), preset(14, "no_rail"))
    assert not rp3(run_checker(spec, good))


def test_rp306_setting_lost_after_reload(spec: ApiSpec) -> None:
    speed = ("{topic: SetMaxLinearSpeed, id: 10, data: {robot_name: robot1, speed: 250}}",
             "{topic: SetMaxLinearSpeed, type: Response, id: 10}")
    reload = [("{topic: EnterConfigurationMode, id: 11}", "{topic: EnterConfigurationMode, type: Response, id: 11}"),
              ("{topic: UnloadProject, id: 12}", "{topic: UnloadProject, type: Response, id: 12}"),
              ("{topic: LoadProject, id: 13, data: {project_name: cell_a}}",
               "{topic: LoadProject, type: Response, id: 13, data: {seq: 5}}",
               "{topic: LoadProject, type: DelayedResponse, id: 13, data: {seq: 5}}"),
              ("{topic: EnterOperationMode, id: 14}", "{topic: EnterOperationMode, type: Response, id: 14, data: {seq: 6}}",
               "{topic: EnterOperationMode, type: DelayedResponse, id: 14, data: {seq: 6}}")]

    def move(i: int, seq: int, robot: str = "robot1") -> tuple[str, str, str]:
        return (f"{{topic: Move, id: {i}, data: {{robot_name: {robot}, pose: [500, 0, 400, 0, 180, 0], interp: linear}}}}",
                f"{{topic: Move, type: Response, id: {i}, data: {{seq: {seq}}}}}",
                f"{{topic: Move, type: DelayedResponse, id: {i}, data: {{seq: {seq}}}}}")

    bad = rp3(run_checker(spec, session(speed, *reload, move(20, 7), move(21, 8))))
    assert [f.code for f in bad] == ["RP306"], bad  # once, at the first move
    assert "SetMaxLinearSpeed" in bad[0].message
    again = ("{topic: SetMaxLinearSpeed, id: 15, data: {robot_name: robot1, speed: 250}}",
             "{topic: SetMaxLinearSpeed, type: Response, id: 15}")
    assert not rp3(run_checker(spec, session(speed, *reload, again, move(20, 7))))
    assert not rp3(run_checker(spec, session(speed, *reload, move(20, 7, "robot2"))))  # another robot's move
    assert not rp3(run_checker(spec, session(speed, move(20, 7))))  # no reload


def test_rp307_two_connections_without_waiting(spec: ApiSpec) -> None:
    s = session()
    s.open(2)
    s.client(1, "{topic: Move, id: 10, data: {robot_name: robot1, target: pick_1}}")
    s.client(2, "{topic: SetRobotPreset, id: 1, data: {robot_name: robot1, preset_name: gripper_open}}")
    s.controller(1, "{topic: Move, type: Response, id: 10, data: {seq: 7}}")
    s.controller(2, "{topic: SetRobotPreset, type: Response, id: 1}")
    s.controller(1, "{topic: Move, type: DelayedResponse, id: 10, data: {seq: 7}}")
    f = rp3(run_checker(spec, s))
    assert [(x.code, x.connection, x.line) for x in f] == [("RP307", 2, 1)], f
    # near miss: connection 2 waits for the DelayedResponse; queries from a second connection are fine
    s = session()
    s.open(2)
    s.client(1, "{topic: Move, id: 10, data: {robot_name: robot1, target: pick_1}}")
    s.client(2, "{topic: GetJointConfiguration, id: 1, data: {robot_name: robot1}}")
    s.controller(1, "{topic: Move, type: Response, id: 10, data: {seq: 7}}")
    s.controller(2, "{topic: GetJointConfiguration, type: Response, id: 1, data: {joints: [0, 0, 0, 0, 0, 0]}}")
    s.controller(1, "{topic: Move, type: DelayedResponse, id: 10, data: {seq: 7}}")
    s.client(2, "{topic: SetRobotPreset, id: 2, data: {robot_name: robot1, preset_name: gripper_open}}")
    s.controller(2, "{topic: SetRobotPreset, type: Response, id: 2}")
    assert not rp3(run_checker(spec, s))


def test_rp307_later_sent_reported_even_when_its_reply_comes_first(spec: ApiSpec) -> None:
    s = session()
    s.open(2)
    s.client(1, "{topic: SetMaxLinearSpeed, id: 10, data: {robot_name: robot1, speed: 100}}")
    s.client(2, "{topic: SetMaxLinearSpeed, id: 1, data: {robot_name: robot1, speed: 200}}")
    s.controller(2, "{topic: SetMaxLinearSpeed, type: Response, id: 1}")
    s.controller(1, "{topic: SetMaxLinearSpeed, type: Response, id: 10}")
    f = rp3(run_checker(spec, s))
    assert [(x.code, x.connection, x.line) for x in f] == [("RP307", 2, 1)], f


def test_rp308_from_refusal_code_and_rp309_from_known_state(spec: ApiSpec) -> None:
    s = session(("{topic: LoadProject, id: 2, data: {project_name: a}}",
                 "{topic: LoadProject, type: Response, id: 2, error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}"),
                ("{topic: UnloadProject, id: 3}", "{topic: UnloadProject, type: Response, id: 3, "
                 "error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}"), setup=False)
    # the first refusal shows the FAULT mode (no finding: the mode was unknown), the second is RP308
    assert [(f.code, f.line) for f in rp3(run_checker(spec, s))] == [("RP308", 2)]
    unloaded = session(("{topic: GetMode, id: 1}", "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"),
                       ("{topic: UnloadProject, id: 2}", "{topic: UnloadProject, type: Response, id: 2}"),
                       ("{topic: EnterOperationMode, id: 3}", "{topic: EnterOperationMode, type: Response, id: 3, "
                        "error: {code: 2101, msg: NO_PROJECT_LOADED}}"), setup=False)
    assert [f.code for f in rp3(run_checker(spec, unloaded))] == ["RP309"]


def test_clean_session_through_mcap_has_no_findings(spec: ApiSpec, tmp_path: Path) -> None:
    s = session(("{topic: Move, id: 5, data: {robot_name: robot1, target: pick_1}}",
                 "{topic: Move, type: Response, id: 5, data: {seq: 3}}",
                 "{topic: Move, type: DelayedResponse, id: 5, data: {seq: 3}}"),
                ("{topic: EnterConfigurationMode, id: 6}", "{topic: EnterConfigurationMode, type: Response, id: 6}"),
                ("{topic: GetMode, id: 7}", "{topic: GetMode, type: Response, id: 7, data: {mode: CONFIG}}"))
    s.close(1)
    path = write_capture(tmp_path / "clean.mcap", s.records)
    ch = Checker(spec)
    f = ch.feed_all(read_records([path])) + ch.finish()
    assert not [x for x in f if x.severity >= Severity.WARNING], f


def test_missing_delayed_response_of_a_transition_leaves_the_mode_unknown(spec: ApiSpec) -> None:
    s = session(SETUP[0], SETUP[1], ("{topic: EnterOperationMode, id: 3}",
                                     "{topic: EnterOperationMode, type: Response, id: 3, data: {seq: 2}}"),
                ("{topic: Move, id: 5, data: {robot_name: robot1, target: pick_1}}",
                 "{topic: Move, type: Response, id: 5, data: {seq: 3}}"), setup=False)
    assert not rp3(run_checker(spec, s))


def test_golden_fault_profiles(spec: ApiSpec) -> None:
    """Recorded from the simulator: accept-in-wrong-mode gives RP302; the clean session and drop-delayed none."""
    from analyzer.checks.run import check_capture

    golden = Path(__file__).resolve().parents[1] / "captures" / "golden"
    got = {n: {g.first.code for g in check_capture([golden / f"{n}.mcap"], spec).groups.sorted()}
           for n in ("accept-in-wrong-mode", "clean", "drop-delayed")}
    assert "RP302" in got["accept-in-wrong-mode"]
    assert not {c for c in got["clean"] | got["drop-delayed"] if c.startswith("RP3")}


def _interleaved(seed: int, n: int = 60) -> tuple[Script, list[dict[str, int]]]:
    """Three connections sending Moves (seq) and SetMaxLinearSpeed (immediate) for two robots, their replies
    interleaved at random; returns the script and each command's connection, line, robot, sent and done times."""
    import random

    rng = random.Random(seed)
    s = session()
    s.open(2).open(3)
    lines = {1: len(SETUP), 2: 0, 3: 0}
    queued: dict[int, list[tuple[str, dict[str, Any], bool]]] = {1: [], 2: [], 3: []}
    cmds: list[dict[str, Any]] = []
    seq = 100

    def reply(c: int, after: float) -> None:
        text, cmd, last = queued[c].pop(0)
        s.controller(c, text, after=after)
        if last:
            cmd["done"] = s.t

    for i in range(n):
        c = rng.choice((1, 2, 3))
        after = rng.choice((0.0005, 0.001, 0.3, 2.0))
        if queued[c] and rng.random() < 0.6:
            reply(c, after)
            continue
        robot = rng.choice(("robot1", "robot2"))
        lines[c] += 1
        s.client(c, f"{{topic: {'Move' if i % 2 else 'SetMaxLinearSpeed'}, id: {i}, data: {{robot_name: {robot}, "
                 f"{'target: pick_1' if i % 2 else 'speed: 100'}}}}}", after=after)
        cmd: dict[str, Any] = {"conn": c, "line": lines[c], "robot": robot, "sent": s.t}
        if i % 2:
            seq += 1
            queued[c] += [(f"{{topic: Move, type: Response, id: {i}, data: {{seq: {seq}}}}}", cmd, False),
                          (f"{{topic: Move, type: DelayedResponse, id: {i}, data: {{seq: {seq}}}}}", cmd, True)]
        else:
            queued[c].append((f"{{topic: SetMaxLinearSpeed, type: Response, id: {i}}}", cmd, True))
        cmds.append(cmd)
    for c in (1, 2, 3):
        while queued[c]:
            reply(c, 0.001)
    return s, cmds


@pytest.mark.parametrize("seed", range(40))
def test_rp307_agrees_with_every_pair_on_random_interleavings(spec: ApiSpec, seed: int) -> None:
    """The windowed bookkeeping reports exactly the commands that a pairwise check over the whole session finds
    sent while another connection's command for the same robot was open (with Responses inside the horizon)."""
    s, cmds = _interleaved(seed)
    want = {(x["conn"], x["line"]) for x in cmds for y in cmds
            if x["conn"] != y["conn"] and x["robot"] == y["robot"] and y["sent"] <= x["sent"] < y["done"]}
    config = CheckConfig(thresholds=Thresholds(response_timeout_s=1e6))  # no Response is "settled" early
    got = {(f.connection, f.line) for f in run_checker(spec, s, config) if f.code == "RP307"}
    assert got == want


def test_rp307_keeps_nothing_open_once_moves_complete(spec: ApiSpec) -> None:
    """Days-long live runs: completed moves leave the open table (they once stayed, and every later command
    scanned them all)."""
    s, _ = _interleaved(3, n=400)
    ch = Checker(spec)
    ch.feed_all(s.records)
    tracker = ch.ctx.state["analyzer.checks.robots"]
    assert tracker.open_cmds == {}
    assert all(not cmds for cmds in tracker.open_by_robot.values())
