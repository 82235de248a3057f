from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules


def batch(
    paths: Annotated[list[str], typer.Argument(help="capture files, rotated sets, directories of them, globs")],
    out: Annotated[Path, typer.Option("--out", help="the fleet's directory: findings/, captures.parquet, "
                                      "fleet.html (kept between batches: only new captures are checked)")],
    cell_map: Annotated[Path | None, typer.Option("--cell-map", help="YAML: cell id -> cell.yaml; captures of a "
                                                  "mapped cell id get the kinematic rules (RP4xx)")] = None,
    workers: Annotated[int | None, typer.Option("--workers", help="worker processes of the local Dask cluster "
                                                "(default: one per core)")] = None,
    scheduler: Annotated[str | None, typer.Option("--scheduler", help="tcp://HOST:PORT of a running Dask "
                                                  "scheduler (its workers must see the capture paths)")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP + "; every "
                                                       "capture of the batch is judged with it")] = None,
) -> None:
    """Check many captures as Dask tasks into a Parquet dataset and one fleet page. Exit 0: every capture
    passed; 1: a capture has an error finding or could not be read; 2: bad arguments. See docs/fleet.md."""
    if workers is not None and scheduler is not None:
        fail("--workers and --scheduler exclude each other (a scheduler's workers are its own)")
    if workers is not None and workers < 1:
        fail("--workers must be at least 1")
    if scheduler is not None and "://" not in scheduler:
        fail(f"--scheduler {scheduler!r}: expected tcp://HOST:PORT")
    if out.exists() and not out.is_dir():
        fail(f"--out {out}: not a directory")
    if cell_map is not None and not cell_map.is_file():
        fail(f"--cell-map {cell_map}: no such file")
    if rules_overlay is not None:
        load_rules(rules_overlay)  # a missing or malformed overlay: one line, exit 2, before any worker starts
    from analyzer.fleet.inputs import FleetInputError
    from analyzer.fleet.run import run_batch
    from analyzer.protocol.spec import SpecError

    try:
        s = run_batch(paths, out, cell_map, workers, scheduler, overlay_path=rules_overlay)
    except (FleetInputError, SpecError) as e:
        fail(str(e))
    except OSError as e:  # the scheduler cannot be reached, DIR cannot be written
        fail(f"{e.strerror or e}" if not getattr(e, "filename", None) else f"{e.filename}: {e.strerror or e}")
    v = s.verdicts
    typer.echo(f"batch: {s.captures} captures ({s.checked} checked, {s.reused} already checked) in "
               f"{s.seconds:.1f} s: {v.get('pass', 0)} pass, {v.get('fail', 0)} fail, "
               f"{v.get('unreadable', 0)} unreadable")
    typer.echo(f"fleet: {out / 'fleet.html'}  findings: {out / 'findings'}  captures: {out / 'captures.parquet'}")
    raise typer.Exit(1 if v.get("fail", 0) or v.get("unreadable", 0) else 0)
