"""The sans-IO ControllerState driven with a fake clock: no sockets, exact reply lines and times."""

from __future__ import annotations

import pytest

from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import Reply, ReplyKind
from analyzer.protocol.parse import parse_reply
from analyzer.sim.faults import Fault
from tests.harness import SimDriver, expect, finding, reply, send

SPEC = load_spec()


def ready(sim: SimDriver) -> None:
    """Demo project loaded, OPERATION mode."""
    sim.ready()
    assert sim.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: OPERATION}}"]


def move_time(a: str, b: str, speed: float = 1.0, speedup: float = 1.0) -> float:
    from analyzer.cell import load_cell

    r = load_cell().robot("robot1")
    assert r.velocity is not None
    return float(max(abs(r.targets[b] - r.targets[a]) / (r.velocity * speed))) / speedup


def test_project_and_mode_lifecycle() -> None:
    sim = SimDriver()
    sim.open()
    assert sim.ask("{topic: GetMode, id: 1}") == ["{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
    assert sim.ask("{topic: LoadProject, id: 2, data: {project_name: nowhere}}") == [
        "{topic: LoadProject, type: Response, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}}"]
    assert sim.ask("{topic: EnterOperationMode, id: 3}") == [
        "{topic: EnterOperationMode, type: Response, id: 3, error: {code: 2101, msg: NO_PROJECT_LOADED}}"]
    assert sim.ask("{topic: loadproject, id: 4, data: {project_name: demo}}") == [
        "{topic: LoadProject, type: Response, id: 4, data: {seq: 1}}"]
    assert sim.ask("{topic: LoadProject, id: 5, data: {project_name: demo}}") == [
        "{topic: LoadProject, type: Response, id: 5, error: {code: 3004, msg: PROJECT_LOAD_IN_PROGRESS}}"]
    assert sim.run() == [(pytest.approx(0.2), "{topic: LoadProject, type: DelayedResponse, id: 4, data: {seq: 1}}")]
    # no DelayedResponse (the vendor client expects none): the mode changes with the Response
    assert sim.ask("{topic: EnterOperationMode, id: 6}") == ["{topic: EnterOperationMode, type: Response, id: 6}"]
    assert sim.run() == []
    assert sim.ask("{topic: GetMode, id: 8}") == ["{topic: GetMode, type: Response, id: 8, data: {mode: OPERATION}}"]
    assert sim.ask("{topic: UnloadProject, id: 9}") == [
        "{topic: UnloadProject, type: Response, id: 9, error: {code: 2004, msg: SERVER_NOT_IN_CONFIG_MODE}}"]
    assert sim.ask("{topic: EnterConfigurationMode, id: 10}") == ["{topic: EnterConfigurationMode, type: Response, id: 10}"]
    assert sim.ask("{topic: UnloadProject, id: 11}") == ["{topic: UnloadProject, type: Response, id: 11}"]
    assert sim.ask("{topic: GetLoadedProject}") == ["{topic: GetLoadedProject, type: Response, data: {project_name: ''}}"]


def test_faults_and_clear_faults() -> None:
    sim = SimDriver()
    sim.open()
    ready(sim)
    sim.sim.inject_fault(sim.now)
    assert sim.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: FAULT}}"]
    assert sim.ask("{topic: Move, data: {robot_name: robot1, target: pick}}") == [
        "{topic: Move, type: Response, error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}"]
    assert sim.ask("{topic: ClearFaults, data: {reset_connection: maybe}}") == [
        "{topic: ClearFaults, type: Response, error: {code: 2003, msg: ARGUMENTS_INVALID}}"]
    assert sim.ask("{topic: ClearFaults}") == ["{topic: ClearFaults, type: Response}"]
    assert sim.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    assert sim.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}")[0].startswith(
        "{topic: GetJointConfiguration, type: Response, data: {joints: [0, -20,")  # reset_connection reconnected


def test_move_timing_queue_and_positions() -> None:
    sim = SimDriver()
    sim.open()
    ready(sim)
    t0 = sim.now
    assert sim.ask("{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}") == [
        "{topic: Move, type: Response, id: 1, data: {seq: 2}}"]
    assert sim.ask("{topic: Move, id: 2, data: {robot_name: robot1, target: home, speed: 0.5}}") == [
        "{topic: Move, type: Response, id: 2, data: {seq: 3}}"]
    d1 = move_time("home", "pick")
    d2 = move_time("pick", "home", 0.5)
    mid = sim.run(until=t0 + d1 / 2)
    assert mid == []
    joints = parse_reply(sim.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}")[0], SPEC)
    assert isinstance(joints, Reply)
    values = joints.data["joints"]
    assert isinstance(values, list)
    q = [float(str(v)) for v in values]
    assert q[1] == pytest.approx((-20 + 30.14) / 2, abs=0.01)
    got = sim.run()
    assert got == [
        (pytest.approx(t0 + d1), "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 2}}"),
        (pytest.approx(t0 + d1 + d2), "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 3}}"),
    ]
    assert sim.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}") == [
        "{topic: GetJointConfiguration, type: Response, data: {joints: [0, -20, 0, 0, 110, 0]}}"]


def test_cancel_move_ends_running_and_queued_moves() -> None:
    sim = SimDriver()
    sim.open()
    ready(sim)
    t0 = sim.now
    sim.ask("{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}")
    sim.ask("{topic: Move, id: 2, data: {robot_name: robot1, target: place}}")
    sim.run(until=t0 + 0.1)
    assert sim.ask("{topic: CancelMove, id: 3, data: {robot_name: robot1}}") == [
        # a failed DelayedResponse keeps its seq (section 3.3)
        "{topic: Move, type: DelayedResponse, id: 1, error: {code: 2002, msg: CANCELED_BY_USER}, data: {seq: 2}}",
        "{topic: Move, type: DelayedResponse, id: 2, error: {code: 2002, msg: CANCELED_BY_USER}, data: {seq: 3}}",
        "{topic: CancelMove, type: Response, id: 3}",
    ]
    assert sim.run() == []
    q = sim.sim.joints("robot1", sim.now)
    assert -20 < q[1] < 30.14  # stopped where it was


def test_combined_move_feedback_per_segment_csv() -> None:
    sim = SimDriver()
    sim.open()
    ready(sim)
    t0 = sim.now
    assert sim.ask("{topic: SetResponseType, data: {response_type: csv}}") == ["SetResponseType,0"]
    assert sim.ask("{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick}, {target: home}]}}") == [
        "CombinedMove,0,2"]
    d1, d2 = move_time("home", "pick"), move_time("pick", "home")
    assert sim.run() == [
        (pytest.approx(t0 + d1), "CombinedMoveFeedback,0,0,2"),  # segment, then seq last (vendor client)
        (pytest.approx(t0 + d1 + d2), "CombinedMoveFeedback,0,1,2"),
        (pytest.approx(t0 + d1 + d2), "CombinedMoveResult,0,2"),
    ]
    assert sim.ask("{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick, speed: 7}]}}") == [
        "CombinedMove,2003"]


def test_formation_refusals_use_error_policy() -> None:
    sim = SimDriver()
    sim.open()
    cases = {
        "{topic: SetResponseType, id: 1, data: {response_type: json}}": "invalid_argument",
        "{topic: SetResponseType, id: 1}": "missing_argument",
        "{topic: Bogus, id: 1}": "unknown_topic",
        "{topic: GetMode, type: Query, id: 1}": "invalid_request_type",
    }
    for line, situation in cases.items():
        (reply,) = sim.ask(line)
        r = parse_reply(reply, SPEC)
        assert not hasattr(r, "rule"), reply
        assert r.code == SPEC.policy_code(situation), (line, reply)  # type: ignore[union-attr]
        assert r.kind is ReplyKind.RESPONSE  # type: ignore[union-attr]
    assert sim.ask("{topic: GetMode, id: 1, bogus: 1, data: {extra: 2}}") == [
        "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
    assert sim.ask("not yaml {") == ["{topic: Unknown, type: Response, error: {code: 2003, msg: ARGUMENTS_INVALID}}"]
    assert sim.ask("") == []
    # an empty line ended by LF or CR alone is as empty (a random-bytes test once found it crashing the server)
    assert sim.ask(b"\n\r{topic: GetMode, id: 2}\r\n") == [
        "{topic: GetMode, type: Response, id: 2, data: {mode: CONFIG}}"]


def test_oversize_closes_without_reply() -> None:
    sim = SimDriver()
    sim.open()
    sim.open(2)
    assert sim.ask("{topic: UserLog, data: {message: " + "x" * 2100 + "}}") == []
    assert [c.reason for c in sim.closes] == ["request-too-long"]
    assert sim.ask("{topic: GetMode}", conn=2) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    # a line without terminator that grows past the limit is dropped before it ends
    sim.open(3)
    sim.ask(b"{" + b"a" * 3000, conn=3)
    assert [c.conn for c in sim.closes] == [1, 3]


def test_set_ip_default_applies_to_later_connections_of_that_ip() -> None:
    sim = SimDriver()
    sim.open(1, "10.0.0.1")
    sim.ask("{topic: SetResponseType, data: {response_type: csv, set_ip_default: yes}}", 1)
    sim.ask("{topic: SetUnits, data: {length: m, set_ip_default: yes}}", 1)
    sim.open(2, "10.0.0.1")
    sim.open(3, "10.0.0.2")
    assert sim.ask("{topic: GetMode}", 2) == ["GetMode,0,CONFIG"]
    assert sim.ask("{topic: GetMode}", 3) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    sim.close(1)
    sim.close(2)
    sim.open(4, "10.0.0.1")  # the IP had no open connection left: defaults are gone
    assert sim.ask("{topic: GetMode}", 4) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]


def test_persisted_vs_session_settings_across_reload() -> None:
    sim = SimDriver()
    sim.open()
    sim.ask("{topic: LoadProject, data: {project_name: demo}}")
    sim.run()
    sim.ask("{topic: Connect}")
    sim.ask("{topic: CreateTarget, data: {robot_name: robot1, target_name: t1, joint_config: [1, 2, 3, 4, 5, 6]}}")
    sim.run()
    sim.ask("{topic: AddFrame, data: {frame_name: f1, pose: [1, 2, 3, 0, 0, 0]}}")
    sim.ask("{topic: SetObjectState, data: {object_name: gripper, state_name: closed}}")
    assert sim.ask("{topic: GetFrames}") == ["{topic: GetFrames, type: Response, data: {frames: [world, robot1, f1]}}"]
    sim.ask("{topic: LoadProject, data: {project_name: demo}}")
    sim.run()
    assert "t1" in sim.ask("{topic: GetTargets, data: {robot_name: robot1}}")[0]
    assert sim.ask("{topic: GetFrames}") == ["{topic: GetFrames, type: Response, data: {frames: [world, robot1]}}"]
    assert sim.ask("{topic: GetObjectStates}") == [
        "{topic: GetObjectStates, type: Response, data: {object_states: {gripper: closed}}}"]


@pytest.mark.parametrize("fault", list(Fault))
def test_every_fault_profile_constructs(fault: Fault) -> None:
    sim = SimDriver(faults=[fault])
    sim.open()
    assert sim.ask("{topic: GetMode, id: 1}") or fault is Fault.SLOW


def test_the_checker_names_each_refusal_of_the_simulator() -> None:
    # the simulator's replies and the checker's findings, in the order they come (line: of that direction)
    expect(
        SPEC,
        send("{topic: GetMode, id: 1}"),
        reply("{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"),
        send("{topic: LoadProject, id: 2, data: {project_name: nowhere}}"),
        reply("{topic: LoadProject, type: Response, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}}"),
        finding("RP212", line=2, in_message="PROJECT_NOT_FOUND"),
        send("{topic: EnterOperationMode, id: 3}"),
        reply("{topic: EnterOperationMode, type: Response, id: 3, error: {code: 2101, msg: NO_PROJECT_LOADED}}"),
        finding("RP212", line=3),
        finding("RP309", line=3, direction="client"),
        send("{topic: ClearFaults, id: 4, data: {reset_connection: maybe}}"),
        finding("RP113", line=4, in_message="'maybe'"),
        reply("{topic: ClearFaults, type: Response, id: 4, error: {code: 2003, msg: ARGUMENTS_INVALID}}"),
        finding("RP212", line=4),
        send("{topic: LoadProject, id: 5, data: {project_name: demo}}"),
        reply("{topic: LoadProject, type: Response, id: 5, data: {seq: 1}}"),
        reply("{topic: LoadProject, type: DelayedResponse, id: 5, data: {seq: 1}}"),
        send("{topic: EnterOperationMode, id: 6}"),
        reply("{topic: EnterOperationMode, type: Response, id: 6}"),
        send("{topic: UnloadProject, id: 7}"),
        reply("{topic: UnloadProject, type: Response, id: 7, error: {code: 2004, msg: SERVER_NOT_IN_CONFIG_MODE}}"),
        finding("RP212", line=8, direction="controller"),  # the reply's line; the request is client line 7
        finding("RP301", line=7, direction="client", in_message="OPERATION"),
        sim=SimDriver(),
    )
