"""A deterministic, realistic mix of RapidPlan request and reply lines, shared by the benchmarks."""

from __future__ import annotations

import random
from collections.abc import Callable, Iterator

TARGETS = ["home", "pick_approach", "pick", "place_approach", "place", "fixture_clip"]
CELL_TARGETS = TARGETS[:5]  # the demo cell's targets (the capture corpora of check and foxglove)


def exchange(put: Callable[..., None], rng: random.Random, c: int, csv: bool, robot: str, i: int, seq: int) -> int:
    """One exchange of a PLC on connection `c` (its replies in CSV when `csv`), as the check and Foxglove corpora
    write them: `put(connection, direction, text[, terminator])`. Returns the last seq announced."""
    from analyzer.protocol.framer import Terminator
    from analyzer.protocol.records import Direction

    C, R = Direction.CLIENT, Direction.CONTROLLER
    r = rng.random()
    if r < 0.30:  # a move: request, Response with seq, Feedback now and then, DelayedResponse
        seq += 1
        target = rng.choice(CELL_TARGETS)
        put(c, C, f"{{topic: Move, data: {{robot_name: {robot}, target: {target}, move_type: direct}}}}")
        put(c, R, f"Move,0,{seq}" if csv else f"{{topic: Move, type: Response, data: {{seq: {seq}}}}}")
        if rng.random() < 0.2:
            put(c, R, f"MoveFeedback,0,{seq}" if csv else f"{{topic: Move, type: Feedback, data: {{seq: {seq}}}}}")
        put(c, R, f"MoveResult,0,{seq}" if csv else f"{{topic: Move, type: DelayedResponse, data: {{seq: {seq}}}}}")
    elif r < 0.55:
        put(c, C, f"{{topic: GetJointConfiguration, data: {{robot_name: {robot}}}}}")
        joints = [f"{rng.uniform(-170, 170):.2f}" for _ in range(6)]
        put(c, R, "GetJointConfiguration,0," + ",".join(joints) if csv else
            f"{{topic: GetJointConfiguration, type: Response, data: {{joints: [{', '.join(joints)}]}}}}")
    elif r < 0.75:
        put(c, C, "{topic: GetMode}")
        put(c, R, "GetMode,0,OPERATION" if csv else "{topic: GetMode, type: Response, data: {mode: OPERATION}}")
    elif r < 0.85:
        pose = ", ".join(f"{rng.uniform(-900, 900):.1f}" for _ in range(6))
        put(c, C, f"{{topic: GetTCPPose, id: {i}, data: {{robot_name: {robot}}}}}")
        put(c, R, f"GetTCPPose,0,{pose.replace(' ', '')}" if csv else
            f"{{topic: GetTCPPose, type: Response, id: {i}, data: {{pose: [{pose}]}}}}")
    elif r < 0.93:
        put(c, C, f"{{topic: SetMaxLinearSpeed, data: {{robot_name: {robot}, speed: 500}}}}")
        put(c, R, "SetMaxLinearSpeed,0" if csv else "{topic: SetMaxLinearSpeed, type: Response}")
    elif r < 0.97:  # the same PLC mistake every cycle: a misspelled key, LF only
        put(c, C, f"{{topic: Move, data: {{robot_name: {robot}, target: pick, sped: 0.5}}}}", Terminator.LF)
        seq += 1
        put(c, R, f"Move,0,{seq}" if csv else f"{{topic: Move, type: Response, data: {{seq: {seq}}}}}")
        put(c, R, f"MoveResult,0,{seq}" if csv else f"{{topic: Move, type: DelayedResponse, data: {{seq: {seq}}}}}")
    else:  # a failed request with its code
        put(c, C, f"{{topic: Move, data: {{robot_name: {robot}, target: nowhere}}}}")
        put(c, R, "Move,3102" if csv else "{topic: Move, type: Response, error: {code: 3102, msg: TARGET_NOT_FOUND}}")
    return seq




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
