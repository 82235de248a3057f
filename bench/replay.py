"""Replay benchmark: configurations per second through CollisionChecker.check_many on the demo cell, against
the raw pinocchio batch call (pin.computeCollisionsInParallel over a pin.GeometryPool) on the same geometry,
the same configurations and the same thread count, in the same process. Medians of several runs (the
machine is small and noisy). The last line is one JSON object for CI.

    .venv/bin/python bench/replay.py [--n 200000] [--runs 5] [--threads 2]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np
import pinocchio as pin

from analyzer.cell import load_cell


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200_000)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()

    cell = load_cell()
    robot = cell.robot("robot1")
    checker = cell.checker("robot1", threads=args.threads)
    rng = np.random.default_rng(0)
    configs = rng.uniform(robot.lower, robot.upper, (args.n, robot.n_joints))

    # The baseline answers only "does configuration i collide?" (stop at the first colliding pair), with the
    # very geometry model and collision pairs the checker uses.
    pool = pin.GeometryPool(checker.model, checker.collision_model, args.threads)
    # The same, but with the collision requests the checker uses (coal's cached GJK guess off, see
    # analyzer/cell/collision.py): shows what that correctness fix costs on its own.
    pool_same = pin.GeometryPool(checker.model, checker.collision_model, args.threads)
    pool_same.update(checker.collision_data)
    q = robot.to_q_many(configs)

    def raw() -> np.ndarray:
        return np.asarray(pin.computeCollisionsInParallel(args.threads, pool, q, True))

    def raw_same() -> np.ndarray:
        return np.asarray(pin.computeCollisionsInParallel(args.threads, pool_same, q, True))

    def ours() -> np.ndarray:
        return checker.check_many(configs).collision

    # Not asserted equal: with pinocchio's default requests coal reuses the previous GJK guess and misses a
    # real overlap now and then (about 1 in 10^5 configurations here); the checker turns that cache off.
    disagree = int(np.count_nonzero(raw() != ours()))
    assert (raw_same() == ours()).all(), "checker and raw pinocchio (same requests) disagree on collisions"
    t_raw, t_same, t_ours = [], [], []
    for _ in range(args.runs):  # interleaved so drift on a noisy machine hits all alike
        for fn, times in ((raw, t_raw), (raw_same, t_same), (ours, t_ours)):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
    res = checker.check_many(configs)
    raw_rate = args.n / statistics.median(t_raw)
    our_rate = args.n / statistics.median(t_ours)

    print(f"demo cell robot1: {len(checker.pair_names)} collision pairs, {args.n} random in-limit configs, "
          f"{args.threads} threads, median of {args.runs}")
    print(f"  colliding {res.collision.mean():.1%}, within {checker.horizon_mm:g} mm "
          f"{np.isfinite(res.min_distance_mm).mean() - res.collision.mean():.1%}, "
          f"verdicts differing from the raw call (pinocchio defaults): {disagree}")
    print(f"{'':28}{'configs/s':>12}{'min s':>9}{'median s':>10}")
    print(f"{'raw computeCollisionsInParallel':28}{raw_rate:12.0f}{min(t_raw):9.3f}{statistics.median(t_raw):10.3f}")
    same_rate = args.n / statistics.median(t_same)
    print(f"{'  same, cached GJK guess off':28}{same_rate:12.0f}{min(t_same):9.3f}{statistics.median(t_same):10.3f}")
    print(f"{'check_many':28}{our_rate:12.0f}{min(t_ours):9.3f}{statistics.median(t_ours):10.3f}")
    print(json.dumps({"bench": "replay", "configs_per_s": round(our_rate), "raw_configs_per_s": round(raw_rate),
                      "ratio": round(our_rate / raw_rate, 3)}))


if __name__ == "__main__":
    main()
