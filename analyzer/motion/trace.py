"""Per-move samples for viewers (the HTML report's kinematics panel, the Foxglove export): what the path checks
saw, as configurations over time with their clearance, and the collision or closest approach."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from analyzer.cell import CollisionChecker
from analyzer.motion.model import MoveRun, RobotState


@dataclass(frozen=True, slots=True)
class MoveTrace:
    """One checked segment as samples, for the report: configurations (API order, mm/deg) and exact clearance."""

    robot: str
    seq: int
    connection: int
    times_ns: list[int]
    configs: np.ndarray  # (K, n)
    clearance_mm: list[float]  # 0 in collision
    margin_mm: float
    label: str
    collision: tuple[int, np.ndarray, tuple[str, str] | None] | None = None  # time, configuration, pair
    scene: tuple[tuple[str, np.ndarray, np.ndarray], ...] = ()  # boxes: name, size mm, pose 4x4 (cell frame)
    direct: bool = False  # the samples lie on the checked joint/linear path (else: start, observations, goal only)
    closest: tuple[int, np.ndarray, tuple[str, str] | None, float] | None = None  # least clearance: time, q, pair, mm


def trace_move(st: RobotState, run: MoveRun, ck: CollisionChecker, pts: Sequence[tuple[float, np.ndarray]],
               t0: int, t1: int, worst: Any, stop: bool, direct: bool, margin_mm: float) -> MoveTrace:
    """The samples `pts` (fraction of the segment t0..t1, configuration) with their clearance in `ck`'s scene;
    `worst` is the path check's (collision, distance, configuration, fraction, pair, how) or None."""
    times = [int(t0 + f * (t1 - t0)) for f, _ in pts]
    configs = np.array([q for _, q in pts], dtype=float)
    clear = []
    for q in configs:
        r = ck.check(q)
        clear.append(0.0 if r.collision else float(r.min_distance_mm))
    coll = closest = None
    if worst is not None and worst[0]:
        coll = (int(t0 + worst[3] * (t1 - t0)), np.asarray(worst[2]), worst[4])
    elif worst is not None:
        closest = (int(t0 + worst[3] * (t1 - t0)), np.asarray(worst[2]), worst[4], float(worst[1]))
    g = run.goals[0].spec if run.goals else {}
    goal = g.get("target") or ("pose" if "pose" in g else "config" if "config" in g else "?")
    label = f"{st.name} seq {run.seq} -> {goal}" + (" (stopped)" if stop else "")
    scene = tuple((n, sz, pose) for n, (sz, pose) in run.scene.items())
    return MoveTrace(st.name, run.seq, run.req.connection, times, configs, clear, margin_mm, label, coll, scene,
                     direct, closest)


def motion_samples(tr: MoveTrace, rate_hz: float) -> list[tuple[int, np.ndarray]]:
    """The move's configurations at `rate_hz` from its first to its last sample, plus the collision or closest
    approach at its own time. Direct moves: interpolated between the checked path's samples; other moves: each
    known configuration held until the next (their path between is the controller's and not known)."""
    times = np.asarray(tr.times_ns, dtype=np.int64)
    configs = np.asarray(tr.configs, dtype=float)
    if len(times) == 0:
        return []
    t0, t1 = int(times[0]), int(times[-1])
    step = max(1, int(1e9 / rate_hz))
    grid = np.arange(t0, t1, step, dtype=np.int64) if t1 > t0 else np.array([t0], dtype=np.int64)
    grid = np.append(grid, t1)
    if tr.direct and t1 > t0:
        cols = [np.interp(grid.astype(float), times.astype(float), configs[:, j]) for j in range(configs.shape[1])]
        qs = np.stack(cols, axis=1)
    else:
        idx = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 1)
        qs = configs[idx]
    out = [(int(t), q) for t, q in zip(grid, qs, strict=True)]
    special = tr.collision if tr.collision is not None else tr.closest
    if special is not None:
        out.append((int(special[0]), np.asarray(special[1], dtype=float)))
        out.sort(key=lambda s: s[0])
    return out
