"""A deterministic, realistic mix of RapidPlan request and reply lines, shared by the benchmarks."""

from __future__ import annotations

import random
from collections.abc import Iterator

TARGETS = ["home", "pick_approach", "pick", "place_approach", "place", "fixture_clip"]


def client_lines(rng: random.Random, n: int) -> Iterator[str]:
    for i in range(n):
        r = rng.random()
        rid = f"robot{rng.randint(1, 2)}"
        if r < 0.35:
            yield (f"{{topic: Move, id: {i}, data: {{robot_name: {rid}, target: {rng.choice(TARGETS)}, "
                   f"move_type: {rng.choice(['roadmap', 'direct'])}, speed: {rng.uniform(0.1, 1):.2f}}}}}")
        elif r < 0.45:
            pose = ", ".join(f"{rng.uniform(-900, 900):.3f}" for _ in range(6))
            yield f"{{topic: Move, id: {i}, data: {{robot_name: {rid}, pose: [{pose}], move_type: direct, interp: linear}}}}"
        elif r < 0.7:
            yield f"{{topic: GetJointConfiguration, id: {i}, data: {{robot_name: {rid}}}}}"
        elif r < 0.8:
            yield f"{{topic: GetTCPPose, id: {i}, data: {{robot_name: {rid}}}}}"
        elif r < 0.9:
            yield "{topic: GetMode}"
        elif r < 0.95:
            yield f"{{topic: SetMaxLinearSpeed, id: {i}, data: {{robot_name: {rid}, speed: 500, reset: false}}}}"
        else:
            yield f"{{topic: ClearFaults, data: {{reset_connection: {rng.choice(['yes', 'no', 'on', '0'])}}}}}"


def controller_lines(rng: random.Random, n: int) -> Iterator[str]:
    seq = 1000
    for i in range(n):
        r = rng.random()
        if r < 0.25:
            seq += 1
            yield f"{{topic: Move, type: Response, id: {i}, data: {{seq: {seq}}}}}"
        elif r < 0.45:
            yield f"{{topic: Move, type: DelayedResponse, id: {i}, data: {{seq: {seq}}}}}"
        elif r < 0.65:
            joints = ", ".join(f"{rng.uniform(-180, 180):.4f}" for _ in range(6))
            yield f"{{topic: GetJointConfiguration, type: Response, id: {i}, data: {{joints: [{joints}]}}}}"
        elif r < 0.75:
            joints = ",".join(f"{rng.uniform(-180, 180):.4f}" for _ in range(6))
            yield f"GetJointConfiguration,0,{joints}"
        elif r < 0.85:
            yield f"MoveResult,0,{seq}"
        elif r < 0.95:
            yield "{topic: GetMode, type: Response, data: {mode: OPERATION}}"
        else:
            yield "{topic: ClearFaults,type: Response,error: {code:1004,msg:FAILED_TO_CLEAR_FAULTS}}"


def mixed(n: int, seed: int = 1) -> list[tuple[str, str]]:
    """n lines as (direction, text), about half requests and half replies."""
    rng = random.Random(seed)
    reqs = client_lines(rng, n // 2)
    reps = controller_lines(rng, n - n // 2)
    out: list[tuple[str, str]] = []
    for a, b in zip(reqs, reps, strict=False):
        out.append(("client", a))
        out.append(("controller", b))
    return out
