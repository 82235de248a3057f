"""Start-up: wall time of `check` on a tiny capture, against `python -c pass` in the same run.

    python bench/startup.py [--runs N]

Run it with the Python of an install of the package (`pip install .`, or `.venv-wheel/bin/python` after `make
native`; `RAPIDPLAN_PURE=1` for the pure-Python core): each command runs in a fresh process from a scratch
directory, so the installed package is what starts. The rounds interleave the commands (a noisy machine slows
them all alike) and the figures are medians. The capture is captures/golden/clean.mcap (a short clean
session); `check --format json` is what a CI step runs (`check_no_cache`: the same with rules/ parsed every time,
RAPIDPLAN_CACHE_DIR=""), plain `check` adds the text report's tables.
Each run's CPU time (user + system) is reported beside its wall time: on a loaded machine it is the steadier
figure. The last line is one JSON object; `check_s` is the issue's figure (target: under 1 s wall).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 1.0
NO_CACHE = "(no rules cache)"  # marks the run that parses rules/ every time (RAPIDPLAN_CACHE_DIR="")


def _env() -> dict[str, str]:
    env = dict(os.environ)
    if importlib.util.find_spec("analyzer") is None:  # not installed: the checkout's modules
        env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _time(cmd: list[str], cwd: Path, env: dict[str, str]) -> tuple[float, float]:
    """Wall and CPU seconds of one run (CPU time is what a loaded machine inflates least)."""
    if cmd[-1] == NO_CACHE:
        cmd, env = cmd[:-1], {**env, "RAPIDPLAN_CACHE_DIR": ""}
    c, t = _cpu(), time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                       timeout=300)
    took, cpu = time.perf_counter() - t, _cpu() - c
    if p.returncode not in (0, 1):  # 1: the capture has an error finding, which is still a finished check
        raise SystemExit(f"{' '.join(cmd)}: exit {p.returncode}: {p.stderr.strip()[-500:]}")
    return took, cpu


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    a = ap.parse_args()
    env = _env()
    py = sys.executable
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        cap = d / "tiny.mcap"
        shutil.copy(ROOT / "captures" / "golden" / "clean.mcap", cap)
        cmds = {
            "python_pass": [py, "-c", "pass"],
            "version": [py, "-m", "analyzer", "--version"],
            "check": [py, "-m", "analyzer", "check", str(cap), "--format", "json"],
            "check_no_cache": [py, "-m", "analyzer", "check", str(cap), "--format", "json", NO_CACHE],
            "check_text": [py, "-m", "analyzer", "check", str(cap)],
        }
        core = subprocess.run(cmds["version"], cwd=d, env=env, capture_output=True, text=True).stdout.strip()
        lines = subprocess.run([py, "-m", "analyzer", "info", str(cap)], cwd=d, env=env, capture_output=True,
                               text=True).stdout
        _time(cmds["check"], d, env)  # warm the page cache and the bytecode caches: every later run starts alike
        times: dict[str, list[float]] = {k: [] for k in cmds}
        cpus: dict[str, list[float]] = {k: [] for k in cmds}
        for _ in range(a.runs):
            for k, cmd in cmds.items():
                wall, cpu = _time(cmd, d, env)
                times[k].append(wall)
                cpus[k].append(cpu)
    med = {k: statistics.median(v) for k, v in times.items()}
    cpu_med = {k: statistics.median(v) for k, v in cpus.items()}
    print(core)
    print(next((ln for ln in lines.splitlines() if ln.startswith("lines:")), "").strip())
    for k, v in times.items():
        print(f"{k:14} median {med[k]:.3f} s wall (min {min(v):.3f}, max {max(v):.3f}, {len(v)} runs), "
              f"{cpu_med[k]:.3f} s CPU")
    print(f"{'check':14} = check --format json; check_no_cache parses rules/ each time; check_text is plain check")
    print(f"check: {med['check']:.2f} s wall = {med['check'] / med['python_pass']:.1f}x `python -c pass` "
          f"({med['check'] - med['python_pass']:.2f} s of our own); target < {TARGET_S:.0f} s: "
          f"{'met' if med['check'] < TARGET_S else 'NOT met'} on this machine (2 cores, shared: see the spread)")
    print(json.dumps({"bench": "startup", "check_s": round(med["check"], 3),
                      "check_text_s": round(med["check_text"], 3), "check_no_cache_s": round(med["check_no_cache"], 3),
                      "version_s": round(med["version"], 3),
                      "python_pass_s": round(med["python_pass"], 3), "check_cpu_s": round(cpu_med["check"], 3),
                      "python_pass_cpu_s": round(cpu_med["python_pass"], 3),
                      "check_ratio": round(med["check"] / med["python_pass"], 1),
                      "check_own_s": round(med["check"] - med["python_pass"], 3), "target_s": TARGET_S,
                      "met": med["check"] < TARGET_S, "runs": a.runs, "core": core}))


if __name__ == "__main__":
    main()
