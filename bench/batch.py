"""The fleet batch against a serial `check` loop: 16 captures of 100k lines, both in the same run.

One command: `.venv/bin/python bench/batch.py [CAPTURES] [LINES]` (default 16 captures of 100,000 lines; `make
native` first for the compiled core, `RAPIDPLAN_PURE=1` for the pure-Python modules; the JSON's `core` says
which ran). It writes the captures with the real CaptureWriter (bench/check.py's realistic mix, one seed per
capture, so every capture has bytes of its own and none is deduplicated), then times:
- baseline: `rapidplan-analyzer check FILE --format json`, one process per capture one after the other: the
  shell loop the batch replaces;
- ours: `batch DIR --out OUT --workers 2` as the command runs it (`run_batch`: the local Dask cluster's start,
  the tasks, the Parquet dataset, the captures table and the page), into a fresh DIR.
`speedup` = baseline seconds / batch seconds (the issue's target is >= 1.8 on 2 cores); `peak_rss_mb_per_worker`
is the largest resident size a worker process reached. A third run of the batch into the same DIR must check
nothing (`rerun_checked` = 0). The last line is one JSON object. On a machine shared with other work the
figures move: the JSON says how loaded it was (`loadavg`). Linux shares CPU between sessions (autogroups), not
processes: on a machine that others keep busy, the worker processes share this session's slice and the wall
`speedup` cannot show the parallelism; `cpu_bound_speedup` (CPU seconds of the serial loop / of the busiest
worker) says what the same runs would give with a free core per worker.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def _load() -> float:
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):  # Windows
        return float("nan")


def main() -> None:
    from bench.check import generate

    n_caps = int(sys.argv[1]) if len(sys.argv) > 1 else 16
    n_lines = int(sys.argv[2]) if len(sys.argv) > 2 else 100_000
    corpus = Path(tempfile.gettempdir()) / f"rapidplan-bench-batch-{n_caps}x{n_lines}"
    if not (corpus / ".done").exists():
        shutil.rmtree(corpus, ignore_errors=True)
        corpus.mkdir(parents=True)
        t0 = time.perf_counter()
        for i in range(n_caps):
            generate(corpus / f"cell-{i:02d}.mcap", n_lines, seed=100 + i)
        (corpus / ".done").write_text("")
        print(f"generated {n_caps} captures of {n_lines:,} lines in {time.perf_counter() - t0:.1f} s", flush=True)
    files = sorted(corpus.glob("*.mcap"))
    load_before = _load()

    # baseline: a shell loop of `check`
    import resource

    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    for f in files:
        r = subprocess.run([sys.executable, "-m", "analyzer", "check", str(f), "--format", "json"],
                           capture_output=True, text=True, cwd=ROOT)
        if r.returncode not in (0, 1):
            raise SystemExit(f"check {f} failed: {r.stderr.strip()}")
    serial = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    serial_cpu = (cpu1.ru_utime + cpu1.ru_stime) - (cpu0.ru_utime + cpu0.ru_stime)
    print(f"serial check loop: {len(files)} captures in {serial:.1f} s", flush=True)

    # ours: the batch command's code path with a local cluster of 2 worker processes
    from analyzer import native
    from analyzer.fleet.run import run_batch

    out = Path(tempfile.mkdtemp(prefix="rapidplan-bench-batch-out-"))
    try:
        t0 = time.perf_counter()
        s = run_batch([str(corpus)], out, workers=2, echo=lambda m: print(m, flush=True))
        batch = time.perf_counter() - t0
        assert s.checked == len(files), s
        rss: dict[str, int] = {}
        cpu: dict[str, float] = {}
        for o in s.outcomes:
            rss[o.worker] = max(rss.get(o.worker, 0), o.peak_rss)
            cpu[o.worker] = cpu.get(o.worker, 0.0) + o.cpu_seconds
        task_seconds = sorted(o.seconds for o in s.outcomes)
        t0 = time.perf_counter()
        again = run_batch([str(corpus)], out, workers=2, echo=lambda m: None)
        rerun = time.perf_counter() - t0
    finally:
        shutil.rmtree(out, ignore_errors=True)
    load_after = _load()
    speedup = serial / batch
    # The same work in CPU seconds: the serial loop's processes (start-up included) against the busiest worker's
    # checks. What the wall clock would give if each worker had a core to itself; not a measurement of that.
    cpu_bound = serial_cpu / max(cpu.values())
    print(f"batch --workers 2:  {len(files)} captures in {batch:.1f} s ({s.lines / batch:,.0f} lines/s, "
          f"median task {task_seconds[len(task_seconds) // 2]:.2f} s) -> speedup {speedup:.2f} (target >= 1.8)")
    print("peak RSS per worker: " + ", ".join(f"{v / 2**20:.0f} MB" for v in rss.values()))
    print(f"CPU: serial loop {serial_cpu:.0f} s; per worker " + ", ".join(f"{v:.0f} s" for v in cpu.values())
          + f" -> {cpu_bound:.2f}x if each worker had a free core (wall speedup measured: {speedup:.2f})")
    print(f"re-run into the same DIR: {again.checked} checked in {rerun:.1f} s")
    print(f"load average {load_before:.1f} before, {load_after:.1f} after on {os.cpu_count()} cores: figures from a "
          "loaded machine move with its load" if max(load_before, load_after) > (os.cpu_count() or 1) else
          f"load average {load_before:.1f} / {load_after:.1f}")
    print(json.dumps({
        "bench": "batch", "captures": len(files), "lines_per_capture": n_lines, "serial_seconds": round(serial, 2),
        "batch_seconds": round(batch, 2), "speedup": round(speedup, 2), "target_speedup": 1.8,
        "batch_lines_per_s": round(s.lines / batch), "median_task_seconds": round(task_seconds[len(task_seconds) // 2], 3),
        "peak_rss_mb_per_worker": sorted(round(v / 2**20) for v in rss.values()), "workers": s.workers,
        "serial_cpu_seconds": round(serial_cpu, 1), "worker_cpu_seconds": sorted(round(v, 1) for v in cpu.values()),
        "cpu_bound_speedup": round(cpu_bound, 2), "rerun_checked": again.checked, "rerun_seconds": round(rerun, 2), "core": native.state,
        "loadavg": [round(load_before, 1), round(load_after, 1)], "cores": os.cpu_count(),
    }))


if __name__ == "__main__":
    main()
