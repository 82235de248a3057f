"""Cell model: FK by hand, demo collisions, limits, validation messages, IK, batch vs single checks."""

from __future__ import annotations

import itertools
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from analyzer.cell import (
    CellError,
    CollisionChecker,
    demo_cell_path,
    interpolate_joint,
    interpolate_linear,
    load_cell,
    xyzrpy_to_matrix,
)
from analyzer.cell.units import ANGLE_DEG, LENGTH_MM, Units

DEMO_DIR = demo_cell_path().parent
FLANGE_TO_TCP = 180.0  # cell.yaml tcp: [0, 0, 180, 0, 0, 0]


@pytest.fixture(scope="module")
def robot(cell):
    return cell.robot("robot1")


@pytest.fixture()
def checker(cell):
    return cell.checker("robot1")


# --- forward kinematics by hand (URDF dimensions in the arm6.urdf header) -------------------------------
# At q = 0 every joint frame is parallel to the base; the flange is turned +90 deg about y, so the tool axis
# (flange z) points along base +x. Joint 2 at (150, 0, 486.5); +700 up to joint 3; wrist centre 600 ahead of
# joint 3; flange 65 further; TCP 180 further along the tool axis.
def test_fk_zero_pose(robot):
    t = robot.tcp_pose(np.zeros(6))
    assert t[:3, 3] == pytest.approx([150 + 600 + 65 + 180, 0, 486.5 + 700], abs=1e-6)
    assert t[:3, :3] == pytest.approx(np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]]), abs=1e-9)


def test_fk_joint1_rotates_about_base_z(robot):
    t = robot.tcp_pose([90, 0, 0, 0, 0, 0])
    assert t[:3, 3] == pytest.approx([0, 995, 1186.5], abs=1e-6)
    assert t[:3, 2] == pytest.approx([0, 1, 0], abs=1e-9)  # tool axis now along base +y


def test_fk_joint5_points_tool_down(robot):
    # Rotating +90 deg about y turns the tool axis from +x to -z about the wrist centre (750, 0, 1186.5).
    t = robot.tcp_pose([0, 0, 0, 0, 90, 0])
    assert t[:3, 3] == pytest.approx([750, 0, 1186.5 - 65 - 180], abs=1e-6)
    assert t[:3, 2] == pytest.approx([0, 0, -1], abs=1e-9)


def test_fk_joint2_leans_arm_forward(robot):
    # +90 deg about y at joint 2: the upper arm lies along +x, the forearm (and tool) points along -z.
    t = robot.tcp_pose([0, 90, 0, 0, 0, 0])
    assert t[:3, 3] == pytest.approx([150 + 700, 0, 486.5 - 600 - 65 - 180], abs=1e-6)


def test_fk_xyzrpy_convention(robot):
    # The zero pose has pitch 90 (gimbal lock), so use the tool-down pose, yawed 30 deg by joint 1.
    pose = robot.tcp_pose_xyzrpy([30, 0, 0, 0, 90, 0])
    assert xyzrpy_to_matrix(pose) == pytest.approx(robot.tcp_pose([30, 0, 0, 0, 90, 0]), abs=1e-6)
    c = math.cos(math.radians(30))
    s = math.sin(math.radians(30))
    assert pose[:3] == pytest.approx([750 * c, 750 * s, 941.5], abs=1e-6)


def test_rpy_is_fixed_axis_xyz():
    # R = Rz(y) Ry(p) Rx(r): roll 90 alone maps y to z; yaw 90 alone maps x to y.
    assert xyzrpy_to_matrix([0, 0, 0, 90, 0, 0])[:3, 1] == pytest.approx([0, 0, 1], abs=1e-12)
    assert xyzrpy_to_matrix([0, 0, 0, 0, 0, 90])[:3, 0] == pytest.approx([0, 1, 0], abs=1e-12)
    r = xyzrpy_to_matrix([0, 0, 0, 90, 0, 90])[:3, :3]  # roll first, then yaw about fixed z
    assert r @ np.array([0, 1, 0]) == pytest.approx([0, 0, 1], abs=1e-12)
    assert r @ np.array([1, 0, 0]) == pytest.approx([0, 1, 0], abs=1e-12)


def test_api_units_convert_to_mm_and_degrees_and_back():
    u = Units("m", "rad")
    pose = u.pose_in([0.5, -0.25, 1, math.pi, 0, -math.pi / 2])
    assert pose == pytest.approx([500, -250, 1000, 180, 0, -90])
    assert u.pose_out(pose) == pytest.approx([0.5, -0.25, 1, math.pi, 0, -math.pi / 2])
    # a prismatic joint takes the length unit, a revolute one the angle unit
    assert Units("in", "deg").joints_in([2, 45], [True, False]) == pytest.approx([50.8, 45])
    assert Units("cm", "rad").joints_out([10, 180], [True, False]) == pytest.approx([1, math.pi])
    assert set(LENGTH_MM) == {"mm", "cm", "m", "in", "ft"} and set(ANGLE_DEG) == {"deg", "rad"}


def test_base_placement_is_not_in_tcp_pose(tmp_path):
    # API poses are in the robot base frame: moving the base moves obstacles relative to the robot, not FK.
    d = _copy_demo(tmp_path, lambda s: s.replace("base: [0, 0, 0, 0, 0, 0]", "base: [100, 0, 0, 0, 0, 0]"))
    cell = load_cell(d / "cell.yaml")
    r = cell.robot("robot1")
    assert r.tcp_pose(np.zeros(6))[:3, 3] == pytest.approx([995, 0, 1186.5], abs=1e-6)
    assert r.base[:3, 3] == pytest.approx([100, 0, 0])


# --- demo cell collisions ---------------------------------------------------------------------------------
def test_demo_targets_are_free(robot, checker):
    for name, config in robot.targets.items():
        res = checker.check(config)
        assert not res.collision, name
        assert res.min_distance_mm > 10.0, name
        assert not robot.within_limits(config), name


def test_direct_home_to_fixture_clip_hits_the_fixture(robot, checker):
    t = robot.targets
    samples = interpolate_joint(t["home"], t["fixture_clip"], 0.5)
    res = checker.check_many(samples)
    assert res.collision.any()
    pairs = {checker.pair_names[k] for k in res.pair_index[res.collision]}
    assert pairs == {("gripper", "fixture")}
    seg = checker.check_segment(t["home"], t["fixture_clip"])
    assert seg.collision and seg.pair == ("gripper", "fixture")
    assert 0 < seg.t < 1


def test_same_move_without_fixture_is_clean(cell, robot):
    t = robot.targets
    obstacles = [o for o in cell.obstacles if o.name != "fixture"]
    checker = CollisionChecker(robot, obstacles, horizon_mm=cell.safety.clearance_margin_mm)
    assert not checker.check_many(interpolate_joint(t["home"], t["fixture_clip"], 0.5)).collision.any()
    assert not checker.check_segment(t["home"], t["fixture_clip"]).collision


@pytest.mark.parametrize(
    "path", [["home", "pick_approach", "pick", "pick_approach", "place_approach", "place", "place_approach", "home"]]
)
def test_pick_and_place_sequence_is_clean(robot, checker, path):
    t = robot.targets
    for a, b in itertools.pairwise(path):
        seg = checker.check_segment(t[a], t[b])
        assert not seg.collision, (a, b, seg)


def test_runtime_box_add_and_remove(robot, checker):
    home = robot.targets["home"]
    tcp_world = robot.base @ robot.tcp_pose(home)
    checker.add_box("crate", [100, 100, 100], tcp_world)
    res = checker.check(home)
    assert res.collision and res.pair == ("gripper", "crate")
    assert checker.check_many(home[None, :]).collision[0]
    assert checker.remove("crate")
    assert not checker.check(home).collision
    assert not checker.remove("crate")


def test_check_many_agrees_with_check(robot, checker):
    rng = np.random.default_rng(7)
    configs = rng.uniform(robot.lower, robot.upper, (400, robot.n_joints))
    configs[:6] = list(robot.targets.values())
    batch = checker.check_many(configs)
    assert batch.collision.any() and not batch.collision.all()
    for i, c in enumerate(configs):
        one = checker.check(c)
        assert batch.collision[i] == one.collision, i
        if one.collision:
            assert batch.min_distance_mm[i] == 0.0
            assert checker.pair_names[batch.pair_index[i]] == one.pair
        elif one.min_distance_mm < checker.horizon_mm - 1e-3:
            assert batch.min_distance_mm[i] == pytest.approx(one.min_distance_mm, abs=1e-6)
            assert checker.pair_names[batch.pair_index[i]] == one.pair
        elif one.min_distance_mm > checker.horizon_mm + 1e-3:
            assert batch.min_distance_mm[i] == np.inf and batch.pair_index[i] == -1


def test_reused_geometry_data_agrees_with_fresh(tmp_path):
    # Regression: with coal's cached GJK guess on (its default), reused GeometryData missed ~1 in 1000
    # cylinder-cylinder overlaps. The cylinder version of the demo arm exercises exactly that.
    import pinocchio as pin

    d = _copy_demo(tmp_path, lambda s: s.replace("capsules: true", "capsules: false"))
    cell = load_cell(d / "cell.yaml")
    robot = cell.robot("robot1")
    checker = cell.checker("robot1")
    configs = np.random.default_rng(2).uniform(robot.lower, robot.upper, (6000, robot.n_joints))
    q = robot.to_q_many(configs)
    model, data, cm = checker.model, checker.model.createData(), checker.collision_model
    fresh = np.array([pin.computeCollisions(model, data, cm, pin.GeometryData(cm), q[:, i], True)
                      for i in range(q.shape[1])])
    assert (checker.check_many(configs).collision == fresh).all()
    assert all(checker.check(c).collision == f for c, f in zip(configs[:2000], fresh[:2000], strict=True))


def test_motion_bound_is_conservative(robot, checker):
    # Sample random small moves; no TCP (a point of the gripper) may move further than the bound.
    rng = np.random.default_rng(3)
    for _ in range(200):
        a = rng.uniform(robot.lower, robot.upper)
        d = rng.normal(0, 2.0, robot.n_joints)
        moved = np.linalg.norm(robot.tcp_pose(a + d)[:3, 3] - robot.tcp_pose(a)[:3, 3])
        assert moved <= checker.motion_bound_mm(d) + 1e-9


# --- limits -------------------------------------------------------------------------------------------------
def test_limits_from_urdf_and_override(robot):
    assert robot.lower[:5] == pytest.approx([-180, -90, -245, -200, -115], abs=1e-6)
    assert robot.upper[:5] == pytest.approx([180, 150, 65, 200, 115], abs=1e-6)
    assert (robot.lower[5], robot.upper[5]) == pytest.approx((-360, 360))  # cell.yaml overrides URDF +-400
    assert robot.velocity is not None and robot.velocity[0] == pytest.approx(150, abs=1e-6)
    assert robot.within_limits([0, 0, 70, 0, 0, 380]) == ["joint_3", "joint_6"]
    assert robot.within_limits([0, 0, 0, 0, 0, 0]) == []


# --- IK -------------------------------------------------------------------------------------------------------
def test_ik_round_trips_fk(robot):
    rng = np.random.default_rng(11)
    for _ in range(20):
        c = rng.uniform(robot.lower * 0.8, robot.upper * 0.8)
        pose = robot.tcp_pose_xyzrpy(c)
        sol = robot.ik(pose, c + rng.normal(0, 5, robot.n_joints))
        assert sol is not None
        assert robot.tcp_pose(sol) == pytest.approx(robot.tcp_pose(c), abs=0.05)
        assert not robot.within_limits(sol)


def test_ik_unreachable_is_none(robot):
    assert robot.ik([5000, 0, 0, 0, 0, 0], robot.targets["home"]) is None


def test_interpolate_linear_keeps_tcp_on_the_line(robot):
    t = robot.targets
    configs = interpolate_linear(t["pick_approach"], t["pick"], robot, 5.0)
    assert all(c is not None for c in configs)
    a = robot.tcp_pose(t["pick_approach"])[:3, 3]
    b = robot.tcp_pose(t["pick"])[:3, 3]
    for c in configs:
        p = robot.tcp_pose(c)[:3, 3]
        off_line = np.linalg.norm(np.cross(p - a, b - a)) / np.linalg.norm(b - a)
        assert off_line < 0.05
    assert len(configs) == 1 + math.ceil(np.linalg.norm(b - a) / 5.0)


def test_interpolate_joint_steps():
    s = interpolate_joint([0, 0], [10, -3], 1.0)
    assert s.shape == (11, 2) and np.max(np.abs(np.diff(s, axis=0))) <= 1.0 + 1e-12


# --- loading and validation --------------------------------------------------------------------------------
def test_load_cell_default_is_demo(cell):
    assert cell.path == demo_cell_path()
    assert list(cell.robots) == ["robot1"]
    assert {o.name for o in cell.obstacles} == {"table", "fixture", "wall"}
    assert set(cell.robot("robot1").targets) >= {"home", "pick_approach", "pick", "place_approach", "place",
                                                 "fixture_clip"}
    assert cell.safety.clearance_margin_mm == 10.0
    assert "mm" in cell.units


def _copy_demo(tmp_path: Path, edit) -> Path:
    d = tmp_path / "cell"
    shutil.copytree(DEMO_DIR, d)
    y = d / "cell.yaml"
    y.write_text(edit(y.read_text()))
    return d


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda s: s.replace("home:           [0, -20, 0, 0, 110, 0]", "home: [0, -20, 0, 0, 110]"),
         "cell.yaml: robots.robot1.targets.home: 5 values, robot has 6 joints"),
        (lambda s: s.replace("joint_5, joint_6]", "joint_5, joint_7]"),
         "cell.yaml: robots.robot1.joints[5]: unknown joint 'joint_7' (arm6.urdf has joint_1, joint_2, "
         "joint_3, joint_4, joint_5, joint_6)"),
        (lambda s: s.replace("joint_6: [-360, 360]", "joint_9: [-360, 360]"),
         "cell.yaml: robots.robot1.limits.joint_9: unknown joint 'joint_9' (not in robots.robot1.joints)"),
        (lambda s: s.replace("urdf: arm6.urdf", "urdf: nope.urdf"),
         "cell.yaml: robots.robot1.urdf: file not found: nope.urdf"),
        (lambda s: s.replace("obstacles:\n", "obstacles:\n  part: {shape: mesh, file: meshes/part.stl}\n"),
         "cell.yaml: obstacles.part.file: file not found: meshes/part.stl"),
        (lambda s: s.replace("{shape: box, size: [160, 160, 300]", "{shape: box, size: [160, 300]"),
         "cell.yaml: obstacles.fixture.size: expected 3 values, got 2"),
        (lambda s: s.replace("units: {length: mm, angle: deg}", "units: {length: m, angle: deg}"),
         "cell.yaml: units.length: only mm is supported, got 'm'"),
        (lambda s: s.replace("clearance_margin: 10", "clearance_margn: 10"),
         "cell.yaml: safety.clearance_margn: unknown key"),
        (lambda s: s.replace("home:           [0, -20, 0, 0, 110, 0]", "home: [0, -20, 0, 0, 170, 0]"),
         "cell.yaml: robots.robot1.targets.home: outside joint limits at joint_5"),
        (lambda s: s.replace("robots:", "robots: [\n"), "cell.yaml: line"),
    ],
)
def test_validation_errors_are_one_line(tmp_path, edit, message):
    d = _copy_demo(tmp_path, edit)
    with pytest.raises(CellError) as e:
        load_cell(d / "cell.yaml")
    text = str(e.value)
    assert "\n" not in text
    assert text.startswith(message), text


def test_missing_urdf_mesh_is_named(tmp_path):
    d = _copy_demo(tmp_path, lambda s: s)
    urdf = d / "arm6.urdf"
    urdf.write_text(urdf.read_text().replace('<box size="0.08 0.14 0.16"/>',
                                             '<mesh filename="meshes/gripper.stl"/>'))
    with pytest.raises(CellError) as e:
        load_cell(d / "cell.yaml")
    assert str(e.value).startswith("cell.yaml: robots.robot1.urdf: arm6.urdf: mesh 'meshes/gripper.stl' not found; "
                                   f"looked for {d / 'meshes' / 'gripper.stl'}")


def test_unknown_robot_name(cell):
    with pytest.raises(KeyError, match="no robot 'robot9'"):
        cell.robot("robot9")
