"""Replay speed: a 1-hour capture with 3,000 moves, checked with and without the demo cell.

    .venv/bin/python bench/replay_capture.py [--moves 3000]

Writes a synthetic capture (the demo pick-and-place cycle as direct joint moves, a GetJointConfiguration after
each, every 10th cycle a roadmap move; 1.2 s per move = 1 hour for 3,000) through the real CaptureWriter, then
times `check_capture` without a cell (RP1xx-RP5xx only) and with the demo cell (plus RP4xx). The last line is
JSON. The issue's target: under 30 s with the cell.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parents[1]))  # after site-packages: an installed analyzer wins

from analyzer.cell import load_cell
from analyzer.checks.run import check_capture
from analyzer.checks.script import Script, write_capture
from analyzer.protocol.loader import load_spec

CYCLE = ("pick_approach", "pick", "pick_approach", "place_approach", "place", "place_approach", "home")


def make_capture(path: Path, moves: int) -> Path:
    cell = load_cell()
    targets = cell.robot("robot1").targets
    s = Script().open(1)
    i = 0
    for k in range(moves):
        name = CYCLE[k % len(CYCLE)]
        mt = "roadmap" if (k // len(CYCLE)) % 10 == 9 else "direct"
        i += 1
        s.client(1, f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: {name}, move_type: {mt}}}}}",
                 after=0.05)
        s.controller(1, f"{{topic: Move, type: Response, id: {i}, data: {{seq: {k + 1}}}}}", after=0.005)
        s.controller(1, f"{{topic: Move, type: DelayedResponse, id: {i}, data: {{seq: {k + 1}}}}}", after=1.1)
        i += 1
        q = ", ".join(f"{v:.2f}" for v in targets[name])
        s.client(1, f"{{topic: GetJointConfiguration, id: {i}, data: {{robot_name: robot1}}}}", after=0.02)
        s.controller(1, f"{{topic: GetJointConfiguration, type: Response, id: {i}, data: {{joints: [{q}]}}}}",
                     after=0.005)
    s.close(1)
    return write_capture(path, s.records)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--moves", type=int, default=3000)
    a = ap.parse_args()
    spec = load_spec()
    with tempfile.TemporaryDirectory() as d:
        path = make_capture(Path(d) / "bench.mcap", a.moves)
        t0 = time.perf_counter()
        plain = check_capture([path], spec, session=False)
        t1 = time.perf_counter()
        cell = load_cell()
        t2 = time.perf_counter()
        kin = check_capture([path], spec, session=False, cell=cell)
        t3 = time.perf_counter()
    rp4 = sum(g.count for g in kin.groups if g.first.code.startswith("RP4"))
    print(f"{a.moves} moves, {plain.lines} lines: check {t1 - t0:.2f} s without a cell, {t3 - t2:.2f} s with the"
          f" demo cell (+{t2 - t1:.2f} s cell load); {rp4} RP4xx findings")
    print(json.dumps({"bench": "replay_capture", "moves": a.moves, "lines": plain.lines, "check_s": round(t1 - t0, 3),
                      "check_cell_s": round(t3 - t2, 3), "cell_load_s": round(t2 - t1, 3), "rp4_findings": rp4}))


if __name__ == "__main__":
    main()
