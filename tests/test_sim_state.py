"""The sans-IO ControllerState driven with a fake clock: no sockets, exact reply lines and times."""

from __future__ import annotations

from typing import Any

import pytest

from analyzer.protocol.messages import Reply, ReplyKind
from analyzer.protocol.parse import parse_reply
from analyzer.protocol.spec import load_spec
from analyzer.sim.faults import Fault
from analyzer.sim.state import Close, ControllerState, Send, Stop

SPEC = load_spec()


class Sim:
    """Fake-clock harness: `send` returns what is due at once; `run` advances time and collects the rest."""

    def __init__(self, **kw: Any) -> None:
        self.s = ControllerState(**kw)
        self.t = 0.0
        self.log: list[tuple[float, int, str]] = []
        self.closed: list[Close] = []

    def _take(self, out: list[Any]) -> list[str]:
        lines = []
        for ev in out:
            if isinstance(ev, Send):
                line = ev.data.decode()
                assert line.endswith("\r\n")
                self.log.append((self.t, ev.conn, line[:-2]))
                lines.append(line[:-2])
            elif isinstance(ev, Close):
                self.closed.append(ev)
                self.s.close(ev.conn, self.t)
            elif isinstance(ev, Stop):
                self.closed.append(Close(-1, "stop"))
        return lines

    def open(self, conn: int = 1, ip: str = "10.0.0.1") -> None:
        self._take(self.s.open(conn, (ip, 40000 + conn), self.t))

    def send(self, line: str, conn: int = 1) -> list[str]:
        return self._take(self.s.receive(conn, line.encode() + b"\r\n", self.t))

    def run(self, until: float | None = None) -> list[tuple[float, str]]:
        """Advance to `until` (or until nothing is pending); (time, line) of everything sent meanwhile."""
        got = []
        while True:
            d = self.s.next_deadline()
            if d is None or (until is not None and d > until):
                break
            self.t = max(self.t, d)
            for line in self._take(self.s.poll(self.t)):
                got.append((self.t, line))
        if until is not None:
            self.t = until
        return got

    def ready(self) -> None:
        """Demo project loaded, OPERATION mode."""
        self.send("{topic: LoadProject, data: {project_name: demo}}")
        self.run()
        self.send("{topic: EnterOperationMode}")
        self.run()
        assert self.send("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: OPERATION}}"]


def move_time(a: str, b: str, speed: float = 1.0, speedup: float = 1.0) -> float:
    from analyzer.cell import load_cell

    r = load_cell().robot("robot1")
    assert r.velocity is not None
    return float(max(abs(r.targets[b] - r.targets[a]) / (r.velocity * speed))) / speedup


def test_project_and_mode_lifecycle() -> None:
    sim = Sim()
    sim.open()
    assert sim.send("{topic: GetMode, id: 1}") == ["{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
    assert sim.send("{topic: LoadProject, id: 2, data: {project_name: nowhere}}") == [
        "{topic: LoadProject, type: Response, id: 2, error: {code: 3002, msg: PROJECT_NOT_FOUND}}"]
    assert sim.send("{topic: EnterOperationMode, id: 3}") == [
        "{topic: EnterOperationMode, type: Response, id: 3, error: {code: 2101, msg: NO_PROJECT_LOADED}}"]
    assert sim.send("{topic: loadproject, id: 4, data: {project_name: demo}}") == [
        "{topic: LoadProject, type: Response, id: 4, data: {seq: 1}}"]
    assert sim.send("{topic: LoadProject, id: 5, data: {project_name: demo}}") == [
        "{topic: LoadProject, type: Response, id: 5, error: {code: 3004, msg: PROJECT_LOAD_IN_PROGRESS}}"]
    assert sim.run() == [(pytest.approx(0.2), "{topic: LoadProject, type: DelayedResponse, id: 4, data: {seq: 1}}")]
    # no DelayedResponse (the vendor client expects none): the mode changes with the Response
    assert sim.send("{topic: EnterOperationMode, id: 6}") == ["{topic: EnterOperationMode, type: Response, id: 6}"]
    assert sim.run() == []
    assert sim.send("{topic: GetMode, id: 8}") == ["{topic: GetMode, type: Response, id: 8, data: {mode: OPERATION}}"]
    assert sim.send("{topic: UnloadProject, id: 9}") == [
        "{topic: UnloadProject, type: Response, id: 9, error: {code: 2004, msg: SERVER_NOT_IN_CONFIG_MODE}}"]
    assert sim.send("{topic: EnterConfigurationMode, id: 10}") == ["{topic: EnterConfigurationMode, type: Response, id: 10}"]
    assert sim.send("{topic: UnloadProject, id: 11}") == ["{topic: UnloadProject, type: Response, id: 11}"]
    assert sim.send("{topic: GetLoadedProject}") == ["{topic: GetLoadedProject, type: Response, data: {project_name: ''}}"]


def test_faults_and_clear_faults() -> None:
    sim = Sim()
    sim.open()
    sim.ready()
    sim.s.inject_fault(sim.t)
    assert sim.send("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: FAULT}}"]
    assert sim.send("{topic: Move, data: {robot_name: robot1, target: pick}}") == [
        "{topic: Move, type: Response, error: {code: 2104, msg: SERVER_IN_FAULT_MODE}}"]
    assert sim.send("{topic: ClearFaults, data: {reset_connection: maybe}}") == [
        "{topic: ClearFaults, type: Response, error: {code: 2003, msg: ARGUMENTS_INVALID}}"]
    assert sim.send("{topic: ClearFaults}") == ["{topic: ClearFaults, type: Response}"]
    assert sim.send("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    assert sim.send("{topic: GetJointConfiguration, data: {robot_name: robot1}}")[0].startswith(
        "{topic: GetJointConfiguration, type: Response, data: {joints: [0, -20,")  # reset_connection reconnected


def test_move_timing_queue_and_positions() -> None:
    sim = Sim()
    sim.open()
    sim.ready()
    t0 = sim.t
    assert sim.send("{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}") == [
        "{topic: Move, type: Response, id: 1, data: {seq: 2}}"]
    assert sim.send("{topic: Move, id: 2, data: {robot_name: robot1, target: home, speed: 0.5}}") == [
        "{topic: Move, type: Response, id: 2, data: {seq: 3}}"]
    d1 = move_time("home", "pick")
    d2 = move_time("pick", "home", 0.5)
    mid = sim.run(until=t0 + d1 / 2)
    assert mid == []
    joints = parse_reply(sim.send("{topic: GetJointConfiguration, data: {robot_name: robot1}}")[0], SPEC)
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
    assert sim.send("{topic: GetJointConfiguration, data: {robot_name: robot1}}") == [
        "{topic: GetJointConfiguration, type: Response, data: {joints: [0, -20, 0, 0, 110, 0]}}"]


def test_cancel_move_ends_running_and_queued_moves() -> None:
    sim = Sim()
    sim.open()
    sim.ready()
    t0 = sim.t
    sim.send("{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}")
    sim.send("{topic: Move, id: 2, data: {robot_name: robot1, target: place}}")
    sim.run(until=t0 + 0.1)
    assert sim.send("{topic: CancelMove, id: 3, data: {robot_name: robot1}}") == [
        # a failed DelayedResponse keeps its seq (section 3.3)
        "{topic: Move, type: DelayedResponse, id: 1, error: {code: 2002, msg: CANCELED_BY_USER}, data: {seq: 2}}",
        "{topic: Move, type: DelayedResponse, id: 2, error: {code: 2002, msg: CANCELED_BY_USER}, data: {seq: 3}}",
        "{topic: CancelMove, type: Response, id: 3}",
    ]
    assert sim.run() == []
    q = sim.s.joints("robot1", sim.t)
    assert -20 < q[1] < 30.14  # stopped where it was


def test_combined_move_feedback_per_segment_csv() -> None:
    sim = Sim()
    sim.open()
    sim.ready()
    t0 = sim.t
    assert sim.send("{topic: SetResponseType, data: {response_type: csv}}") == ["SetResponseType,0"]
    assert sim.send("{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick}, {target: home}]}}") == [
        "CombinedMove,0,2"]
    d1, d2 = move_time("home", "pick"), move_time("pick", "home")
    assert sim.run() == [
        (pytest.approx(t0 + d1), "CombinedMoveFeedback,0,0,2"),  # segment, then seq last (vendor client)
        (pytest.approx(t0 + d1 + d2), "CombinedMoveFeedback,0,1,2"),
        (pytest.approx(t0 + d1 + d2), "CombinedMoveResult,0,2"),
    ]
    assert sim.send("{topic: CombinedMove, data: {robot_name: robot1, moves: [{target: pick, speed: 7}]}}") == [
        "CombinedMove,2003"]


def test_formation_refusals_use_error_policy() -> None:
    sim = Sim()
    sim.open()
    cases = {
        "{topic: SetResponseType, id: 1, data: {response_type: json}}": "invalid_argument",
        "{topic: SetResponseType, id: 1}": "missing_argument",
        "{topic: Bogus, id: 1}": "unknown_topic",
        "{topic: GetMode, type: Query, id: 1}": "invalid_request_type",
    }
    for line, situation in cases.items():
        (reply,) = sim.send(line)
        r = parse_reply(reply, SPEC)
        assert not hasattr(r, "rule"), reply
        assert r.code == SPEC.policy_code(situation), (line, reply)  # type: ignore[union-attr]
        assert r.kind is ReplyKind.RESPONSE  # type: ignore[union-attr]
    assert sim.send("{topic: GetMode, id: 1, bogus: 1, data: {extra: 2}}") == [
        "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
    assert sim.send("not yaml {") == ["{topic: Unknown, type: Response, error: {code: 2003, msg: ARGUMENTS_INVALID}}"]
    assert sim.send("") == []


def test_oversize_closes_without_reply() -> None:
    sim = Sim()
    sim.open()
    sim.open(2)
    assert sim.send("{topic: UserLog, data: {message: " + "x" * 2100 + "}}") == []
    assert [c.reason for c in sim.closed] == ["request-too-long"]
    assert sim.send("{topic: GetMode}", conn=2) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    # a line without terminator that grows past the limit is dropped before it ends
    sim.open(3)
    sim._take(sim.s.receive(3, b"{" + b"a" * 3000, sim.t))
    assert [c.conn for c in sim.closed] == [1, 3]


def test_set_ip_default_applies_to_later_connections_of_that_ip() -> None:
    sim = Sim()
    sim.open(1, "10.0.0.1")
    sim.send("{topic: SetResponseType, data: {response_type: csv, set_ip_default: yes}}", 1)
    sim.send("{topic: SetUnits, data: {length: m, set_ip_default: yes}}", 1)
    sim.open(2, "10.0.0.1")
    sim.open(3, "10.0.0.2")
    assert sim.send("{topic: GetMode}", 2) == ["GetMode,0,CONFIG"]
    assert sim.send("{topic: GetMode}", 3) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
    sim.s.close(1, sim.t)
    sim.s.close(2, sim.t)
    sim.open(4, "10.0.0.1")  # the IP had no open connection left: defaults are gone
    assert sim.send("{topic: GetMode}", 4) == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]


def test_persisted_vs_session_settings_across_reload() -> None:
    sim = Sim()
    sim.open()
    sim.send("{topic: LoadProject, data: {project_name: demo}}")
    sim.run()
    sim.send("{topic: Connect}")
    sim.send("{topic: CreateTarget, data: {robot_name: robot1, target_name: t1, joint_config: [1, 2, 3, 4, 5, 6]}}")
    sim.run()
    sim.send("{topic: AddFrame, data: {frame_name: f1, pose: [1, 2, 3, 0, 0, 0]}}")
    sim.send("{topic: SetObjectState, data: {object_name: gripper, state_name: closed}}")
    assert sim.send("{topic: GetFrames}") == ["{topic: GetFrames, type: Response, data: {frames: [world, robot1, f1]}}"]
    sim.send("{topic: LoadProject, data: {project_name: demo}}")
    sim.run()
    assert "t1" in sim.send("{topic: GetTargets, data: {robot_name: robot1}}")[0]
    assert sim.send("{topic: GetFrames}") == ["{topic: GetFrames, type: Response, data: {frames: [world, robot1]}}"]
    assert sim.send("{topic: GetObjectStates}") == [
        "{topic: GetObjectStates, type: Response, data: {object_states: {gripper: closed}}}"]


@pytest.mark.parametrize("fault", list(Fault))
def test_every_fault_profile_constructs(fault: Fault) -> None:
    sim = Sim(faults=[fault])
    sim.open()
    assert sim.send("{topic: GetMode, id: 1}") or fault is Fault.SLOW
