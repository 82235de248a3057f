from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail, progress

_TABLES = ("lines", "connections", "gaps", "replies")


def export(
    capture: Annotated[list[str], typer.Argument(help="capture file(s), directory or glob: one session")],
    raw: Annotated[bool, typer.Option(help="write one direction of one connection as the exact bytes")] = False,
    connection: Annotated[int | None, typer.Option(help="connection number (with --raw)")] = None,
    direction: Annotated[str, typer.Option(help="client (client→controller) or controller")] = "client",
    output: Annotated[Path | None, typer.Option("-o", "--output", help="output file (raw) or .csv/.parquet base")] = None,
    table: Annotated[list[str] | None, typer.Option(
        "--table", help="only these tables (repeat): lines, connections, gaps, or replies (each request's "
                        "Response and DelayedResponse with its latency)")] = None,
    foxglove: Annotated[Path | None, typer.Option("--foxglove", metavar="OUT.mcap", help="write a Foxglove MCAP"
                                                  " (lines, findings, mode, robot state; see docs/foxglove.md)")] = None,
    cell: Annotated[Path | None, typer.Option(help="cell.yaml (with --foxglove): the robots' motion, geometry,"
                                              " obstacles and contacts in 3-D (default: the cell model the"
                                              " capture carries, if any)")] = None,
    foxglove_rate: Annotated[float, typer.Option(metavar="HZ", help="robot samples per second along each move"
                                                 " (with --foxglove --cell)")] = 30.0,
    config: Annotated[Path | None, typer.Option("--config", help="with --foxglove: the check configuration (YAML:"
                                                " select, ignore, severity, thresholds) for its findings")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help="with --foxglove: a site's rules"
                                                       " overlay, as for check")] = None,
) -> None:
    """Export a capture as tables (lines, connections; CSV or Parquet), or with --raw one byte stream exactly."""
    import sys

    from analyzer.capture import (
        CaptureError,
        ConnectionEvent,
        Direction,
        GapRecord,
        LineRecord,
        ReadReport,
        Record,
        read_metadata,
        read_records,
        resolve_capture_paths,
    )

    try:
        paths = [p for arg in capture for p in resolve_capture_paths(arg)]
        read_metadata(paths)  # refuses what is not a capture (another tool's MCAP) or mixes sessions
    except CaptureError as e:
        fail(str(e))
    if foxglove is not None or cell is not None:
        _foxglove(capture, paths, foxglove, cell, foxglove_rate, raw, config, rules_overlay)
        return
    report = ReadReport()
    bar = progress("exporting")

    def records() -> Iterable[Record]:
        stream = read_records(paths, report)
        return stream if bar is None else bar(paths, stream)

    if raw:
        if connection is None:
            fail("--raw needs --connection N")
        try:
            want = Direction(direction)
        except ValueError:
            fail("--direction must be client or controller")
        try:
            sink = open(output, "wb") if output else sys.stdout.buffer  # noqa: SIM115
        except OSError as e:
            fail(f"cannot write {output}: {e.strerror or e}")
        gaps = 0
        seen = False
        try:
            for r in records():
                if r.connection != connection:
                    continue
                seen = True
                if type(r) is LineRecord and r.direction is want:
                    sink.write(r.line.data)
                    sink.write(r.line.terminator.value)
                elif isinstance(r, GapRecord) and r.direction in (want, None):
                    gaps += 1
        finally:
            if output:
                sink.close()
            else:
                sink.flush()
        nothing = report.nothing_read()
        if nothing is not None:
            if output:
                Path(output).unlink(missing_ok=True)
            fail(nothing)
        if not seen:
            if output:
                Path(output).unlink(missing_ok=True)  # an empty file would read as "that side sent nothing"
            fail(f"{', '.join(capture)}: there is no connection {connection} in this capture "
                 "(see `rapidplan-analyzer info`)")
        if gaps:
            typer.echo(f"rapidplan-analyzer: WARNING: connection {connection} has {gaps} recording gaps; "
                       "the exported stream lacks those bytes", err=True)
    else:
        import pandas as pd

        wanted = list(dict.fromkeys(table or ("lines", "connections", "gaps")))
        unknown = [t for t in wanted if t not in _TABLES]
        if unknown:
            fail(f"--table {unknown[0]}: expected one of {', '.join(_TABLES)}")
        lines, conns, gaps_rows = [], [], []
        for r in (records() if set(wanted) - {"replies"} else ()):
            if type(r) is LineRecord:
                ln = r.line
                lines.append((r.connection, r.direction.value, ln.index, r.time_ns, ln.data.decode("latin-1"),
                              ln.terminator.label, ln.oversize, ln.complete, ln.offset))
            elif isinstance(r, ConnectionEvent):
                conns.append((r.connection, r.time_ns, r.kind.value, r.client, r.upstream,
                              r.closed_by.value if r.closed_by else None, r.reason))
            elif isinstance(r, GapRecord):
                gaps_rows.append((r.connection, r.direction.value if r.direction else None, r.time_ns,
                                  r.lines_lost, r.bytes_lost, r.reason))
        nothing = report.nothing_read()
        if nothing is not None:  # no tables of nothing: an empty CSV would read as "no traffic"
            fail(nothing)
        tables = {
            "lines": pd.DataFrame(lines, columns=["connection", "direction", "index", "time_ns", "text",
                                                  "terminator", "oversize", "complete", "offset"]),
            "connections": pd.DataFrame(conns, columns=["connection", "time_ns", "kind", "client", "upstream",
                                                        "closed_by", "reason"]),
            "gaps": pd.DataFrame(gaps_rows, columns=["connection", "direction", "time_ns", "lines_lost",
                                                     "bytes_lost", "reason"]),
        }
        tables = {k: v for k, v in tables.items() if k in wanted}
        if "replies" in wanted:  # the checker's reply lifecycle pairs them (Session), as for the report
            from analyzer.capture.session import Session

            session = Session.load(paths)
            tables["replies"] = session.replies()
            if not set(wanted) - {"replies"}:
                report = session.report
        base = output or Path(paths[0]).with_suffix(".csv")
        fmt = "parquet" if base.suffix == ".parquet" else "csv"
        for name, df in tables.items():
            target = base.with_name(f"{base.stem}.{name}.{fmt}")
            try:
                if fmt == "parquet":
                    df.to_parquet(target, index=False)
                else:
                    df.to_csv(target, index=False)
            except (OSError, ImportError) as e:
                fail(f"cannot write {target}: {e}")
            typer.echo(f"{name}: {len(df)} rows -> {target}")
    from analyzer.term import printable

    state = "DAMAGED" if report.damaged else "INCOMPLETE"
    for p in report.problems:
        typer.echo(printable(f"rapidplan-analyzer: {state}: {p}", newlines=False), err=True)
    if report.damaged:
        raise typer.Exit(2)


def _foxglove(capture: list[str], paths: list[Path], out: Path | None, cell_path: Path | None, rate: float,
              raw: bool, config: Path | None, overlay: Path | None) -> None:
    """export --foxglove OUT.mcap [--cell cell.yaml]: the derived Foxglove MCAP (analyzer/foxglove/export.py)."""
    if out is None:
        fail("--cell needs --foxglove OUT.mcap")
        return
    if raw:
        fail("--raw and --foxglove are separate exports: choose one")
    from analyzer.checks.config import ConfigError, load_config
    from analyzer.commands import load_rules
    from analyzer.commands.cellarg import choose_cell
    from analyzer.foxglove.export import ExportError, export_capture

    spec = load_rules(overlay)
    try:
        cfg = load_config(config)
        cfg.validate(spec.catalog.rules)
    except ConfigError as e:
        fail(str(e))
        return
    # --cell, else the one the capture carries (record --cell), as check and report choose it
    with choose_cell(cell_path, paths) as chosen:
        try:
            stats = export_capture(paths, out, spec, chosen.cell, cfg, rate_hz=rate)
        except ExportError as e:
            fail(str(e))
    typer.echo(f"foxglove: {stats.lines} lines, {stats.findings} findings, {stats.moves} moves "
               f"({stats.robot_samples} robot samples), {stats.contacts} contacts -> {out}")
    if stats.findings_dropped:
        typer.echo(f"rapidplan-analyzer: WARNING: {stats.findings_dropped} findings beyond the first "
                   f"{stats.findings} are not in the export (run `check` for all)", err=True)
    for p in stats.problems:
        typer.echo(f"rapidplan-analyzer: INCOMPLETE: {p}", err=True)
