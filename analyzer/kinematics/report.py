"""The replay as the HTML report's kinematics panel: per move, joint series, clearance and collision snapshots.

    replay = replay_capture(paths, spec, cell)         # one offline pass with tracing on
    kin = to_report(replay, cell, cell_name="cell.yaml")   # analyzer.report.data.Kinematics

Snapshots are the robot's joint origins (base -> ... -> TCP) and the scene boxes projected to the cell's XZ plane
(mm), with the contact point at the TCP-nearest link end when a collision was found.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from analyzer.capture.reader import ReadReport, read_records
from analyzer.cell import Cell, RobotModel
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.kinematics.replay import KinematicReplay, MoveTrace
from analyzer.protocol.spec import ApiSpec

if TYPE_CHECKING:
    from analyzer.report.data import CollisionSnapshot, Kinematics

MM_PER_M = 1000.0


def replay_capture(paths: Sequence[Path], spec: ApiSpec, cell: Cell, config: CheckConfig | None = None
                   ) -> KinematicReplay:
    """Run the checker with the cell over the capture, tracing every checked move; return the replay."""
    checker = Checker(spec, config, None, cell=cell)
    state = checker.ctx.kinematics
    assert state is not None
    replay: KinematicReplay = state.replay
    replay.trace = []
    report = ReadReport()
    for r in read_records(paths, report):
        checker.feed(r)
    checker.finish(report)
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


def _box_xz(size: np.ndarray, pose: np.ndarray) -> tuple[float, float, float, float]:
    half = np.abs(pose[:3, :3]) @ (np.asarray(size, dtype=float) / 2.0)
    c = pose[:3, 3]
    return (float(c[0] - half[0]), float(c[2] - half[2]), float(2 * half[0]), float(2 * half[2]))


def to_report(replay: KinematicReplay, cell: Cell, cell_name: str | None = None) -> Kinematics:
    """`analyzer.report.data.Kinematics` for the traced moves (imported lazily: the report is optional here)."""
    from analyzer.report.data import JointSeries, Kinematics, MoveKinematics

    moves = []
    for tr in replay.trace or []:
        robot = cell.robot(tr.robot)
        joints = [JointSeries(n, float(robot.lower[i]), float(robot.upper[i]), [float(v) for v in tr.configs[:, i]])
                  for i, n in enumerate(robot.joint_names)]
        snaps: list[CollisionSnapshot] = []
        if tr.collision is not None:
            snaps.append(_snapshot(tr, robot))
        moves.append(MoveKinematics(tr.robot, tr.seq, tr.connection, list(tr.times_ns), joints,
                                    list(tr.clearance_mm), tr.margin_mm, snaps, tr.label))
    return Kinematics(cell_name or cell.path.name, moves)


def _snapshot(tr: MoveTrace, robot: RobotModel) -> CollisionSnapshot:
    from analyzer.report.data import CollisionSnapshot

    assert tr.collision is not None
    t, q, pair = tr.collision
    pts = _chain_points(robot, q)
    segs = [(float(a[0]), float(a[2]), float(b[0]), float(b[2])) for a, b in itertools.pairwise(pts)]
    boxes = [_box_xz(size, pose) for _, size, pose in tr.scene]
    tcp = pts[-1]
    label = f"{tr.label}: {pair[0]} / {pair[1]}" if pair else tr.label
    return CollisionSnapshot(t, label, segs, boxes, (float(tcp[0]), float(tcp[2])), "XZ")
