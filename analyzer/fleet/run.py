"""The batch: plan what needs checking, run it as Dask tasks, write the tables and the fleet page.

How this works: every capture gets a key (content hash + tool, rules and overlay versions + cell fingerprint).
A capture whose key is in the previous captures table is not checked again: under its own name nothing is
written, under another name (moved, copied) its findings are copied. The remaining captures are grouped by key
(the same bytes given twice are checked once) and each key becomes one Dask task (`analyzer.fleet.task.run`) on
a local cluster of worker processes (one thread each: the checker is pure Python and holds the GIL) or on the
scheduler given. Results are written as they arrive, so the memory of the client is bounded by one capture's
findings; the captures table and the page are written at the end.
"""

from __future__ import annotations

import logging
import os
import shlex
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import analyzer
from analyzer.fleet.inputs import (
    CaptureInput,
    cell_fingerprint,
    content_hash,
    discover,
    load_cell_map,
    overlay_version,
    result_key,
    rules_version,
)
from analyzer.fleet.store import FAIL, PASS, UNKNOWN, UNREADABLE, Store, capture_id, day_of, finding_rows
from analyzer.fleet.task import Job, Outcome
from analyzer.fleet.task import run as run_task

Echo = Callable[[str], None]


@dataclass
class BatchSummary:
    captures: int = 0
    checked: int = 0  # tasks run in this batch (distinct keys)
    reused: int = 0  # captures whose results were already in DIR
    verdicts: dict[str, int] = field(default_factory=dict)
    lines: int = 0
    seconds: float = 0.0
    dashboard: str | None = None
    workers: int = 0
    outcomes: list[Outcome] = field(default_factory=list)  # of the tasks run (for benchmarks and tests)


@dataclass
class _Planned:
    capture: CaptureInput
    content: str
    key: str
    cell: Path | None
    cell_fp: str


def verdict_of(out: Outcome) -> str:
    if out.doc is None:
        return UNREADABLE
    return FAIL if out.doc["summary"]["error"] else PASS


def report_command(name: str, cell: str | None, out_dir: Path) -> str:
    """The command that writes this capture's HTML report (shown on the fleet page)."""
    parts = ["rapidplan-analyzer", "report", name]
    if cell:
        parts += ["--cell", cell]
    parts += ["-o", str(out_dir.resolve() / "reports" / f"{capture_id(name)}.html")]
    return shlex.join(parts)


def run_batch(
    args: Sequence[str],
    out_dir: Path,
    cell_map: Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    echo: Echo | None = None,
    overlay_path: Path | None = None,
) -> BatchSummary:
    """Check every capture named by `args` into `out_dir`; raises FleetInputError for bad arguments."""
    from analyzer.protocol.loader import load_spec

    say = echo or (lambda s: print(s, file=sys.stderr, flush=True))
    started = time.perf_counter()
    batch_id = datetime.now(UTC).strftime("%Y%m%dT%H%M%S.%fZ")
    now = datetime.now(UTC)
    inputs = discover(args)
    cells = load_cell_map(cell_map) if cell_map is not None else {}
    spec = load_spec(None, overlay_path)  # a bad overlay fails here, once, before any task
    overlay = overlay_version(overlay_path) if overlay_path is not None else ""
    tool = analyzer.__version__
    rules = rules_version(spec.source_dir, spec.version)
    store = Store(out_dir)
    store.prepare()
    prev = store.load()
    by_key: dict[str, str] = {}
    for name, row in prev.items():
        if row.get("key"):
            by_key.setdefault(row["key"], name)

    fps: dict[Path, str] = {}
    plan: list[_Planned] = []
    for c in inputs:
        old = prev.get(c.name)
        content = old["content_hash"] if old and old.get("file_stat") == c.stat else content_hash(c.paths)
        cell = cells.get(c.cell_id) if c.cell_id else None
        fp = ""
        if cell is not None:
            fp = fps[cell] if cell in fps else fps.setdefault(cell, cell_fingerprint(cell))
        plan.append(_Planned(c, content, result_key(content, tool, rules, overlay, fp), cell, fp))

    rows: dict[str, dict[str, Any]] = {n: dict(r) for n, r in prev.items()}
    for r in rows.values():
        r["previous_verdict"] = r.get("verdict")  # rows not in this batch did not change
    summary = BatchSummary(captures=len(plan))
    todo: dict[str, list[_Planned]] = {}
    for p in plan:
        old = prev.get(p.capture.name)
        if old is not None and old.get("key") == p.key:
            row = rows[p.capture.name]
            row.update(seen_in_batch=batch_id, file_stat=p.capture.stat)
            summary.reused += 1
            continue
        if p.key in by_key:  # the same bytes, checked before under another name
            src = prev[by_key[p.key]]
            _copy(store, src, p, rows, batch_id, out_dir)
            summary.reused += 1
            continue
        todo.setdefault(p.key, []).append(p)

    say(f"batch: {len(plan)} captures, {summary.reused} already checked, {len(todo)} to check")
    if todo:
        _run_tasks(todo, store, rows, prev, summary, batch_id, now, out_dir, overlay,
                   str(overlay_path.resolve()) if overlay_path is not None else None, workers, scheduler, say,
                   tool, rules)
    for r in rows.values():
        if r.get("seen_in_batch") != batch_id:
            continue
        summary.verdicts[r["verdict"]] = summary.verdicts.get(r["verdict"], 0) + 1
    store.write_captures(rows.values())
    from analyzer.fleet.page import write_page

    write_page(store, batch_id)
    summary.seconds = time.perf_counter() - started
    return summary


def _base(p: _Planned, overlay: str, tool: str, rules: str) -> dict[str, Any]:
    c = p.capture
    return {"capture": c.name, "site": c.site or UNKNOWN, "cell_id": c.cell_id, "controller": c.controller,
            "tool_version": tool, "rules_version": rules, "overlay": overlay or None, "content_hash": p.content}


def _capture_row(p: _Planned, out: Outcome, batch_id: str, now: datetime, out_dir: Path, overlay: str,
                 previous: str | None) -> dict[str, Any]:
    c = p.capture
    doc = out.doc
    s = doc["summary"] if doc is not None else {}
    sd = out.spec_diff or {}
    duration = (out.last_ns - out.first_ns) / 1e9 if out.first_ns is not None and out.last_ns is not None else None
    cell = str(p.cell) if p.cell is not None else None
    return {
        "capture": c.name, "site": c.site or UNKNOWN, "cell_id": c.cell_id, "controller": c.controller,
        "verdict": verdict_of(out), "previous_verdict": previous,
        "errors": s.get("error"), "warnings": s.get("warning"), "infos": s.get("info"),
        "findings": len(doc["findings"]) if doc is not None else None,
        "lines": s.get("lines"), "requests": s.get("requests"), "connections": s.get("connections"),
        "duration_s": duration, "first_time": out.first_ns, "last_time": out.last_ns,
        "spec_diff_disagree": sd.get("disagree"), "spec_diff_agree": sd.get("agree"),
        "spec_diff_unobserved": sd.get("unobserved"),
        "read_error": out.error, "read_problems": list(out.problems), "files": list(c.paths), "file_stat": c.stat,
        "content_hash": p.content, "key": None if out.retry else result_key(
            p.content, out.tool_version, out.rules_version, overlay, p.cell_fp), "cell": cell, "tool_version": out.tool_version or None,
        "rules_version": out.rules_version or None, "overlay": overlay or None,
        "session_start": c.meta.get("session_start"), "checked_at": now, "checked_by_batch": batch_id,
        "seen_in_batch": batch_id, "check_seconds": out.seconds, "worker": out.worker,
        "report_command": report_command(c.name, cell, out_dir),
    }


def _fallback_day(p: _Planned, out: Outcome) -> str:
    start = p.capture.meta.get("session_start") or p.capture.meta.get("start_time") or ""
    return day_of(out.first_ns) or (start[:10] if len(start) >= 10 else UNKNOWN)


def _copy(store: Store, src: dict[str, Any], p: _Planned, rows: dict[str, dict[str, Any]], batch_id: str,
          out_dir: Path) -> None:
    c = p.capture
    found = store.read_findings_of(src["capture"])
    base = {"capture": c.name, "site": c.site or UNKNOWN, "cell_id": c.cell_id, "controller": c.controller}
    store.write_findings(c.name, [{**f, **base} for f in found])
    old = rows.get(c.name)
    row = dict(src)
    row.update(base, files=list(c.paths), file_stat=c.stat, seen_in_batch=batch_id,
               previous_verdict=old.get("verdict") if old else None,
               report_command=report_command(c.name, src.get("cell"), out_dir))
    rows[c.name] = row


def _run_tasks(todo: dict[str, list[_Planned]], store: Store, rows: dict[str, dict[str, Any]],
               prev: dict[str, dict[str, Any]], summary: BatchSummary, batch_id: str, now: datetime, out_dir: Path,
               overlay: str, overlay_file: str | None, workers: int | None, scheduler: str | None, say: Echo,
               tool: str, rules: str) -> None:
    from distributed import Client, as_completed

    cluster = None
    if scheduler is None:
        import dask
        from distributed import LocalCluster

        n = workers or os.cpu_count() or 1
        # The worker's sampling profiler takes the GIL from the checking thread every 10 ms; a check is all
        # Python, so on a loaded laptop each of those hand-overs waits for the OS. The dashboard loses its
        # profile page, nothing else. (A cluster's workers: DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED=False.)
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, silence_logs=logging.ERROR,
                                   dashboard_address="127.0.0.1:0", scheduler_port=0, host="127.0.0.1")
        client = Client(cluster)
    else:
        client = Client(scheduler, timeout="30s")
    try:
        info = client.scheduler_info()
        summary.workers = len(info.get("workers", {}))
        n = summary.workers
        where = scheduler or f"local cluster of {n} worker process{'es' if n != 1 else ''}, one thread each"
        say(f"dask: {where}")
        if "dashboard" in info.get("services", {}):
            summary.dashboard = client.dashboard_link
            say(f"dashboard: {summary.dashboard}{_bokeh_note()}")
        futures = {}
        for key, planned in todo.items():
            p = planned[0]
            job = Job(p.capture.name, p.capture.paths, str(p.cell) if p.cell is not None else None, overlay_file)
            futures[client.submit(run_task, job, key=f"check-{key}", pure=False)] = key
        progress = _Progress(len(futures), say)
        warned = False
        for fut in as_completed(futures):
            key = futures[fut]
            planned = todo[key]
            try:
                out: Outcome = fut.result()
            except Exception as e:  # the worker died (KilledWorker) or the task could not run there
                out = Outcome(planned[0].capture.name, None, error=f"task failed: {type(e).__name__}: {e}",
                              retry=True)
            fut.release()
            summary.checked += 1
            summary.outcomes.append(out)
            if out.doc is not None and (out.tool_version, out.rules_version) != (tool, rules) and not warned:
                warned = True
                say(f"WARNING: a worker ran rapidplan-analyzer {out.tool_version} with rules {out.rules_version}, "
                    f"this machine has {tool} with {rules}: its rows say what ran, and are checked again next time")
            for p in planned:
                _store_outcome(store, rows, prev, p, out, batch_id, now, out_dir, overlay)
            lines = out.doc["summary"]["lines"] if out.doc is not None else 0
            summary.lines += lines
            progress.done(lines, verdict_of(out))
        progress.finish()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _store_outcome(store: Store, rows: dict[str, dict[str, Any]], prev: dict[str, dict[str, Any]], p: _Planned,
                   out: Outcome, batch_id: str, now: datetime, out_dir: Path, overlay: str) -> None:
    """One task's result under one of the names it was checked for (the same bytes given twice: both)."""
    name = p.capture.name
    old = prev.get(name)
    base = _base(p, overlay, out.tool_version, out.rules_version)
    store.write_findings(name, finding_rows(out.doc, base, _fallback_day(p, out)) if out.doc is not None else [])
    rows[name] = _capture_row(p, out, batch_id, now, out_dir, overlay, old.get("verdict") if old else None)


def _bokeh_note() -> str:
    import importlib.util

    return "" if importlib.util.find_spec("bokeh") is not None else " (its plots need `pip install bokeh`)"


class _Progress:
    """Tasks done, lines/s and failures on stderr: one line rewritten on a terminal, a line every 5 s otherwise."""

    def __init__(self, total: int, say: Echo) -> None:
        self.total = total
        self.say = say
        self.n = self.lines = self.failed = self.unreadable = 0
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.tty = sys.stderr.isatty()

    def _line(self) -> str:
        dt = max(time.perf_counter() - self.t0, 1e-9)
        return (f"checked {self.n}/{self.total}  {self.lines / dt:,.0f} lines/s  {self.failed} fail  "
                f"{self.unreadable} unreadable  {dt:.1f} s")

    def done(self, lines: int, verdict: str) -> None:
        self.n += 1
        self.lines += lines
        self.failed += verdict == FAIL
        self.unreadable += verdict == UNREADABLE
        now = time.perf_counter()
        if self.tty:
            sys.stderr.write("\r" + self._line())
            sys.stderr.flush()
        elif now - self.last >= 5.0 or self.n == self.total:
            self.last = now
            self.say(self._line())

    def finish(self) -> None:
        if self.tty:
            sys.stderr.write("\n")
            sys.stderr.flush()
