"""Speed of `export --foxglove`: lines/s and robot samples/s over a 1M-line capture with the demo cell.

One command: `.venv/bin/python bench/foxglove.py [--lines 1000000] [--budget 900]` (`make native` first for the
compiled core; `RAPIDPLAN_PURE=1` times the pure-Python modules; the JSON's `core` says which ran).

The corpus is bench/check.py's mix (4 connections, one in CSV, GetMode / GetJointConfiguration / GetTCPPose /
SetMaxLinearSpeed, a misspelled key every cycle, failed requests) with one change the kinematics needs: robot1,
the demo cell's robot, is driven by connection 1 as a PLC would, move after move between the cell's targets
(direct joint and roadmap moves of about a second, Feedback now and then, GetJointConfiguration answering
where the robot really is), while the other connections keep talking meanwhile. (bench/check.py's random joint
replies teleport the robot into the table: the replay's RP4xx path checks then dominate, which is the
kinematics' benchmark, not this one.)

Timed, each in a fresh process on the same file:
- baseline: `check --cell` as it runs (check_capture with the cell: the same checker and kinematic replay the
  export runs, no Foxglove);
- export: `export --foxglove --cell` (export_capture with the cell);
- export-lines: `export --foxglove` without a cell (lines, findings, mode, state only), against `check` alone.

On a slow machine the run scales itself down: a 20k-line calibration estimates the time, and when the four runs
would exceed --budget seconds the corpus is cut to fit; the JSON then says `scaled_down` and the lines it had
been asked for. The last line is one JSON object.
"""

from __future__ import annotations

import argparse
import json
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Run as a script, this file's folder comes first on sys.path, and this file would shadow the foxglove SDK.
sys.path[:] = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]
sys.path.insert(0, str(ROOT))



def generate(path: Path, n_lines: int, seed: int = 7) -> None:
    from analyzer.capture.writer import CaptureWriter
    from analyzer.cell import load_cell
    from analyzer.protocol.framer import Line, Terminator
    from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord
    from bench.corpus import CELL_TARGETS, exchange

    targets = {k: [f"{v:.2f}" for v in q] for k, q in load_cell().robot("robot1").targets.items()}
    rng = random.Random(seed)
    w = CaptureWriter(path, {"listen": "bench", "upstream": "bench"}, queue_size=50_000_000, queue_bytes=1 << 40,
                      foxglove_log=False)
    t = 1_700_000_000_000_000_000
    conns = 4
    idx = {(c, d): 0 for c in range(1, conns + 1) for d in Direction}
    seq = 0
    lines = 0
    C, R = Direction.CLIENT, Direction.CONTROLLER

    def put(c: int, d: Direction, text: str, term: Terminator = Terminator.CRLF) -> None:
        nonlocal t, lines
        idx[(c, d)] += 1
        t += rng.randint(200_000, 3_000_000)
        w.submit(LineRecord(c, d, t, Line(idx[(c, d)], text.encode(), term)))
        lines += 1

    for c in range(1, conns + 1):
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.OPEN, f"10.0.0.{c}:5000", "10.0.0.100:9999"))
    csv_conn = 4
    put(csv_conn, C, "{topic: SetResponseType, data: {response_type: csv}}")
    put(csv_conn, R, "SetResponseType,0")
    put(1, C, "{topic: GetJointConfiguration, data: {robot_name: robot1}}")
    put(1, R, f"{{topic: GetJointConfiguration, type: Response, data: {{joints: [{', '.join(targets['home'])}]}}}}")
    where = "home"
    robot1_busy_until = 0
    robot1_done: tuple[int, str] | None = None  # (seq, target) of the move under way
    i = 0
    while lines < n_lines:
        if robot1_done is None and t >= robot1_busy_until:  # the PLC on connection 1: next move, or a query
            if rng.random() < 0.3:
                put(1, C, "{topic: GetJointConfiguration, data: {robot_name: robot1}}")
                put(1, R, "{topic: GetJointConfiguration, type: Response, data: {joints: ["
                    + ", ".join(targets[where]) + "]}}")
            target = rng.choice([x for x in CELL_TARGETS if x != where])
            kind = rng.choice(["direct, interp: joint", "roadmap"])
            seq += 1
            put(1, C, f"{{topic: Move, data: {{robot_name: robot1, target: {target}, move_type: {kind}}}}}")
            put(1, R, f"{{topic: Move, type: Response, data: {{seq: {seq}}}}}")
            robot1_done = (seq, target)
            robot1_busy_until = t + rng.randint(600_000_000, 1_500_000_000)
            continue
        if robot1_done is not None and t >= robot1_busy_until:
            s, target = robot1_done
            put(1, R, f"{{topic: Move, type: DelayedResponse, data: {{seq: {s}}}}}")
            where, robot1_done = target, None
            robot1_busy_until = t + rng.randint(50_000_000, 300_000_000)  # the PLC's own cycle
            continue
        c = rng.randint(2, conns)  # the rest of the cell meanwhile (robot2 is not in the demo cell)
        csv = c == csv_conn
        i += 1
        seq = exchange(put, rng, c, csv, "robot2", i, seq)
    for c in range(1, conns + 1):
        t += 1000
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.CLOSE, f"10.0.0.{c}:5000", "10.0.0.100:9999", None, "eof"))
    w.close()


def measure(which: str, path: Path) -> None:
    from analyzer import native
    from analyzer.cell import load_cell
    from analyzer.protocol.loader import load_spec

    spec = load_spec()
    cell = load_cell() if which in ("baseline", "export") else None
    t0 = time.perf_counter()
    extra: dict[str, object] = {}
    if which.startswith("baseline"):
        from analyzer.checks.run import check_capture, tune_gc_for_batch

        tune_gc_for_batch()
        r = check_capture([path], spec, session=False, cell=cell)
        lines = r.lines
        extra["findings"] = r.groups.total
    else:
        from analyzer.foxglove.export import export_capture

        out = path.with_name(f"{path.stem}.{which}.foxglove.mcap")
        st = export_capture([path], out, spec, cell)
        lines = st.lines
        extra.update(findings=st.findings, moves=st.moves, robot_samples=st.robot_samples, messages=st.messages,
                     mb=round(out.stat().st_size / 1e6, 1))
    dt = time.perf_counter() - t0
    if cell is not None and which == "export":
        extra["sample_path_per_s"] = _sample_path(cell, path.with_name("samples.mcap"))
    print(json.dumps({"seconds": dt, "lines": lines, "core": native.state, **extra}))


def _sample_path(cell: object, out: Path, n: int = 5000) -> float:
    """Robot samples/s of the sample path alone (forward kinematics, FrameTransforms + JointStates of every link,
    both logged to an MCAP), over configurations along the demo's pick -> place line."""
    import foxglove
    import numpy as np
    from foxglove.channels import FrameTransformsChannel, JointStatesChannel

    from analyzer.foxglove.scene import RobotScene, frame_names

    robot = cell.robot("robot1")  # type: ignore[attr-defined]
    scene = RobotScene("robot1", robot, frame_names(cell)["robot1"])  # type: ignore[arg-type]
    ctx = foxglove.Context()
    writer = foxglove.open_mcap(out, allow_overwrite=True, context=ctx)
    tf, js = FrameTransformsChannel("/tf", context=ctx), JointStatesChannel("/js", context=ctx)
    a, b = robot.targets["pick"], robot.targets["place"]
    qs = [a + (b - a) * k / n for k in range(n)]
    t0 = time.perf_counter()
    for k, q in enumerate(qs):
        t = 1_700_000_000_000_000_000 + k * 33_000_000
        tf.log(scene.transforms(np.asarray(q), t), log_time=t)
        js.log(scene.joint_states(np.asarray(q), t), log_time=t)
    dt = time.perf_counter() - t0
    writer.close()
    return round(n / dt)


def _child(which: str, path: Path) -> dict:
    out = subprocess.run([sys.executable, __file__, "--measure", which, str(path)], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=1_000_000)
    ap.add_argument("--budget", type=float, default=900.0, help="seconds for the four timed runs at most")
    ap.add_argument("--measure", nargs=2, metavar=("WHICH", "PATH"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.measure:
        measure(args.measure[0], Path(args.measure[1]))
        return
    with tempfile.TemporaryDirectory() as tmp:
        lines = args.lines
        scaled = False
        calib = Path(tmp) / "calibrate.mcap"
        generate(calib, min(20_000, lines))
        per_line = sum(_child(w, calib)["seconds"] for w in ("baseline", "export", "baseline-lines", "export-lines")) / min(20_000, lines)
        if per_line * lines > args.budget:
            lines = max(20_000, int(args.budget / per_line))
            scaled = True
            print(f"slow machine: {per_line * 1e6:.0f} us per line for the four runs; scaled down from "
                  f"{args.lines:,} to {lines:,} lines to fit {args.budget:g} s", file=sys.stderr)
        path = Path(tmp) / "corpus.mcap"
        t0 = time.perf_counter()
        generate(path, lines)
        print(f"corpus: {lines:,} lines in {time.perf_counter() - t0:.1f} s", file=sys.stderr)
        base = _child("baseline", path)
        exp = _child("export", path)
        base_lines = _child("baseline-lines", path)
        exp_lines = _child("export-lines", path)
        for name, r in (("check --cell", base), ("export --foxglove --cell", exp), ("check", base_lines),
                        ("export --foxglove", exp_lines)):
            print(f"{name:26s} {r['seconds']:8.2f} s  {r['lines'] / r['seconds']:10,.0f} lines/s", file=sys.stderr)
        print(json.dumps({
            "lines": exp["lines"],
            "requested_lines": args.lines,
            "scaled_down": scaled,
            "core": exp["core"],
            "lines_per_s": round(exp["lines"] / exp["seconds"]),
            "robot_samples": exp["robot_samples"],
            "robot_samples_per_s": round(exp["robot_samples"] / exp["seconds"]),
            "sample_path_per_s": exp["sample_path_per_s"],
            "moves": exp["moves"],
            "export_seconds": round(exp["seconds"], 2),
            "baseline_check_cell_seconds": round(base["seconds"], 2),
            "export_vs_check_cell": round(exp["seconds"] / base["seconds"], 2),
            "lines_only_lines_per_s": round(exp_lines["lines"] / exp_lines["seconds"]),
            "lines_only_vs_check": round(exp_lines["seconds"] / base_lines["seconds"], 2),
            "export_mb": exp["mb"],
            "machine": "2 cores shared with other jobs: ratios within one run are the figures to compare",
        }))


if __name__ == "__main__":
    main()
