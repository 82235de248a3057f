"""Cell-model mistakes are named, not passed on as findings about the controller.

Metres where millimetres belong (obstacles that load and never collide), radians where degrees belong (targets
that become RP405 "off by 108°"), key typos, `check` without `--cell` on a capture with moves, and one
`package://` resolver for our mesh check and for pinocchio.
"""

from __future__ import annotations

import contextlib
import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import typer

from analyzer.cell import CellError, demo_cell_path, load_cell
from analyzer.cell.packages import MeshNotFound, MeshResolver
from analyzer.checks.script import Script, write_capture

DEMO_DIR = demo_cell_path().parent
ROOT = Path(__file__).resolve().parents[1]


def _cell(tmp_path: Path, edit=lambda s: s, urdf_edit=lambda s: s) -> Path:  # type: ignore[no-untyped-def]
    d = tmp_path / "cell"
    shutil.copytree(DEMO_DIR, d)
    y = d / "cell.yaml"
    y.write_text(edit(y.read_text()))
    u = d / "arm6.urdf"
    u.write_text(urdf_edit(u.read_text()))
    return y


def test_the_demo_cell_raises_no_warning() -> None:
    assert load_cell().warnings == ()


def test_obstacles_in_metres_are_named(tmp_path: Path) -> None:
    y = _cell(tmp_path, lambda s: s.replace("size: [800, 1400, 700], pose: [1000, 0, 350, 0, 0, 0]",
                                            "size: [0.8, 1.4, 0.7], pose: [1.0, 0, 0.35, 0, 0, 0]"))
    w = load_cell(y).warnings
    assert "cell.yaml: obstacles.table.size: [0.8, 1.4, 0.7] looks like metres; cell.yaml lengths are " \
           "millimetres (did you mean [800, 1400, 700]?)" in w
    assert any(x.startswith("cell.yaml: obstacles.table.pose (x, y, z): [1, 0, 0.35] looks like metres") for x in w)
    assert all("\n" not in x for x in w) and len(w) == 2


def test_targets_in_radians_are_named(tmp_path: Path) -> None:
    y = _cell(tmp_path, lambda s: s.replace("home:           [0, -20, 0, 0, 110, 0]",
                                            "home: [0, -0.349, 0, 0, 1.92, 0]"))
    w = load_cell(y).warnings
    assert len(w) == 1 and w[0].startswith("cell.yaml: robots.robot1.targets.home: [0, -0.349, 0, 0, 1.92, 0] "
                                           "looks like radians; joint values in cell.yaml are degrees (did you "
                                           "mean [0, -20, 0, 0, 110, 0]?)"), w


def test_limits_in_radians_are_named(tmp_path: Path) -> None:
    y = _cell(tmp_path, lambda s: s.replace("joint_6: [-360, 360]", "joint_6: [-360, 360]\n      joint_4: [-3.14159, 3.14159]"))
    w = load_cell(y).warnings
    assert len(w) == 1 and "robots.robot1.limits.joint_4" in w[0] and "radians" in w[0], w


@pytest.mark.parametrize(("edit", "message"), [
    (lambda s: s.replace("clearance_margin: 10", "clearence_margin: 10"),
     "cell.yaml: safety.clearence_margin: unknown key (did you mean 'clearance_margin'?)"),
    (lambda s: s.replace("    targets:", "    target:"),
     "cell.yaml: robots.robot1.target: unknown key (did you mean 'targets'?)"),
    (lambda s: s.replace("obstacles:", "obstacle:"), "cell.yaml: obstacle: unknown key (did you mean 'obstacles'?)"),
])
def test_key_typos_get_did_you_mean(tmp_path: Path, edit, message) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(CellError) as e:
        load_cell(_cell(tmp_path, edit))
    assert str(e.value).startswith(message), str(e.value)


def test_check_prints_cell_warnings_one_line_each(tmp_path: Path) -> None:
    from analyzer.commands.check import check

    y = _cell(tmp_path, lambda s: s.replace("home:           [0, -20, 0, 0, 110, 0]",
                                            "home: [0, -0.349, 0, 0, 1.92, 0]"))
    cap = write_capture(tmp_path / "c.mcap", Script().open(1).client(1, "{topic: GetMode, id: 1}").close(1).records)
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err), \
            contextlib.suppress(typer.Exit):
        check(str(cap), cell=y, fmt="json")
    lines = [x for x in err.getvalue().splitlines() if "WARNING" in x]
    assert len(lines) == 1 and "looks like radians" in lines[0]


# ------------------------------------------------------------------------------------------------ skipped rules


def _moves_capture(path: Path) -> Path:
    s = Script().open(1).client(1, "{topic: Move, id: 1, data: {robot_name: robot1, target: home}}")
    s.controller(1, "{topic: Move, type: Response, id: 1, data: {seq: 1}}")
    s.controller(1, "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 1}}").close(1)
    return write_capture(path, s.records)


def test_check_without_cell_says_which_rules_it_skipped(tmp_path: Path) -> None:
    from analyzer.commands.check import check

    def stderr(*args: object, **kw: object) -> str:
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err), \
                contextlib.suppress(typer.Exit):
            check(*args, **kw)
        return err.getvalue()

    moves = _moves_capture(tmp_path / "moves.mcap")
    note = stderr(str(moves), fmt="json")
    assert "without --cell the kinematic rules did not run (RP401-RP410: joint-limit-violation" in note
    assert f"rapidplan-analyzer check {moves} --cell CELL.yaml" in note and len(note.splitlines()) == 1
    assert "kinematic rules" not in stderr(str(moves), fmt="json", cell=demo_cell_path())
    assert "kinematic rules" not in stderr(str(moves), fmt="json", ignore=["RP4"])
    none = write_capture(tmp_path / "none.mcap", Script().open(1).client(1, "{topic: GetMode, id: 1}").records)
    assert "kinematic rules" not in stderr(str(none), fmt="json")


# ------------------------------------------------------------------------------------------------ package://

STL = """solid part
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0.05 0 0
vertex 0 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 0 0
vertex 0 0.05 0
vertex 0 0 0.05
endloop
endfacet
endsolid part
"""


def _mesh_urdf(s: str) -> str:
    return s.replace('<box size="0.08 0.14 0.16"/>', '<mesh filename="package://gripper_pkg/meshes/gripper.stl"/>')


def _package(root: Path) -> Path:
    mesh = root / "gripper_pkg" / "meshes" / "gripper.stl"
    mesh.parent.mkdir(parents=True)
    mesh.write_text(STL)
    return mesh


def _gripper_mesh_loaded(y: Path) -> bool:
    robot = load_cell(y).robot("robot1")
    return any(g.meshPath.endswith("gripper.stl") for g in robot.collision_model.geometryObjects)


def test_package_uri_from_cell_package_dirs(tmp_path: Path) -> None:
    y = _cell(tmp_path, lambda s: s.replace("    urdf: arm6.urdf", "    urdf: arm6.urdf\n    package_dirs: [../pkgs]"),
              _mesh_urdf)
    _package(tmp_path / "pkgs")
    assert _gripper_mesh_loaded(y)


@pytest.mark.parametrize("variable", ["ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"])
def test_package_uri_from_ros_environment(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, variable: str) -> None:
    y = _cell(tmp_path, urdf_edit=_mesh_urdf)
    root = tmp_path / "ws"
    _package(root / "share" if variable == "AMENT_PREFIX_PATH" else root)
    monkeypatch.setenv(variable, f"{tmp_path / 'elsewhere'}:{root}")
    assert _gripper_mesh_loaded(y)  # our check and pinocchio's geometry agree: it is the same resolved path


def test_missing_package_mesh_lists_where_it_looked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(tmp_path / "ros"))
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "ament"))
    y = _cell(tmp_path, urdf_edit=_mesh_urdf)
    with pytest.raises(CellError) as e:
        load_cell(y)
    text = str(e.value)
    assert "\n" not in text and "mesh 'package://gripper_pkg/meshes/gripper.stl' not found; looked in" in text
    for d in (y.parent, y.parent.parent, tmp_path / "ros", tmp_path / "ament" / "share"):
        assert str(d) in text


def test_resolver_order_and_package_as_directory(tmp_path: Path) -> None:
    urdf = tmp_path / "robot" / "urdf" / "r.urdf"
    urdf.parent.mkdir(parents=True)
    first = _package(tmp_path / "a")
    _package(tmp_path / "b")
    r = MeshResolver(urdf, [tmp_path / "a", tmp_path / "b"], environ={})
    assert r.resolve("package://gripper_pkg/meshes/gripper.stl") == first.resolve()
    # a directory that is the package itself (ROS_PACKAGE_PATH=/path/to/gripper_pkg)
    r = MeshResolver(urdf, [], environ={"ROS_PACKAGE_PATH": str(tmp_path / "b" / "gripper_pkg")})
    assert r.resolve("package://gripper_pkg/meshes/gripper.stl").parts[-4] == "b"
    with pytest.raises(MeshNotFound):
        r.resolve("package://other_pkg/x.stl")


def test_cell_mistake_through_a_real_process(tmp_path: Path) -> None:
    y = _cell(tmp_path, lambda s: s.replace("size: [800, 1400, 700]", "size: [0.8, 1.4, 0.7]"))
    moves = _moves_capture(tmp_path / "m.mcap")
    r = subprocess.run([sys.executable, "-m", "analyzer", "check", str(moves), "--cell", str(y), "--format", "json"],
                       capture_output=True, text=True, cwd=ROOT, timeout=300)
    assert "Traceback" not in r.stderr
    assert "WARNING: cell.yaml: obstacles.table.size: [0.8, 1.4, 0.7] looks like metres" in r.stderr
