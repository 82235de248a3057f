from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail


def demo(
    captures: Annotated[Path, typer.Option("--captures", help="where the capture goes")] = Path("captures"),
    reports: Annotated[Path, typer.Option("--reports", help="where the HTML report goes")] = Path("reports"),
    speedup: Annotated[float, typer.Option("--speedup", help="simulated motion runs this much faster")] = 20.0,
) -> None:
    """The whole main job on the embedded demo cell: sim, recording proxy, scripted client, check, report.

    Nothing else to install or start. The scripted commissioning session makes four deliberate mistakes
    (a misspelled optional key, a bad boolean, a direct move that clips the fixture, a setting not reissued
    after a reload); the check finds them and the report explains them. Exits 0 when the job ran.
    """
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    import asyncio

    from analyzer.capture import CaptureError
    from analyzer.cell import CellError, load_cell
    from analyzer.checks.run import check_capture
    from analyzer.demo import default_capture_path, record_demo
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError
    from analyzer.report import render_report
    from analyzer.report.data import cell_reference, from_session, report_findings

    try:
        spec = load_spec()
        capture = default_capture_path(captures)
        typer.echo("demo: simulator (demo cell) + recording proxy + scripted commissioning session ...")
        rec = asyncio.run(record_demo(capture, spec, speedup))
        typer.echo("demo: checking the capture, with the kinematic replay through the demo cell ...")
        cell = load_cell(rec.cell)
        result = check_capture([capture], spec, capture=str(capture), cell=cell, every=True, modes=True)
    except (CaptureError, SpecError, CellError) as e:
        fail(str(e))
    except OSError as e:
        fail(f"demo: {e.strerror or e}")
    assert result.session is not None
    groups = result.groups.sorted()
    from analyzer.report.kinematics import to_report

    kin = to_report(result.replay, cell, "demo cell") if result.replay is not None else None
    data = from_session(result.session, str(capture), report_findings(result), kinematics=kin,
                        modes=result.modes or ())
    from analyzer.cell.bundle import bundle_of

    b = bundle_of(cell)  # the recording stored it (record --cell does the same)
    data.cell = cell_reference(str(capture), {"name": b.name, "digest": b.digest, "attached": True}, None)
    data.cell_arg = None
    out = reports / f"{capture.stem}.html"
    try:
        render_report(data, out)
    except OSError as e:
        fail(f"cannot write {out}: {e.strerror or e}")
    counts = result.counts()
    from analyzer.protocol.spec import Severity

    typer.echo(f"capture: {capture}  ({result.lines} lines, {result.requests} requests on "
               f"{result.connections} connections; {rec.refused} refused by the controller)")
    typer.echo(f"report:  {out}")
    typer.echo("findings:")
    for g in groups:
        f = g.first
        where = f"conn {f.connection} line {f.line}" if f.line is not None else "capture"
        times = f" x{g.count}" if g.count > 1 else ""
        typer.echo(f"  {f.severity.label:<8}{f.code} {f.rule:<34}{where:<18}{f.message}{times}")
    verdict = "FAIL" if counts[Severity.ERROR] else "PASS"
    typer.echo(f"verdict: {verdict}  ({counts[Severity.ERROR]} errors, {counts[Severity.WARNING]} warnings, "
               f"{counts[Severity.INFO]} info) - the demo's mistakes are deliberate; open the report to see them")
