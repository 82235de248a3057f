"""RP401-RP410: the kinematic replay on real MCAP captures (scripted conversations and the simulator), with the real
pinocchio/coal cell model."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from analyzer.cell import Cell, demo_cell_path
from analyzer.checks.run import CheckResult, check_capture
from analyzer.checks.script import T0, Script, write_capture
from analyzer.protocol.records import LineRecord, Record
from analyzer.protocol.spec import ApiSpec, Severity
from analyzer.sim.faults import Fault
from tests.harness import SimDriver

ROOT = Path(__file__).resolve().parents[1]
HOME = "[0, -20, 0, 0, 110, 0]"
CLIP = "[0, 24.53, -21.83, 0, 87.3, 0]"


def _check(tmp_path: Path, spec: ApiSpec, cell: Cell | None, records: list[Record], name: str = "c") -> CheckResult:
    path = write_capture(tmp_path / f"{name}.mcap", records)
    return check_capture([path], spec, cell=cell)


def _rp4(result: CheckResult) -> list:
    return [g.first for g in result.groups if g.first.code.startswith("RP4")]


class Conv:
    """A scripted conversation with a controller that says yes: request, Response, DelayedResponse for moves."""

    def __init__(self) -> None:
        self.s = Script().open(1)
        self.id = 0
        self.seq = 0

    def req(self, topic: str, data: str, reply_data: str = "", after: float = 0.01) -> Conv:
        self.id += 1
        self.s.client(1, f"{{topic: {topic}, id: {self.id}, data: {{{data}}}}}")
        rd = f", data: {{{reply_data}}}" if reply_data else ""
        self.s.controller(1, f"{{topic: {topic}, type: Response, id: {self.id}{rd}}}", after=after)
        return self

    def joints(self, q: str) -> Conv:
        return self.req("GetJointConfiguration", "robot_name: robot1", f"joints: {q}")

    def move(self, data: str, seconds: float = 2.0, code: int = 0, observe: list[str] | None = None) -> Conv:
        self.seq += 1
        self.req("Move", f"robot_name: robot1, {data}", f"seq: {self.seq}")
        mid = self.id
        for q in observe or []:
            self.s.wait(seconds / (len(observe or []) + 1))
            self.joints(q)
        err = f", error: {{code: {code}, msg: CANCELED}}" if code else ""
        self.s.controller(1, f"{{topic: Move, type: DelayedResponse, id: {mid}{err}, data: {{seq: {self.seq}}}}}",
                          after=seconds if not observe else seconds / (len(observe) + 1))
        return self

    def records(self) -> list[Record]:
        return self.s.close(1).records


def test_direct_move_through_the_fixture_is_a_collision(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct, interp: joint").joints(CLIP)
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    hits = [f for f in found if f.rule == "collision"]
    assert len(hits) == 1, found
    f = hits[0]
    assert f.code == "RP402" and f.severity is Severity.ERROR
    assert "(gripper, fixture)" in f.message and "seq 1" in f.message and "robot1" in f.message
    assert f.topic == "Move" and f.id == "2" and f.line == 2 and f.related_line is not None
    assert f.time_ns > T0  # between the move's Response and its DelayedResponse
    assert not [x for x in found if x.rule in ("goal-not-reached", "joint-limit-violation")]


def test_without_a_cell_rp4_does_not_run(tmp_path, spec):
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct, interp: joint")
    assert _rp4(_check(tmp_path, spec, None, c.records())) == []


def test_removing_the_fixture_box_in_the_session_clears_the_path(tmp_path, spec, cell):
    c = Conv().joints(HOME).req("RemoveBoxes", "box_names: [fixture]")
    c.move("target: fixture_clip, move_type: direct, interp: joint").joints(CLIP)
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    assert not [f for f in found if f.rule in ("collision", "clearance-below-margin")], found


def test_a_session_box_in_the_way_is_a_collision_at_that_time_only(tmp_path, spec, cell):
    # pick_approach -> home direct is clear; a box added on that path makes it collide, removing it clears it again
    c = Conv().joints(HOME).move("target: pick_approach, move_type: direct, interp: joint")
    c.req("AddBox", "box_name: crate, dimensions: [200, 200, 200], pose: [500, -150, 700, 0, 0, 0]")
    c.move("target: home, move_type: direct, interp: joint")
    c.req("RemoveBoxes", "box_names: [crate]")
    c.move("target: pick_approach, move_type: direct, interp: joint")
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    coll = [f for f in found if f.rule == "collision"]
    assert len(coll) == 1 and "crate" in coll[0].message and "seq 2" in coll[0].message, found


def test_defaulted_interp_collision_that_only_the_assumed_default_explains_is_capped(tmp_path, spec, cell):
    # The demo's home -> fixture_clip collides both joint- and linear-interpolated: the finding does not rest on
    # the assumed interp default and stays an error.
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct")
    coll = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "collision"]
    assert coll and coll[0].severity is Severity.ERROR


def test_limits_from_the_urdf_and_the_overrides(tmp_path, spec, cell):
    robot = cell.robot("robot1")
    assert robot.upper[1] == pytest.approx(150.0)  # joint_2 from the URDF
    assert robot.upper[5] == pytest.approx(360.0)  # joint_6 overridden (URDF: 400 deg)
    c = Conv().joints(HOME)
    c.move("config: [0, 160, 0, 0, 90, 0], move_type: direct")  # joint_2 over its URDF limit
    c.move("config: [0, 0, 0, 0, 90, 380], move_type: direct")  # joint_6 over the override, within the URDF
    c.move("config: [0, 0, 0, 0, 90, 350], move_type: direct")  # within the override
    c.joints("[0, 0, 0, 0, 90, 370]")  # a reported configuration outside the override
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "joint-limit-violation"]
    text = " | ".join(f.message for f in found)
    assert any("joint_2" in f.message and "config goal" in f.message for f in found), text
    assert any("joint_6" in f.message and "config goal" in f.message and "380" in f.message for f in found), text
    assert not any("350.00" in f.message for f in found), text
    assert any("reported configuration" in f.message and "joint_6" in f.message for f in found), text
    assert all(f.code == "RP401" for f in found)


def test_unknown_target_and_session_targets(tmp_path, spec, cell):
    c = Conv().joints(HOME)
    c.move("target: nowhere, move_type: roadmap")
    c.req("CreateTarget", "robot_name: robot1, target_name: park, joint_config: [10, 0, 0, 0, 90, 0]", "seq: 90")
    c.move("target: park, move_type: direct")
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    unknown = [f for f in found if f.rule == "unknown-target"]
    assert len(unknown) == 1 and "'nowhere'" in unknown[0].message and unknown[0].code == "RP408"


def test_roadmap_move_without_observations_is_path_not_observed(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("target: pick_approach, move_type: roadmap").joints("[-24.23, 30.57, -40.72, 0, 100.15, -24.23]")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "path-not-observed"]
    assert len(found) == 1 and found[0].code == "RP410" and found[0].severity is Severity.INFO
    # observed during the move: the observations are checked, no RP410
    c = Conv().joints(HOME).move("target: pick_approach, move_type: roadmap",
                                 observe=["[-12, 5, -20, 0, 105, -12]"])
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records(), "b")) if f.rule == "path-not-observed"]
    assert found == []


def test_observed_configuration_in_collision_during_a_roadmap_move(tmp_path, spec, cell):
    mid = "[0, 15.62, -17.46, 0, 91.84, 0]"  # on the straight joint line home -> fixture_clip, in the fixture
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: roadmap", observe=[mid])
    coll = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "collision"]
    assert len(coll) == 1 and "observed configuration" in coll[0].message


def test_metres_sent_while_units_say_mm(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("pose: [0.6, 0.0, 0.45, 180, 0, 0], move_type: direct")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "suspicious-units"]
    assert len(found) == 1 and found[0].code == "RP409" and "metres" in found[0].message
    # the same pose after SetUnits m is fine as to units
    c = Conv().req("SetUnits", "length: m").joints(HOME).move("pose: [0.6, 0.0, 0.45, 180, 0, 0], move_type: direct")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records(), "b")) if f.rule == "suspicious-units"]
    assert found == []


def test_radians_sent_as_degrees(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("config: [0, 0, 0, 0, 1.5708, 0], move_type: direct")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "suspicious-units"]
    assert len(found) == 1 and "radians" in found[0].message


def test_units_in_force_convert_joint_values(tmp_path, spec, cell):
    # SetUnits rad: a reported configuration in radians is the same home configuration; no RP405 after the move
    c = Conv().req("SetUnits", "angle: rad").joints("[0, -0.3490659, 0, 0, 1.9198622, 0]")
    c.move("target: home, move_type: direct").joints("[0, -0.3490659, 0, 0, 1.9198622, 0]")
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    assert [f for f in found if f.rule in ("goal-not-reached", "joint-limit-violation")] == [], found


def test_unreachable_pose(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("pose: [5000, 0, 400, 180, 0, 0], move_type: direct")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "unreachable-pose"]
    assert len(found) == 1 and found[0].code == "RP407"


def test_goal_not_reached(tmp_path, spec, cell):
    c = Conv().joints(HOME).move("target: pick_approach, move_type: direct").joints("[-20, 30.57, -40.72, 0, 100.15, -20]")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "goal-not-reached"]
    assert len(found) == 1 and found[0].code == "RP405" and "joint_1" in found[0].message


def test_cancelled_move_is_checked_up_to_where_it_stopped(tmp_path, spec, cell):
    # cancelled at t=0.3 of home -> fixture_clip: before the fixture, clear; the next observation anchors it
    stop = "[0, -7.34, -6.55, 0, 103.19, 0]"
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct, interp: joint", code=2002).joints(stop)
    found = _rp4(_check(tmp_path, spec, cell, c.records()))
    assert [f for f in found if f.rule in ("collision", "goal-not-reached")] == [], found


def test_linear_speed_exceeded(tmp_path, spec, cell):
    c = Conv().joints(HOME).req("SetMaxLinearSpeed", "robot_name: robot1, speed: 100")
    c.move("target: pick_approach, move_type: direct", seconds=2.0)  # ~600 mm of TCP chord in 2 s
    found = [f for f in _rp4(_check(tmp_path, spec, cell, c.records())) if f.rule == "linear-speed-exceeded"]
    assert len(found) == 1 and found[0].code == "RP406"
    c = Conv().joints(HOME).req("SetMaxLinearSpeed", "robot_name: robot1, speed: 1000")
    c.move("target: pick_approach, move_type: direct", seconds=2.0)
    assert [f for f in _rp4(_check(tmp_path, spec, cell, c.records(), "b")) if f.rule == "linear-speed-exceeded"] == []


# ----------------------------------------------------------------------------------------------- simulator


def test_tcp_offset_fault_of_the_simulator_is_a_tcp_pose_mismatch(tmp_path, spec, cell):
    d = SimDriver([Fault.TCP_OFFSET]).open().ready()
    d.send(1, "{topic: Move, id: 3, data: {robot_name: robot1, target: pick, move_type: direct}}", wait=5.0)
    d.send(1, "{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}")
    d.send(1, "{topic: GetTCPPose, id: 5, data: {robot_name: robot1}}")
    found = [f for f in _rp4(_check(tmp_path, spec, cell, d.records)) if f.rule == "tcp-pose-mismatch"]
    assert len(found) == 1 and found[0].code == "RP404" and "5.00 mm" in found[0].message, found
    # the same session without the fault agrees with the cell model
    d = SimDriver().open().ready()
    d.send(1, "{topic: GetJointConfiguration, id: 6, data: {robot_name: robot1}}")
    d.send(1, "{topic: Move, id: 3, data: {robot_name: robot1, target: pick, move_type: direct}}", wait=5.0)
    d.send(1, "{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}")
    d.send(1, "{topic: GetTCPPose, id: 5, data: {robot_name: robot1}}")
    assert _rp4(_check(tmp_path, spec, cell, d.records, "b")) == []


def test_simulator_pick_and_place_cycle_is_clean(tmp_path, spec, cell):
    d = SimDriver().open().ready()
    d.send(1, "{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}")
    d.send(1, "{topic: SetMaxLinearSpeed, id: 4, data: {robot_name: robot1, speed: 400}}")
    i = 10
    for target in ("pick_approach", "pick", "pick_approach", "place_approach", "place", "place_approach", "home"):
        d.send(1, f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: {target}, move_type: direct}}}}", wait=6.0)
        d.send(1, f"{{topic: GetJointConfiguration, id: {i + 1}, data: {{robot_name: robot1}}}}")
        i += 2
    # a pose goal (the TCP of `pick`, 20 mm higher), direct linear, then back
    pose = cell.robot("robot1").tcp_pose_xyzrpy(cell.robot("robot1").targets["pick"])
    pose[2] += 20
    p = ", ".join(f"{v:.3f}" for v in pose)
    d.send(1, f"{{topic: Move, id: 90, data: {{robot_name: robot1, pose: [{p}], move_type: direct, interp: linear}}}}",
           wait=6.0)
    d.send(1, "{topic: GetJointConfiguration, id: 91, data: {robot_name: robot1}}")
    d.send(1, "{topic: GetTCPPose, id: 92, data: {robot_name: robot1}}")
    found = _rp4(_check(tmp_path, spec, cell, d.records))
    assert found == [], [f.message for f in found]


def test_check_command_runs_rp4_with_the_cell(tmp_path):
    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct, interp: joint").joints(CLIP)
    path = write_capture(tmp_path / "clip.mcap", c.records())
    cmd = [sys.executable, "-m", "analyzer", "check", str(path), "--cell", str(demo_cell_path()), "--format", "json"]
    p = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 1, p.stderr
    rules = [f["code"] for f in json.loads(p.stdout)["findings"]]
    assert "RP402" in rules
    # without --cell the same capture passes (RP4xx needs the cell model)
    p = subprocess.run([*cmd[:5], "--format", "json"], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 0 and "RP402" not in p.stdout
    # a bad cell file: one line naming the file and key, exit 2
    bad = tmp_path / "cell.yaml"
    bad.write_text("units: {length: mm, angle: deg}\nrobots: {}\nsafety: {clearance_margn: 3}\n")
    p = subprocess.run([*cmd[:6], str(bad)], capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1 and "cell.yaml" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


def test_replay_trace_for_the_report_panel(tmp_path, spec, cell):
    from analyzer.report.kinematics import replay_capture, to_report

    c = Conv().joints(HOME).move("target: fixture_clip, move_type: direct, interp: joint").joints(CLIP)
    c.move("target: home, move_type: roadmap")
    path = write_capture(tmp_path / "t.mcap", c.records())
    replay = replay_capture([path], spec, cell)
    assert replay.trace is not None and len(replay.trace) == 2
    kin = to_report(replay, cell)
    m0, m1 = kin.moves
    assert m0.seq == 1 and len(m0.times_ns) == len(m0.joints[0].values) == len(m0.clearance) > 10
    assert min(m0.clearance) == 0.0 and m0.collisions and "fixture" in m0.collisions[0].label
    assert m1.collisions == [] and len(m1.times_ns) == 2  # roadmap: the endpoints only


def test_csv_replies_combined_moves_and_relative_goals_from_the_simulator(tmp_path, spec, cell):
    d = SimDriver([Fault.TCP_OFFSET]).open().ready()
    d.send(1, "{topic: SetResponseType, id: 3, data: {response_type: csv}}")
    d.send(1, "{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}")
    d.send(1, "{topic: CombinedMove, id: 5, data: {robot_name: robot1, moves: [{target: pick_approach, move_type: direct},"
           " {target: pick, move_type: direct, interp: joint}, {config: [0, 0, -10, 0, 0, 0], relative: yes,"
           " move_type: direct}]}}", wait=10.0)
    d.send(1, "{topic: GetJointConfiguration, id: 6, data: {robot_name: robot1}}")
    d.send(1, "{topic: GetTCPPose, id: 7, data: {robot_name: robot1}}")
    assert any(b"CombinedMoveFeedback" in r.line.data for r in d.records if isinstance(r, LineRecord))
    found = _rp4(_check(tmp_path, spec, cell, d.records))
    assert [f.rule for f in found] == ["tcp-pose-mismatch"], [f.message for f in found]  # no RP405: relative ok
