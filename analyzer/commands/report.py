from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from analyzer.commands import fail


def _default_out(capture: str) -> Path:
    p = Path(capture)
    stem = p.stem if p.suffix == ".mcap" else (p.name or "capture").replace("*", "_")
    return Path("reports") / f"{stem}.html"


def _checker_findings(capture: str, cell: str | None) -> tuple[list[dict[str, Any]] | None, str]:
    """Findings from the offline checker, or (None, why) while it is not available."""
    try:
        from analyzer import checks
    except ImportError as e:  # pragma: no cover - the package exists; its API may not yet
        return None, f"checker not importable: {e}"
    run = getattr(checks, "check_capture", None) or getattr(checks, "run_checks_on_capture", None)
    if run is None:
        return None, "the offline checker is not built yet (issue #5); pass --findings FILE.json from `check --format json`"
    result = run(capture, cell=cell)
    found = result.get("findings", result) if isinstance(result, dict) else result
    return [f if isinstance(f, dict) else f.to_dict() for f in found], ""


def report(
    capture: Annotated[str, typer.Argument(help="a capture file, a directory or a glob of rotated files")],
    cell: Annotated[str | None, typer.Option("--cell", help="cell.yaml for the kinematics panel")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="HTML file (default reports/<capture>.html)")] = None,
    findings: Annotated[Path | None, typer.Option("--findings", help="use this `check --format json` output instead of running the checker")] = None,
) -> None:
    """Write a self-contained HTML report of a capture (one file, no network needed to open it)."""
    from analyzer.capture import CaptureError
    from analyzer.report import build_report_data, render_report

    problems: list[str] = []
    found: list[dict[str, Any]] | None
    if findings is not None:
        try:
            doc = json.loads(findings.read_text("utf-8"))
        except (OSError, ValueError) as e:
            fail(f"{findings}: cannot read findings JSON: {e}")
        found = doc.get("findings", []) if isinstance(doc, dict) else list(doc)
        why = ""
    else:
        found, why = _checker_findings(capture, cell)
    cell_note = None
    if cell is not None:
        cell_note = f"cell {cell} given, but the kinematic replay is not built yet: no joint or clearance data"
    try:
        data = build_report_data(capture, found or [], checked=found is not None, cell_note=cell_note,
                                 problems=problems)
    except CaptureError as e:
        fail(str(e))
    if found is None:
        data.problems.append(f"no findings: {why}")
    out = output or _default_out(capture)
    render_report(data, out)
    errors = sum(1 for f in data.findings if f.get("severity") == "error")
    verdict = "not checked" if found is None else ("FAIL" if errors else "PASS")
    typer.echo(f"report: {out} ({verdict}; {len(data.findings)} findings, {len(data.lines):,} lines)")
