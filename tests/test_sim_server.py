"""The simulator over real loopback sockets: scripted conversations, fault profiles, concurrency, bad input."""

from __future__ import annotations

import asyncio
import os
import random
from collections.abc import Awaitable, Callable
from pathlib import Path

import pytest

from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import Reply, ReplyFormat, ReplyKind
from analyzer.protocol.parse import parse_reply
from analyzer.sim.faults import Fault
from analyzer.sim.server import SimServer, start_sim

SPEC = load_spec()
SPEEDUP = 20.0


class Client:
    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        self.r, self.w = reader, writer

    @classmethod
    async def connect(cls, server: SimServer) -> Client:
        r, w = await asyncio.open_connection(server.host, server.port)
        return cls(r, w)

    async def send(self, line: str) -> None:
        self.w.write(line.encode() + b"\r\n")
        await self.w.drain()

    async def line(self, timeout: float = 2.0) -> str:
        raw = await asyncio.wait_for(self.r.readline(), timeout)
        assert raw.endswith(b"\r\n"), raw
        return raw[:-2].decode()

    async def ask(self, line: str, n: int = 1) -> list[str]:
        await self.send(line)
        return [await self.line() for _ in range(n)]

    async def closed(self, timeout: float = 2.0) -> bool:
        try:
            data = await asyncio.wait_for(self.r.read(), timeout)
        except ConnectionResetError:
            return True
        return data == b""

    async def quiet(self, seconds: float = 0.15) -> bool:
        try:
            await asyncio.wait_for(self.r.readline(), seconds)
        except TimeoutError:
            return True
        return False

    def close(self) -> None:
        self.w.close()


def run(scenario: Callable[[SimServer], Awaitable[None]], *, faults: tuple[Fault, ...] = (),
        speedup: float = SPEEDUP, limit: float = 8.0) -> None:
    async def main() -> None:
        server = await start_sim(faults=faults, speedup=speedup)
        try:
            await asyncio.wait_for(scenario(server), limit)
        finally:
            await server.close()

    asyncio.run(main())


def reply(line: str) -> Reply:
    r = parse_reply(line, SPEC)
    assert isinstance(r, Reply), (line, r)
    return r


async def ready(c: Client, csv: bool = False) -> None:
    if csv:
        assert await c.ask("{topic: SetResponseType, data: {response_type: csv}}") == ["SetResponseType,0"]
    await c.send("{topic: LoadProject, id: 1, data: {project_name: demo}}")
    await c.line()
    await c.line()
    assert await c.ask("{topic: EnterOperationMode, id: 2}") == [
        "EnterOperationMode,0" if csv else "{topic: EnterOperationMode, type: Response, id: 2}"]


# ------------------------------------------------------------------------------------------ conversations


def test_commissioning_session_yaml() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: GetMode, id: 1}") == ["{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
        assert await c.ask("{topic: LoadProject, id: 2, data: {project_name: demo}}", 2) == [
            "{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}",
            "{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}",
        ]
        # no DelayedResponse: the vendor client expects none for EnterOperationMode
        assert await c.ask("{topic: EnterOperationMode, id: 3}") == ["{topic: EnterOperationMode, type: Response, id: 3}"]
        assert await c.ask("{topic: AcquireControl, id: 4, data: {robot_name: robot1}}") == [
            "{topic: AcquireControl, type: Response, id: 4}"]
        assert await c.ask("{topic: Move, id: 5, data: {robot_name: robot1, target: pick}}") == [
            "{topic: Move, type: Response, id: 5, data: {seq: 2}}"]
        assert await c.ask("{topic: Move, id: 6, data: {robot_name: robot1, target: place}}") == [
            "{topic: Move, type: Response, id: 6, data: {seq: 3}}"]
        assert await c.line() == "{topic: Move, type: DelayedResponse, id: 5, data: {seq: 2}}"
        assert await c.line() == "{topic: Move, type: DelayedResponse, id: 6, data: {seq: 3}}"
        (pose,) = await c.ask("{topic: GetTCPPose, id: 7, data: {robot_name: robot1}}")
        assert pose.startswith("{topic: GetTCPPose, type: Response, id: 7, data: {pose: [")
        assert await c.ask("{topic: EnterConfigurationMode, id: 8}") == [
            "{topic: EnterConfigurationMode, type: Response, id: 8}"]
        assert await c.ask("{topic: GetMode, id: 9}") == ["{topic: GetMode, type: Response, id: 9, data: {mode: CONFIG}}"]
        c.close()

    run(scenario)


def test_commissioning_session_csv_with_queue_and_cancel() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        await ready(c, csv=True)
        assert await c.ask("{topic: GetMode}") == ["GetMode,0,OPERATION"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: pick}}") == ["Move,0,2"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: place}}") == ["Move,0,3"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, config: [0, 0, 0, 0, 90, 0]}}") == ["Move,0,4"]
        assert await c.ask("{topic: CancelMove, data: {robot_name: robot1}}", 4) == [  # failed DelayedResponses keep seq
            "MoveResult,2002,2", "MoveResult,2002,3", "MoveResult,2002,4", "CancelMove,0"]
        (joints,) = await c.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}")
        assert joints.startswith("GetJointConfiguration,0,") and len(joints.split(",")) == 8
        assert await c.ask("{topic: GetUnits}") == ["GetUnits,0,mm,deg"]
        assert await c.ask("{topic: GetTargets, data: {robot_name: robot1}}") == [
            "GetTargets,0,home,pick_approach,pick,place_approach,place,fixture_clip"]
        assert await c.ask("{topic: Move, data: {robot_name: null, target: pick}}") == ["Move,3101"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: ~}}") == ["Move,3102"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: pick, speed: 2}}") == ["Move,2003"]
        assert await c.ask("{topic: EnterConfigurationMode}") == ["EnterConfigurationMode,0"]
        c.close()

    run(scenario, speedup=2.0)


def test_robots_and_control() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}") == [
            "{topic: GetJointConfiguration, type: Response, error: {code: 2101, msg: NO_PROJECT_LOADED}}"]
        await c.send("{topic: LoadProject, data: {project_name: demo}}")
        await c.line()
        await c.line()
        assert await c.ask("{topic: GetJointConfiguration, data: {robot_name: robot1}}") == [
            "{topic: GetJointConfiguration, type: Response, error: {code: 2102, msg: ROBOT_NOT_CONNECTED}}"]
        assert await c.ask("{topic: Connect}") == ["{topic: Connect, type: Response}"]
        assert await c.ask("{topic: GetJointConfiguration, data: {robot_name: robot1, with_joint_names: yes}}") == [
            "{topic: GetJointConfiguration, type: Response, data: {joints: {joint_1: 0, joint_2: -20, joint_3: 0, "
            "joint_4: 0, joint_5: 110, joint_6: 0}}}"]
        assert await c.ask("{topic: SetRobotPreset, data: {robot_name: robot1, preset_name: heavy}}") == [
            "{topic: SetRobotPreset, type: Response, error: {code: 3103, msg: PRESET_NOT_FOUND}}"]
        assert await c.ask("{topic: SetRobotPreset, data: {robot_name: robot1, preset_name: slow}}") == [
            "{topic: SetRobotPreset, type: Response}"]
        assert await c.ask("{topic: GetRobotPresets, data: {robot_name: robot1}}") == [
            "{topic: GetRobotPresets, type: Response, data: {active_preset: slow, presets: [default, slow]}}"]
        assert await c.ask("{topic: SetMaxLinearSpeed, data: {robot_name: robot1, speed: 250}}") == [
            "{topic: SetMaxLinearSpeed, type: Response}"]
        assert await c.ask("{topic: SetInterruptBehavior, data: {robot_name: robot1, timeout: 2}}") == [
            "{topic: SetInterruptBehavior, type: Response}"]
        assert await c.ask("{topic: SetAlternateLocation, data: {robot_name: robot1, target: nope}}") == [
            "{topic: SetAlternateLocation, type: Response, error: {code: 3102, msg: TARGET_NOT_FOUND}}"]
        assert await c.ask("{topic: SetAlternateLocation, data: {robot_name: robot1, target: home}}") == [
            "{topic: SetAlternateLocation, type: Response}"]
        assert await c.ask("{topic: AcquireControl, data: {robot_name: robot1}}") == [
            "{topic: AcquireControl, type: Response, error: {code: 2001, msg: SERVER_NOT_IN_OPERATION_MODE}}"]
        assert await c.ask("{topic: EnterOperationMode}") == ["{topic: EnterOperationMode, type: Response}"]
        assert await c.ask("{topic: ReleaseControl, data: {robot_name: robot1}}") == ["{topic: ReleaseControl, type: Response}"]
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: pick}}") == [
            "{topic: Move, type: Response, error: {code: 2103, msg: ROBOT_NOT_IN_CONTROL}}"]
        assert await c.ask("{topic: AcquireControl, data: {robot_name: robot1}}") == ["{topic: AcquireControl, type: Response}"]
        assert await c.ask("{topic: Move, data: {robot_name: robot2, target: pick}}") == [
            "{topic: Move, type: Response, error: {code: 3101, msg: ROBOT_NOT_FOUND}}"]
        assert await c.ask("{topic: EnterConfigurationMode}") == ["{topic: EnterConfigurationMode, type: Response}"]
        assert await c.ask("{topic: DeactivateRobot, data: {robot_name: robot1}}") == ["{topic: DeactivateRobot, type: Response}"]
        assert await c.ask("{topic: ActivateRobots, data: {robot_names: [robot1]}}") == ["{topic: ActivateRobots, type: Response}"]
        c.close()

    run(scenario)


def test_targets_and_scene() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        await c.send("{topic: LoadProject, data: {project_name: demo}}")
        await c.line()
        await c.line()
        # CreateTarget needs the robot connected, in CONFIG (the vendor client's precondition)
        assert await c.ask("{topic: Connect, data: {}}") == ["{topic: Connect, type: Response}"]
        assert await c.ask("{topic: CreateTarget, data: {robot_name: robot1, target_name: t1, "
                           "joint_config: [0, 0, 0, 0, 90, 0]}}", 2) == [
            "{topic: CreateTarget, type: Response, data: {seq: 2}}",
            "{topic: CreateTarget, type: DelayedResponse, data: {seq: 2}}"]
        assert await c.ask("{topic: CreateTarget, data: {robot_name: robot1, target_name: t1, "
                           "joint_config: [0, 0, 0, 0, 90, 0]}}") == [
            "{topic: CreateTarget, type: Response, error: {code: 3111, msg: NAME_ALREADY_EXISTS}}"]
        assert await c.ask("{topic: CreateTarget, data: {robot_name: robot1, target_name: t2, "
                           "pose: [474.4015, 0, 1104.4969, 180, 0, 180]}}", 2) == [
            "{topic: CreateTarget, type: Response, data: {seq: 3}}",
            "{topic: CreateTarget, type: DelayedResponse, data: {seq: 3}}"]
        assert await c.ask("{topic: RenameTarget, data: {robot_name: robot1, target_name: t1, new_name: t3}}") == [
            "{topic: RenameTarget, type: Response}"]
        assert await c.ask("{topic: AddConnection, data: {robot_name: robot1, from_target: t3, to_target: home}}",
                           2) == ["{topic: AddConnection, type: Response, data: {seq: 4}}",
                                  "{topic: AddConnection, type: DelayedResponse, data: {seq: 4}}"]
        assert await c.ask("{topic: RemoveConnection, data: {robot_name: robot1, from_target: t3, to_target: pick}}") == [
            "{topic: RemoveConnection, type: Response, error: {code: 3108, msg: CONNECTION_NOT_FOUND}}"]
        assert await c.ask("{topic: RemoveTarget, data: {robot_name: robot1, target_name: t2}}") == [
            "{topic: RemoveTarget, type: Response}"]
        assert await c.ask("{topic: GetTargets, data: {robot_name: robot1}}") == [
            "{topic: GetTargets, type: Response, data: {targets: [home, pick_approach, pick, place_approach, place, "
            "fixture_clip, t3]}}"]
        assert await c.ask("{topic: AddFrame, data: {frame_name: f1, pose: [100, 0, 0, 0, 0, 0]}}") == [
            "{topic: AddFrame, type: Response}"]
        assert await c.ask("{topic: AddBox, data: {box_name: b1, dimensions: [10, 10, 10], parent_frame: f9}}") == [
            "{topic: AddBox, type: Response, error: {code: 3104, msg: FRAME_NOT_FOUND}}"]
        assert await c.ask("{topic: AddBox, data: {box_name: b1, dimensions: [10, 10, 10], parent_frame: f1}}") == [
            "{topic: AddBox, type: Response}"]
        assert await c.ask("{topic: AddObject, data: {object_name: o1, model_name: teapot}}") == [
            "{topic: AddObject, type: Response, error: {code: 3110, msg: MODEL_NOT_FOUND}}"]
        assert await c.ask("{topic: AddObject, data: {object_name: o1, model_name: fixture}}") == [
            "{topic: AddObject, type: Response}"]
        assert await c.ask("{topic: Reparent, data: {child_name: o1, parent_name: b1}}") == [
            "{topic: Reparent, type: Response}"]
        assert await c.ask("{topic: RemoveBoxes, data: {box_names: [b1, b2]}}") == [
            "{topic: RemoveBoxes, type: Response, error: {code: 3105, msg: BOX_NOT_FOUND}}"]
        assert await c.ask("{topic: GetStatefulObjects}") == [
            "{topic: GetStatefulObjects, type: Response, data: {objects: [gripper]}}"]
        assert await c.ask("{topic: SetWorkcellState, data: {object_states: {gripper: closed}}}") == [
            "{topic: SetWorkcellState, type: Response}"]
        assert await c.ask("{topic: SetResponseType, data: {response_type: csv}}") == ["SetResponseType,0"]
        assert await c.ask("{topic: GetObjectStates}") == ["GetObjectStates,0,gripper,closed"]
        assert await c.ask("{topic: GetFrames}") == ["GetFrames,0,world,robot1,f1"]
        assert await c.ask("{topic: SetObjectState, data: {object_name: gripper, state_name: melted}}") == [
            "SetObjectState,3107"]
        c.close()

    run(scenario)


def test_units_and_ip_default_over_sockets() -> None:
    async def scenario(s: SimServer) -> None:
        a = await Client.connect(s)
        assert await a.ask("{topic: SetResponseType, data: {response_type: csv, set_ip_default: yes}}") == [
            "SetResponseType,0"]
        assert await a.ask("{topic: SetUnits, data: {length: m, angle: rad}}") == ["SetUnits,0"]
        await a.send("{topic: LoadProject, data: {project_name: demo}}")
        await a.line()
        await a.line()
        assert await a.ask("{topic: GetUnits}") == ["GetUnits,0,m,rad"]
        b = await Client.connect(s)  # same IP while a is open: CSV, but units are per connection
        assert await b.ask("{topic: GetUnits}") == ["GetUnits,0,mm,deg"]
        await a.send("{topic: Connect}")
        await a.line()
        (pa,) = await a.ask("{topic: GetTCPPose, data: {robot_name: robot1}}")
        (pb,) = await b.ask("{topic: GetTCPPose, data: {robot_name: robot1}}")
        assert float(pa.split(",")[2]) == pytest.approx(float(pb.split(",")[2]) / 1000, abs=1e-3)
        assert float(pa.split(",")[5]) == pytest.approx(3.1416, abs=1e-3)
        a.close()
        b.close()
        for _ in range(100):
            if not s.state.conns:
                break
            await asyncio.sleep(0.01)
        d = await Client.connect(s)
        assert await d.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
        d.close()

    run(scenario)


# ------------------------------------------------------------------------------------------ fault profiles


def test_fault_drop_delayed() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: LoadProject, id: 1, data: {project_name: demo}}") == [
            "{topic: LoadProject, type: Response, id: 1, data: {seq: 1}}"]
        assert await c.quiet(0.3)

    run(scenario, faults=(Fault.DROP_DELAYED,))


def test_fault_wrong_id() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: GetMode, id: 7}") == ["{topic: GetMode, type: Response, id: 1007, data: {mode: CONFIG}}"]
        assert await c.ask("{topic: GetMode, id: abc}") == ["{topic: GetMode, type: Response, id: abc_x, data: {mode: CONFIG}}"]

    run(scenario, faults=(Fault.WRONG_ID,))


def test_fault_duplicate_seq() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        await ready(c)
        a = reply((await c.ask("{topic: Move, data: {robot_name: robot1, target: pick}}"))[0])
        b = reply((await c.ask("{topic: Move, data: {robot_name: robot1, target: home}}"))[0])
        # LoadProject seq 1; every second seq is a repeat: the first Move reuses 1 (EnterOperationMode announces none)
        assert [a.seq, b.seq] == [1, 2]

    run(scenario, faults=(Fault.DUPLICATE_SEQ,))


def test_fault_yaml_in_csv_mode() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: SetResponseType, data: {response_type: csv}}") == [
            "{topic: SetResponseType, type: Response}"]
        assert await c.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]

    run(scenario, faults=(Fault.YAML_IN_CSV_MODE,))


def test_fault_accept_in_wrong_mode() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: CancelMove, id: 2, data: {robot_name: robot1}}") == [
            "{topic: CancelMove, type: Response, id: 2}"]
        assert await c.ask("{topic: Move, id: 3, data: {robot_name: robot1, target: pick}}", 2) == [
            "{topic: Move, type: Response, id: 3, data: {seq: 1}}",
            "{topic: Move, type: DelayedResponse, id: 3, data: {seq: 1}}"]
        assert await c.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]

    run(scenario, faults=(Fault.ACCEPT_IN_WRONG_MODE,))


def test_fault_tcp_offset() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        await ready(c)
        assert await c.ask("{topic: GetTCPPose, data: {robot_name: robot1}}") == [
            "{topic: GetTCPPose, type: Response, data: {pose: [479.4015, 0, 1104.4969, 180, 0, 180]}}"]

    run(scenario, faults=(Fault.TCP_OFFSET,))


def test_fault_slow() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        loop = asyncio.get_running_loop()
        t0 = loop.time()
        assert await c.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: CONFIG}}"]
        assert loop.time() - t0 >= 0.5 / 2.0 - 0.01

    run(scenario, faults=(Fault.SLOW,), speedup=2.0)


def test_fault_reset_mid_move() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        await ready(c)
        assert await c.ask("{topic: Move, data: {robot_name: robot1, target: pick}}") == [
            "{topic: Move, type: Response, data: {seq: 2}}"]
        assert await c.closed()
        other = await Client.connect(s)
        assert await other.ask("{topic: GetMode}") == ["{topic: GetMode, type: Response, data: {mode: OPERATION}}"]

    run(scenario, faults=(Fault.RESET_MID_MOVE,), speedup=4.0)


def test_faults_combine() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: SetResponseType, id: 1, data: {response_type: csv}}") == [
            "{topic: SetResponseType, type: Response, id: 1001}"]

    run(scenario, faults=(Fault.WRONG_ID, Fault.YAML_IN_CSV_MODE))


# ------------------------------------------------------------------------------------------ load and bad input


def test_fifty_concurrent_sessions_do_not_interfere() -> None:
    async def session(s: SimServer, i: int) -> list[int]:
        c = await Client.connect(s)
        csv = i % 2 == 1
        if csv:
            assert await c.ask(f"{{topic: SetResponseType, id: {i}, data: {{response_type: csv}}}}") == ["SetResponseType,0"]
        length = ["mm", "m", "cm", "in", "ft"][i % 5]
        await c.ask(f"{{topic: SetUnits, id: {i}, data: {{length: {length}}}}}")
        (units,) = await c.ask(f"{{topic: GetUnits, id: {i}}}")
        assert reply(units).data["length"] == length
        (mode,) = await c.ask(f"{{topic: GetMode, id: {i}}}")
        assert reply(mode).data["mode"] == "OPERATION"
        (resp,) = await c.ask(f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: "
                              f"{'pick' if i % 2 else 'home'}}}}}")
        r = reply(resp)
        assert r.code == 0 and r.seq is not None
        if not csv:
            assert r.id == str(i)
        # the move may end before or after the query's answer (moves of other sessions queue before it)
        two = [reply(x) for x in await c.ask(f"{{topic: GetTargets, id: {i}, data: {{robot_name: robot1}}}}", 2)]
        (targets,) = [x for x in two if x.kind is ReplyKind.RESPONSE]
        (done,) = [x for x in two if x.kind is not ReplyKind.RESPONSE]
        assert targets.format is (ReplyFormat.CSV if csv else ReplyFormat.YAML)
        assert targets.topic == "GetTargets"
        assert done.kind is ReplyKind.DELAYED and done.seq == r.seq and done.code == 0
        if not csv:
            assert done.id == str(i)
        assert await c.quiet(0.05)
        c.close()
        return [r.seq]

    async def scenario(s: SimServer) -> None:
        setup = await Client.connect(s)
        await ready(setup)
        seqs = await asyncio.gather(*(session(s, i) for i in range(50)))
        flat = [x for xs in seqs for x in xs]
        assert len(set(flat)) == 50

    run(scenario, speedup=200.0, limit=15.0)


def test_garbage_and_oversize_close_only_that_connection() -> None:
    async def scenario(s: SimServer) -> None:
        good = await Client.connect(s)
        bad = await Client.connect(s)
        rng = random.Random(3)
        for _ in range(30):
            junk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 200))).replace(b"\n", b"").replace(b"\r", b"")
            bad.w.write(junk + b"\r\n")
        bad.w.write(os.urandom(10) + b"\r\n")
        await bad.w.drain()
        assert await bad.ask("{topic: GetMode, id: 99}") != []
        big = await Client.connect(s)
        await big.send("{topic: UserLog, data: {message: " + "x" * 2100 + "}}")
        assert await big.closed()
        huge = await Client.connect(s)
        huge.w.write(b"x" * 100_000)
        assert await huge.closed()
        assert await good.ask("{topic: GetMode, id: 1}") == ["{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"]
        # the junk connection still answers every line it sent; its last line is GetMode's
        lines: list[str] = []
        while not lines or "id: 99" not in lines[-1]:
            lines.append(await bad.line())
        assert all(reply(x).code == SPEC.policy_code("invalid_argument") for x in lines[:-1] if "GetMode" not in x)

    run(scenario)


def test_shutdown_stops_the_server() -> None:
    async def scenario(s: SimServer) -> None:
        c = await Client.connect(s)
        assert await c.ask("{topic: Shutdown}") == ["{topic: Shutdown, type: Response}"]
        assert await c.closed()
        await asyncio.wait_for(s.wait_stopped(), 2)

    run(scenario)



def test_sim_refuses_a_bad_cell_in_one_line(tmp_path: Path) -> None:
    """A misread cell must not be simulated: the error names the file and key, and the sim never listens."""
    import subprocess
    import sys

    bad = tmp_path / "cell.yaml"
    bad.write_text("robots:\n  r1: {urdf: nope.urdf}\n")
    r = subprocess.run([sys.executable, "-m", "analyzer", "sim", "--listen", "127.0.0.1:0", "--cell", str(bad)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "cell.yaml" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
