"""One Dask task: check one capture exactly as `check --format json` does, and return plain data.

The task runs in a worker process (a LocalCluster process on a laptop, a `dask worker` on a cluster): it
loads the spec and the cell once per process, calls `check_capture` (the one checking path, with spec-diff's
rows collected in the same pass) and returns the `check --format json` document plus what the fleet tables
need. It never raises for a bad capture: an unreadable one comes back with `error` set, so one damaged upload
is a row of the batch, never its crash.
"""

from __future__ import annotations

import functools
import os
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import analyzer
from analyzer.fleet.inputs import rules_version


@dataclass(frozen=True, slots=True)
class Job:
    name: str
    paths: tuple[str, ...]
    cell: str | None = None  # the cell file for this capture's cell id, from the cell map
    overlay: str | None = None  # the site's rules overlay (batch --rules-overlay), a path the worker can read


@dataclass(slots=True)
class Outcome:
    name: str
    doc: dict[str, Any] | None  # the `check --format json` document; None when the capture could not be read
    error: str | None = None  # why it could not be read (one line), or an internal error
    problems: list[str] = field(default_factory=list)  # damaged files that were recovered (RP503)
    first_ns: int | None = None
    last_ns: int | None = None
    spec_diff: dict[str, int] | None = None  # agree / disagree / unobserved
    tool_version: str = ""
    rules_version: str = ""
    seconds: float = 0.0
    cpu_seconds: float = 0.0  # of the checking thread: what the check cost, however loaded the machine was
    worker: str = ""
    peak_rss: int = 0  # bytes, of the worker process so far
    retry: bool = False  # our failure, not the capture's: not kept as a result, the next batch tries again


@functools.lru_cache(maxsize=4)
def _spec(overlay: str | None, mtime_ns: int) -> Any:
    from analyzer.checks.registry import verify_registry
    from analyzer.protocol.loader import load_spec

    spec = load_spec(None, Path(overlay) if overlay is not None else None)
    verify_registry(spec)
    return spec


@functools.lru_cache(maxsize=8)
def _cell(path: str, mtime_ns: int) -> Any:
    from analyzer.cell import load_cell

    return load_cell(path)


def _peak_rss() -> int:
    try:
        import resource
    except ImportError:  # Windows: the peak working set
        import psutil  # a dependency of distributed

        return int(getattr(psutil.Process().memory_info(), "peak_wset", 0))
    kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return kb if sys.platform == "darwin" else kb * 1024


def _worker() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().address)
    except (ImportError, ValueError):
        return f"pid {os.getpid()}"


def run(job: Job) -> Outcome:
    """Check one capture. Exceptions of our own code become an `error` outcome, not a failed task."""
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    t0 = time.perf_counter()
    c0 = time.thread_time()
    out = Outcome(job.name, None, tool_version=analyzer.__version__, worker=_worker())
    try:
        out = _check(job, out)
    except Exception as e:  # a bug must cost one capture, not the batch; the row says what happened
        out.doc = None
        out.error = f"internal error: {type(e).__name__}: {e}"
        out.retry = True
    out.seconds = time.perf_counter() - t0
    out.cpu_seconds = time.thread_time() - c0
    out.peak_rss = _peak_rss()
    return out


def _check(job: Job, out: Outcome) -> Outcome:
    from analyzer.capture.format import CaptureError, is_pcap_path
    from analyzer.checks.config import load_config
    from analyzer.checks.output import to_json
    from analyzer.checks.run import check_capture
    from analyzer.protocol.spec import SpecError

    try:
        spec = _spec(job.overlay, Path(job.overlay).stat().st_mtime_ns if job.overlay is not None else 0)
    except (SpecError, OSError) as e:
        out.error = f"--rules-overlay: {e}"
        out.retry = True  # the overlay, not the capture: fixed, it is checked again
        return out
    out.rules_version = rules_version(spec.source_dir, spec.version)
    cell = None
    if job.cell is not None:
        from analyzer.cell import CellError

        try:
            cell = _cell(job.cell, Path(job.cell).stat().st_mtime_ns)
        except (CellError, OSError) as e:
            out.error = f"cell {job.cell}: {e}"
            out.retry = True  # the cell map's file, not the capture: fixed, it is checked again
            return out
    cfg = load_config(None).with_options(None, None, False)  # what `check` runs with no option given
    with tempfile.TemporaryDirectory(prefix="rapidplan-batch-") as tmp:
        try:
            paths = [Path(p) for p in job.paths]
            if len(paths) == 1 and is_pcap_path(paths[0]):  # a passive capture: imported here, removed after
                from analyzer.capture.pcapimport import import_pcap

                import_pcap(paths[0], Path(tmp) / "imported.mcap", writer_process=False)  # the cores are busy
                paths = [Path(tmp) / "imported.mcap"]
            result = check_capture(paths, spec, cfg, job.name, session=False, cell=cell, spec_diff=True)
        except (CaptureError, SpecError) as e:
            out.error = str(e)
            return out
        except OSError as e:
            out.error = f"{job.name}: cannot read ({e.strerror or e})"
            return out
    out.doc = to_json(result)
    out.problems = list(result.problems)
    out.first_ns, out.last_ns = result.first_ns, result.last_ns
    if result.spec_diff is not None:
        out.spec_diff = result.spec_diff.summary()
    return out
