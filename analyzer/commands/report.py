from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules, progress
from analyzer.term import plural


def _default_out(capture: str) -> Path:
    p = Path(capture)
    stem = p.stem if p.suffix in (".mcap", ".pcap", ".pcapng") else (p.name or "capture").replace("*", "_")
    return Path("reports") / f"{stem}.html"


def report(
    capture: Annotated[str, typer.Argument(help="a capture file, a directory or a glob of rotated files")],
    cell: Annotated[Path | None, typer.Option("--cell", help="cell.yaml for the kinematics panel (default: the one"
                                              " stored in the capture, if any)")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HTML file (default reports/<capture>.html)")] = None,
    findings: Annotated[Path | None, typer.Option(
        "--findings", help="show these findings (`check --format json` output) instead of checking again")] = None,
    baseline: Annotated[str | None, typer.Option(
        "--baseline", help="an earlier capture of the same session (e.g. the original of a replay): add a "
                           "'Replay diff' section, BASELINE -> CAPTURE")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP)] = None,
) -> None:
    """Check a capture and write a self-contained HTML report (one file, opens offline)."""
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    from analyzer.capture import CaptureError
    from analyzer.report import build_report_data, render_report

    given: list[dict[str, Any]] | None = None
    if findings is not None:
        try:
            doc = json.loads(findings.read_text("utf-8"))
        except (OSError, ValueError) as e:
            fail(f"{findings}: cannot read findings JSON: {e}")
        given = doc.get("findings", []) if isinstance(doc, dict) else doc
        if not isinstance(given, list):
            fail(f"{findings}: not `check --format json` output (no list of findings)")
        for i, f in enumerate(given):
            if not (isinstance(f, dict) and isinstance(f.get("code"), str)
                    and f.get("severity") in ("error", "warning", "info")
                    and isinstance(f.get("count", 1), int | None)):
                fail(f"{findings}: finding {i} is not a `check --format json` finding (code, severity, count)")
    from analyzer.capture import resolve_capture_paths
    from analyzer.commands.cellarg import choose_cell

    try:
        paths = resolve_capture_paths(capture)
    except CaptureError as e:
        fail(str(e))
    # the same replay `check --cell` runs gives the kinematic panels; without --cell, the capture's own cell
    with choose_cell(cell, paths) as chosen:
        info = {"name": chosen.name, "digest": chosen.digest, "attached": chosen.attached,
                "path": str(chosen.path) if chosen.path else None} if chosen.cell is not None else None
        try:
            data = build_report_data(capture, given, cell=chosen.cell, cell_arg=None if cell is None else str(cell),
                                     cell_info=info, progress=progress("checking"),
                                     spec=load_rules(rules_overlay) if rules_overlay is not None else None)
        except CaptureError as e:
            fail(str(e))
    if data.problems and not len(data.lines):  # damaged with nothing readable: no report of nothing
        fail(f"{data.problems[0]}; no record could be read")
    if baseline is not None:
        from analyzer.protocol.spec import SpecError
        from analyzer.report.diffsection import compare_captures

        try:
            data.diff = compare_captures(baseline, capture)
        except (CaptureError, SpecError) as e:
            fail(f"--baseline {baseline}: {e}")
    out = output or _default_out(capture)
    try:
        render_report(data, out)
    except OSError as e:
        fail(f"cannot write {out}: {e.strerror or e}")
    counts = {s: sum(int(f.get("count") or 1) for f in data.findings if f.get("severity") == s)
              for s in ("error", "warning", "info")}
    damaged = any(f.get("code") == "RP503" for f in data.findings)  # never PASS on a file not read whole
    verdict = "FAIL" if counts["error"] else "INCOMPLETE" if damaged else "PASS"
    diffed = ""
    if data.diff is not None:
        n = int(data.diff["summary"]["differences"])
        diffed = f"; replay diff: {plural(n, 'difference')}" if n else "; replay diff: no differences"
    typer.echo(f"report: {out}  {verdict}  ({plural(counts['error'], 'error')}, "
               f"{plural(counts['warning'], 'warning')}, {counts['info']} info; {plural(len(data.lines), 'line')}"
               f"{diffed})")
    from analyzer.report.static import who_sentence, who_summary

    who = who_sentence(who_summary(data.findings, data.responsibilities))
    if who:
        typer.echo(f"who must fix what: {who}")
