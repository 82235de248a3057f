"""Collision and clearance checks for one robot against itself, the cell's obstacles and run-time boxes.

How this works
--------------
* Everything lives in the robot base frame, metres: the robot's link geometry from the URDF plus one fixed
  geometry per obstacle (placed with ``inv(base) @ pose``) in one ``collision_model``. Pairs are
  (moving link, obstacle) for every obstacle, then (link, link) minus the robot's disabled list. Pair
  ``k`` is named ``pair_names[k] = (link, other)``. The cell's pairs are sorted by how often they collide
  over random in-limit configurations (estimated once per checker, ~50 ms); run-time box pairs come last.
* ``check`` is the reference: ``pin.computeCollisions`` (first colliding pair in pair order) and, when free,
  ``pin.computeDistances`` (closest pair, exact distance).
* ``check_many`` is the fast path, built on ``pin.computeCollisionsInParallel`` over a ``pin.GeometryPool``
  (C++ threads, no GIL):
    1. one pass over all configurations with every pair's coal ``security_margin`` set to the distance
       horizon (default: the clearance margin): a configuration not flagged has every pair at least that far
       apart, so it is free and its min distance is reported as +inf ("beyond the horizon");
    2. a pass without margin over the flagged ones separates collisions from near misses;
    3. for collisions, the first colliding pair is found with further passes over only the colliding
       configurations: one pair at a time in frequency order while many remain, then bisection of the
       remaining pair interval for the tail;
    4. near misses (inside the horizon, not touching) get exact distances from ``pin.computeDistances``.
  So the answers equal ``check``'s (distances beyond the horizon are reported as inf) and the expensive
  distance queries run only near contact.
* Every GeometryData is made by ``_geometry_data`` (coal's cached GJK guess off), so an answer never
  depends on the previous query.
* Small batches run on the calling thread (``_MIN_PARALLEL_BATCH``): an OpenMP team start costs more.
* Run-time boxes (``add_box``/``remove``) only mark the model dirty; it is rebuilt on the next query, so a
  burst of AddBox/RemoveBoxes costs one rebuild.
* ``check_segment`` is a conservative continuous check (coal has no CCD for articulated motion): see
  ``motion_bound_mm`` and docs/cell-format.md.
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .geometry import Obstacle, Shape
from .robot import JointKind, RobotModel
from .spatial import MM_PER_M, matrix_mm_to_se3

Pair = tuple[str, str]
_MIN_PARALLEL_BATCH = 4096


@dataclass(frozen=True)
class ConfigResult:
    collision: bool
    min_distance_mm: float  # 0.0 when in collision (penetration depth is not reported)
    pair: Pair | None  # the colliding pair, else the closest pair


class BatchResult(NamedTuple):
    collision: np.ndarray  # (N,) bool
    min_distance_mm: np.ndarray  # (N,) float; 0 in collision, inf beyond the distance horizon
    pair_index: np.ndarray  # (N,) int; index into CollisionChecker.pair_names, -1 beyond the horizon


@dataclass(frozen=True, eq=False)
class SegmentResult:
    collision: bool  # a sample collided (or came closer than the contact tolerance)
    config: np.ndarray  # the first colliding sample, else the sample of least clearance (API units)
    t: float  # where along the segment that sample is, 0..1
    pair: Pair | None
    min_distance_mm: float  # clearance of that sample
    samples: int


class CollisionChecker:
    """Collision/clearance queries for one robot. Not thread-safe (it owns its scratch data)."""

    def __init__(
        self,
        robot: RobotModel,
        obstacles: Iterable[Obstacle] = (),
        *,
        horizon_mm: float = 10.0,
        threads: int = 2,
        contact_tolerance_mm: float = 0.1,
    ) -> None:
        self.robot = robot
        self.model = robot.model
        self.data = robot.model.createData()
        self.horizon_mm = float(horizon_mm)
        self.threads = threads
        self.contact_tolerance_mm = contact_tolerance_mm
        self._base_inv = np.linalg.inv(robot.base)
        self._static: dict[str, Obstacle] = {o.name: o for o in obstacles}
        self._scene: dict[str, Obstacle] = {}
        self._dirty = True
        self._radii_mm = _joint_radii_mm(robot)
        self._rank: dict[Pair, float] | None = None
        self._rebuild()

    # --- scene -----------------------------------------------------------------------------------------
    @property
    def obstacle_names(self) -> list[str]:
        return [*self._static, *self._scene]

    def add_box(self, name: str, size_mm: Sequence[float], pose_mm: np.ndarray) -> None:
        """Add (or replace) a run-time box, e.g. from the session's AddBox; pose in the cell frame, mm."""
        if name in self._static:
            raise ValueError(f"{name!r} is a cell obstacle; run-time boxes need another name")
        size = tuple(float(v) for v in size_mm)
        if len(size) != 3 or min(size) <= 0:
            raise ValueError(f"box {name!r}: size needs 3 positive values, got {list(size_mm)}")
        self._scene[name] = Obstacle(name, Shape.BOX, size, np.asarray(pose_mm, dtype=float))
        self._dirty = True

    def remove(self, name: str) -> bool:
        """Remove a run-time box; False when there was none of that name."""
        found = self._scene.pop(name, None) is not None
        self._dirty = self._dirty or found
        return found

    def clear_scene(self) -> None:
        if self._scene:
            self._scene.clear()
            self._dirty = True

    @property
    def pair_names(self) -> list[Pair]:
        self._ensure()
        return self._pair_names

    # --- model assembly --------------------------------------------------------------------------------
    def _ensure(self) -> None:
        if self._dirty:
            self._rebuild()

    def _rebuild(self) -> None:
        robot = self.robot
        cm = robot.collision_model.copy()
        names = [robot.model.frames[g.parentFrame].name for g in cm.geometryObjects]
        moving = [i for i, g in enumerate(cm.geometryObjects) if g.parentJoint != 0]
        n_robot = len(names)
        for obs in [*self._static.values(), *self._scene.values()]:
            placement = matrix_mm_to_se3(self._base_inv @ obs.pose)
            cm.addGeometryObject(pin.GeometryObject(obs.name, 0, 0, placement, obs.make_geometry()))
            names.append(obs.name)
        n_static = n_robot + len(self._static)
        env: list[tuple[int, int]] = []
        # Distal links first: the tool end is what usually hits things, and the passes stop at the first hit.
        for i in reversed(moving):
            env.extend((i, k) for k in range(n_robot, len(names)))
        self_pairs: list[tuple[int, int]] = []
        for i in range(n_robot):
            for j in range(i + 1, n_robot):
                if i not in moving and j not in moving:
                    continue
                key = tuple(sorted((names[i], names[j])))
                if names[i] != names[j] and key not in robot.disabled_pairs:
                    self_pairs.append((i, j))
        pairs = [p for p in env if p[1] < n_static] + self_pairs
        if self._rank is not None:
            # Most often colliding first: batch passes stop at the first hit and the pair scan resolves sooner.
            rank = self._rank
            pairs.sort(key=lambda p: -rank.get((names[p[0]], names[p[1]]), 0.0))
        pairs += [p for p in env if p[1] >= n_static]  # run-time boxes: unranked, after the cell's own pairs
        for i, j in pairs:
            cm.addCollisionPair(pin.CollisionPair(i, j))
        self.collision_model = cm
        self.collision_data = _geometry_data(cm)
        self._pair_names = [(names[i], names[j]) for i, j in pairs]
        self._pair_is_self = np.array([j < n_robot for _, j in pairs], dtype=bool)
        self._pool = pin.GeometryPool(self.model, cm, self.threads)
        self._margin_data = _geometry_data(cm)
        self._margin_data.setSecurityMargins(cm, np.full((len(names), len(names)), self.horizon_mm / MM_PER_M))
        self._subset_cache: dict[tuple[int, int], pin.GeometryData] = {}
        self._dirty = False
        if self._rank is None:
            self._rank = self._estimate_pair_rates()
            self._rebuild()

    def _estimate_pair_rates(self, samples: int = 2000) -> dict[Pair, float]:
        """How often each pair collides over random in-limit configurations (one parallel pass per pair)."""
        robot = self.robot
        lo = np.where(np.isfinite(robot.lower), robot.lower, -180.0)
        hi = np.where(np.isfinite(robot.upper), robot.upper, 180.0)
        q = robot.to_q_many(np.random.default_rng(0).uniform(lo, hi, (samples, robot.n_joints)))
        return {name: float(self._parallel(self._subset_data(k, k + 1), q).mean())
                for k, name in enumerate(self._pair_names)}

    def _subset_data(self, lo: int, hi: int) -> pin.GeometryData:
        gd = self._subset_cache.get((lo, hi))
        if gd is None:
            gd = _geometry_data(self.collision_model)
            gd.deactivateAllCollisionPairs()
            for k in range(lo, hi):
                gd.activateCollisionPair(k)
            self._subset_cache[(lo, hi)] = gd
        return gd

    def _parallel(self, gd: pin.GeometryData, q: np.ndarray) -> np.ndarray:
        self._pool.update(gd)
        # Starting the OpenMP team costs milliseconds under libgomp's default wait policy (measured ~7 ms on
        # the 2-core box), far more than a small batch's work, so small batches run on the calling thread.
        threads = self.threads if q.shape[1] >= _MIN_PARALLEL_BATCH else 1
        return np.asarray(pin.computeCollisionsInParallel(threads, self._pool, q, True), dtype=bool)

    # --- single configuration --------------------------------------------------------------------------
    def check(self, config: Sequence[float] | np.ndarray) -> ConfigResult:
        self._ensure()
        return self._check_q(self.robot.to_q(config))

    def _check_q(self, q: np.ndarray) -> ConfigResult:
        cm, gd = self.collision_model, self.collision_data
        if not self._pair_names:
            return ConfigResult(False, float("inf"), None)
        if pin.computeCollisions(self.model, self.data, cm, gd, q, False):
            k = next(k for k, r in enumerate(gd.collisionResults) if r.isCollision())
            return ConfigResult(True, 0.0, self._pair_names[k])
        k = pin.computeDistances(self.model, self.data, cm, gd, q)
        return ConfigResult(False, gd.distanceResults[k].min_distance * MM_PER_M, self._pair_names[k])

    def contact_point_mm(self, config: Sequence[float] | np.ndarray, pair: Pair | None = None) -> np.ndarray | None:
        """Where the robot meets `pair` (default: the pair `check` names) at `config`, in the cell frame (mm):
        coal's contact position when the pair overlaps, else the midpoint of its nearest points (a near miss
        or a clearance violation). None when the robot has no such pair."""
        self._ensure()
        q = self.robot.to_q(config)
        if pair is None:
            pair = self._check_q(q).pair
        ks = [k for k, p in enumerate(self._pair_names) if p == pair]
        if not ks:
            return None
        cm = self.collision_model
        gd = _geometry_data(cm)
        for req in gd.collisionRequests:
            req.enable_contact = True
            req.num_max_contacts = 1
        pin.updateGeometryPlacements(self.model, self.data, cm, gd, q)
        best: tuple[float, np.ndarray] | None = None
        for k in ks:
            if pin.computeCollision(cm, gd, k):
                contacts = gd.collisionResults[k].getContacts()
                if contacts:
                    p = np.asarray(contacts[0].pos, dtype=float)
                    best = (-1.0, p)
                    break
            pin.computeDistance(cm, gd, k)
            r = gd.distanceResults[k]
            mid = (np.asarray(r.getNearestPoint1(), dtype=float) + np.asarray(r.getNearestPoint2(), dtype=float)) / 2
            if best is None or r.min_distance < best[0]:
                best = (float(r.min_distance), mid)
        if best is None:
            return None
        p_mm = best[1] * MM_PER_M
        return np.asarray(self.robot.base[:3, :3] @ p_mm + self.robot.base[:3, 3], dtype=float)

    # --- batches ---------------------------------------------------------------------------------------
    def check_many(self, configs: np.ndarray) -> BatchResult:
        """Check (N, n_joints) API configurations; see the module comment for the passes."""
        self._ensure()
        q = self.robot.to_q_many(configs)
        n = q.shape[1]
        collision = np.zeros(n, dtype=bool)
        distance = np.full(n, np.inf)
        pair = np.full(n, -1, dtype=np.int64)
        if n == 0 or not self._pair_names:
            return BatchResult(collision, distance, pair)
        if self.horizon_mm > 0:
            near = np.flatnonzero(self._parallel(self._margin_data, q))
            hit = near[self._parallel(self.collision_data, q[:, near])]
        else:
            near = np.empty(0, dtype=np.int64)
            hit = np.flatnonzero(self._parallel(self.collision_data, q))
        collision[hit] = True
        distance[hit] = 0.0
        pair[hit] = self._first_colliding_pair(q[:, hit])
        free_near = np.setdiff1d(near, hit, assume_unique=True)
        cm, gd, model, data = self.collision_model, self.collision_data, self.model, self.data
        results = gd.distanceResults
        for i in free_near:
            k = pin.computeDistances(model, data, cm, gd, q[:, i])
            d = results[k].min_distance * MM_PER_M
            if d < self.horizon_mm:
                distance[i], pair[i] = d, k
        return BatchResult(collision, distance, pair)

    def _first_colliding_pair(self, q: np.ndarray) -> np.ndarray:
        """For configurations known to collide: the smallest colliding pair index.

        Pairs are ordered by how often they collide (see ``_rebuild``), so a scan that tests one pair at a time
        on the still-unresolved configurations resolves most of them in the first few passes; the long tail
        is then bisected over the remaining pair interval. Every pass is one parallel batch call.
        """
        m, n_pairs = q.shape[1], len(self._pair_names)
        out = np.full(m, -1, dtype=np.int64)
        todo = np.arange(m)
        k = 0
        while todo.size > max(64, m // 50) and k < n_pairs - 1:
            inside = self._parallel(self._subset_data(k, k + 1), q[:, todo])
            out[todo[inside]] = k
            todo = todo[~inside]
            k += 1
        if todo.size:
            out[todo] = k + self._bisect(q[:, todo], k, n_pairs)
        return out

    def _bisect(self, q: np.ndarray, start: int, stop: int) -> np.ndarray:
        """Smallest colliding pair index in [start, stop) for each configuration (relative to start)."""
        m = q.shape[1]
        lo = np.full(m, start, dtype=np.int64)
        hi = np.full(m, stop, dtype=np.int64)
        # Each round tests every unresolved configuration against the lower half of its pair interval.
        while True:
            open_ = np.flatnonzero(hi - lo > 1)
            if open_.size == 0:
                return lo - start
            keys = lo[open_] * (stop + 1) + hi[open_]
            for key in np.unique(keys):
                idx = open_[keys == key]
                a, b = int(lo[idx[0]]), int(hi[idx[0]])
                mid = (a + b) // 2
                inside = self._parallel(self._subset_data(a, mid), q[:, idx])
                hi[idx[inside]] = mid
                lo[idx[~inside]] = mid

    # --- continuous (segment) check --------------------------------------------------------------------
    def motion_bound_mm(self, delta_api: Sequence[float] | np.ndarray) -> float:
        """Upper bound on how far any point of any link moves along a joint-space straight line of delta."""
        d = np.abs(np.asarray(delta_api, dtype=float))
        return float(np.sum(d * self._radii_mm))

    def check_segment(
        self,
        config_a: Sequence[float] | np.ndarray,
        config_b: Sequence[float] | np.ndarray,
        *,
        max_step_deg: float = 2.0,
    ) -> SegmentResult:
        """Conservative check of the joint-interpolated segment a -> b.

        Conservative advancement: at each sample with clearance d, the next sample is placed where the motion
        bound of the step is at most d (d/2 for link-link pairs, both of which move), so nothing can touch
        between samples; steps are also capped at ``max_step_deg`` per joint so the reported minimum
        clearance is well sampled. A sample closer than ``contact_tolerance_mm`` counts as a collision.
        """
        self._ensure()
        a = np.asarray(config_a, dtype=float)
        b = np.asarray(config_b, dtype=float)
        delta = b - a
        full = self.motion_bound_mm(delta)
        span = float(np.max(np.abs(delta))) if delta.size else 0.0
        dt_cap = 1.0 if span == 0 else max_step_deg / span
        t, samples = 0.0, 0
        best: tuple[float, float, Pair | None] = (float("inf"), 0.0, None)
        while True:
            c = a + t * delta
            env, self_d, pair, hit = self._clearances(self.robot.to_q(c))
            samples += 1
            d = min(env, self_d)
            if hit or d < self.contact_tolerance_mm:
                return SegmentResult(True, c, t, pair, max(d, 0.0), samples)
            if d < best[0]:
                best = (d, t, pair)
            if t >= 1.0 or full == 0.0:
                break
            dt = min(env, self_d / 2.0) / full
            t = min(1.0, t + min(dt, dt_cap))
        d, tb, pair = best
        return SegmentResult(False, a + tb * delta, tb, pair, d, samples)

    def _clearances(self, q: np.ndarray) -> tuple[float, float, Pair | None, bool]:
        """(closest link-obstacle mm, closest link-link mm, closest or colliding pair, collision)."""
        res = self._check_q(q)
        if res.collision:
            return 0.0, 0.0, res.pair, True
        dists = np.array([r.min_distance for r in self.collision_data.distanceResults]) * MM_PER_M
        env = float(dists[~self._pair_is_self].min()) if (~self._pair_is_self).any() else float("inf")
        self_d = float(dists[self._pair_is_self].min()) if self._pair_is_self.any() else float("inf")
        return env, self_d, res.pair, False


def _geometry_data(cm: pin.GeometryModel) -> pin.GeometryData:
    """A GeometryData whose answers do not depend on the previous query.

    coal 3.0.3 requests default to ``enable_cached_gjk_guess = True`` (even with ``gjk_initial_guess =
    DefaultGuess``): GJK then starts from the last query's separating direction, and with a reused
    GeometryData (as in every pool) it was measured to miss real overlaps - ~1 in 1000 random configurations
    for cylinder-cylinder pairs, ~1 in 10^5 for box-box. With the cache off, reused data agrees with fresh data.
    """
    gd = pin.GeometryData(cm)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the flag is deprecated, yet still honoured
        for req in gd.collisionRequests:
            req.enable_cached_gjk_guess = False
        for dreq in gd.distanceRequests:
            if hasattr(dreq, "enable_cached_gjk_guess"):
                dreq.enable_cached_gjk_guess = False
    return gd


def _joint_radii_mm(robot: RobotModel) -> np.ndarray:
    """Per API joint: an upper bound (mm) on the distance from that joint's origin to any point of any link
    downstream of it (revolute), or 1 for prismatic joints (a point moves exactly as far as the joint).

    The bound chains joint offsets (triangle inequality) down to each geometry's bounding sphere, so it holds
    for every configuration of the downstream joints and is computed once per robot.
    """
    model, cm = robot.model, robot.collision_model
    reach = np.zeros(model.njoints)  # max extent of geometry attached to each joint, from its origin (m)
    for g in cm.geometryObjects:
        geo = g.geometry
        geo.computeLocalAABB()
        centre = g.placement.translation + g.placement.rotation @ np.asarray(geo.aabb_center)
        reach[g.parentJoint] = max(reach[g.parentJoint], float(np.linalg.norm(centre)) + geo.aabb_radius)
    # Walk leaves to root: a joint's reach covers its children's reach plus the offset to each child.
    total = reach.copy()
    for j in range(model.njoints - 1, 0, -1):
        parent = model.parents[j]
        offset = float(np.linalg.norm(model.jointPlacements[j].translation))
        total[parent] = max(total[parent], offset + total[j])
    radii = np.empty(robot.n_joints)
    for i, kind in enumerate(robot.kinds):
        joint_id = _joint_id_of_q(model, robot.q_index[i])
        radii[i] = 1.0 if kind is JointKind.PRISMATIC else total[joint_id] * MM_PER_M * np.pi / 180.0
    return radii  # mm per API unit (per degree for revolute)


def _joint_id_of_q(model: pin.Model, q_index: int) -> int:
    for j in range(1, model.njoints):
        if model.idx_qs[j] == q_index:
            return j
    raise ValueError(f"no joint at q index {q_index}")
