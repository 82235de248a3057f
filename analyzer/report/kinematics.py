"""The kinematic replay as the HTML report's kinematics panel: per move, joint series, clearance and collision
snapshots.

    replay = replay_capture(paths, spec, cell)             # one offline pass with tracing on
    kin = to_report(replay, cell, cell_name="cell.yaml")   # analyzer.report.motion_data.Kinematics

Snapshots are the robot's joint origins (base -> ... -> TCP) and the scene boxes (named) projected to the cell's XZ
plane (side view) and XY plane (top view), mm, with the contact point at the TCP-nearest link end and the obstacle
hit named when a collision was found. Imported only when a cell is given: it brings numpy and pinocchio.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from analyzer.cell import Cell, JointKind, RobotModel
from analyzer.checks.config import CheckConfig
from analyzer.checks.run import check_capture
from analyzer.motion import KinematicReplay, MoveTrace
from analyzer.protocol.spec import ApiSpec
from analyzer.report.motion_data import CollisionSnapshot, JointSeries, Kinematics, MoveKinematics

MM_PER_M = 1000.0


def replay_capture(paths: Sequence[Path], spec: ApiSpec, cell: Cell, config: CheckConfig | None = None
                   ) -> KinematicReplay:
    """Check the capture with the cell, tracing every checked move (as `check --cell` and the report do); return
    the replay."""
    replay: KinematicReplay | None = check_capture(paths, spec, config, cell=cell).replay
    assert replay is not None
    return replay


def _chain_points(robot: RobotModel, config: np.ndarray) -> list[np.ndarray]:
    q = robot.to_q(config)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    pts = [robot.base[:3, 3].copy()]
    for i in range(1, robot.model.njoints):
        p = data.oMi[i].translation * MM_PER_M
        pts.append(robot.base[:3, :3] @ p + robot.base[:3, 3])
    tcp = robot.base @ robot.tcp_pose(config)
    pts.append(tcp[:3, 3])
    return pts


VIEWS = {"XZ": (0, 2), "XY": (0, 1)}  # side view (x right, z up) and top view (x right, y up)


def _box_2d(size: np.ndarray, pose: np.ndarray, axes: tuple[int, int]) -> tuple[float, float, float, float]:
    """The box's axis-aligned bounding rectangle in the view plane (x, y, width, height), mm."""
    half = np.abs(pose[:3, :3]) @ (np.asarray(size, dtype=float) / 2.0)
    c = pose[:3, 3]
    a, b = axes
    return (float(c[a] - half[a]), float(c[b] - half[b]), float(2 * half[a]), float(2 * half[b]))


def to_report(replay: KinematicReplay, cell: Cell, cell_name: str | None = None) -> Kinematics:
    """`analyzer.report.motion_data.Kinematics` for the traced moves."""
    moves = []
    for tr in replay.trace or []:
        robot = cell.robot(tr.robot)
        joints = [JointSeries(n, float(robot.lower[i]), float(robot.upper[i]), [float(v) for v in tr.configs[:, i]],
                              "mm" if robot.kinds[i] is JointKind.PRISMATIC else "deg")
                  for i, n in enumerate(robot.joint_names)]
        snaps: list[CollisionSnapshot] = []
        if tr.collision is not None:
            snaps.extend(_snapshot(tr, robot, view) for view in VIEWS)
        moves.append(MoveKinematics(tr.robot, tr.seq, tr.connection, list(tr.times_ns), joints,
                                    list(tr.clearance_mm), tr.margin_mm, snaps, tr.label))
    return Kinematics(cell_name or cell.path.name, moves)


def _snapshot(tr: MoveTrace, robot: RobotModel, view: str) -> CollisionSnapshot:
    """The robot's joint chain and the scene boxes at the collision, projected to `view` (XZ or XY), with the
    obstacle hit named (None: the robot hit itself)."""
    assert tr.collision is not None
    t, q, pair = tr.collision
    a, b = VIEWS[view]
    pts = _chain_points(robot, q)
    segs = [(float(p[a]), float(p[b]), float(r[a]), float(r[b])) for p, r in itertools.pairwise(pts)]
    names = [name for name, _, _ in tr.scene]
    boxes = [_box_2d(size, pose, (a, b)) for _, size, pose in tr.scene]
    hit = next((n for n in (pair or ()) if n in names), None)
    tcp = pts[-1]
    label = f"{tr.label}: {pair[0]} / {pair[1]}" if pair else tr.label
    return CollisionSnapshot(t, label, segs, boxes, (float(tcp[a]), float(tcp[b])), view, names, hit)
