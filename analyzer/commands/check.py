from __future__ import annotations

import shlex
from pathlib import Path
from typing import Annotated, Any

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules, progress
from analyzer.term import use_color


def check(
    capture: Annotated[str, typer.Argument(help="a capture file, a directory or a glob of rotated files")],
    cell: Annotated[Path | None, typer.Option("--cell", help="cell model (RP4xx kinematic rules); default: the"
                                              " one stored in the capture, if any")] = None,
    fmt: Annotated[str, typer.Option("--format", help="text | json | junit | sarif")] = "text",
    output: Annotated[Path | None, typer.Option("--output", "-o", help="write the report here (default stdout)")] = None,
    config: Annotated[Path | None, typer.Option("--config", help="YAML: select, ignore, severity, thresholds")] = None,
    select: Annotated[list[str] | None, typer.Option("--select", help="codes, symbols or prefixes (RP2)")] = None,
    ignore: Annotated[list[str] | None, typer.Option("--ignore", help="codes, symbols or prefixes to skip")] = None,
    strict: Annotated[bool, typer.Option("--strict", help="do not cap findings on assumed facts at warning")] = False,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP)] = None,
) -> None:
    """Check a capture against the rule catalog. Exit 0: no error; 1: an error finding; 2: unreadable input."""
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    import sys

    from analyzer.capture import CaptureError, resolve_capture_paths
    from analyzer.checks.config import ConfigError, load_config
    from analyzer.checks.output import FORMATS, write
    from analyzer.checks.registry import RegistryError, verify_registry
    from analyzer.checks.run import check_capture
    from analyzer.protocol.spec import SpecError

    if fmt not in FORMATS:
        fail(f"--format {fmt!r}: expected one of {', '.join(FORMATS)}")
    spec = load_rules(rules_overlay)
    try:
        verify_registry(spec)
        cfg = load_config(config).with_options(select, ignore, strict)
        cfg.validate(spec.catalog.rules)
        paths = resolve_capture_paths(capture)
    except (CaptureError, ConfigError, SpecError, RegistryError) as e:
        fail(str(e))
    from analyzer.commands.cellarg import choose_cell

    # RP4xx runs only with a cell: --cell, or the one the capture carries (record --cell); a bad cell file is
    # one line naming file and key
    with choose_cell(cell, paths) as chosen:
        try:
            # Only the text format shows each finding's counterpart line; CI formats skip the Session tables.
            result = check_capture(paths, spec, cfg, capture, session=fmt == "text", cell=chosen.cell,
                                   progress=progress("checking"))
        except (CaptureError, ConfigError, SpecError, RegistryError) as e:
            fail(str(e))
        except OSError as e:
            fail(f"{capture}: cannot read ({e.strerror or e})")
    nothing = result.report.nothing_read() if result.report is not None else None
    if nothing is not None:  # no verdict on a file with nothing readable in it: not "OK, 0 lines"
        fail(nothing)
    try:
        if output is None:
            write(result, fmt, sys.stdout, color=use_color(sys.stdout))
        else:
            output.parent.mkdir(parents=True, exist_ok=True)
            with output.open("w", encoding="utf-8") as fh:
                write(result, fmt, fh)
    except BrokenPipeError:  # `check ... | head`: the reader went away; the verdict still stands
        pass
    except OSError as e:
        fail(f"cannot write {output or 'stdout'}: {e.strerror or e}")
    skipped = [m for m in result.skipped_rules() if cfg.enabled(m)]
    if skipped:  # one line on stderr, so json/junit/sarif on stdout stay clean
        typer.echo(f"rapidplan-analyzer: note: the capture has moves, but without --cell the kinematic rules did "
                   f"not run ({skipped[0].code}-{skipped[-1].code}: {', '.join(m.symbol for m in skipped[:3])}, "
                   f"...); run them with: rapidplan-analyzer check {shlex.quote(capture)} --cell CELL.yaml "
                   "(docs/cell-format.md)", err=True)
    damaged = result.report is not None and result.report.damaged  # exit 2: the input could not all be read
    raise typer.Exit(1 if result.failed else 2 if damaged else 0)


def spec_diff(
    capture: Annotated[str, typer.Argument(help="a capture file, a directory or a glob of rotated files")],
    fmt: Annotated[str, typer.Option("--format", help="text | json")] = "text",
    output: Annotated[Path | None, typer.Option("--output", "-o", help="write the report here (default stdout)")] = None,
    write_overlay: Annotated[Path | None, typer.Option(
        "--write-overlay", help="write what this controller accepted against our rules as a rules overlay "
                                "(facts with confidence observed) for --rules-overlay")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP)] = None,
) -> None:
    """Report what the controller did where rules/ says assumed or inferred. Exit 0: everything observed agrees;
    1: something disagrees; 2: unreadable input. See `rapidplan-analyzer docs spec-diff`."""
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    import sys

    from analyzer.capture import CaptureError, read_metadata, resolve_capture_paths
    from analyzer.checks.specdiff import FORMATS, write
    from analyzer.checks.specdiff import spec_diff as diff_capture
    from analyzer.protocol.spec import SpecError

    if fmt not in FORMATS:
        fail(f"--format {fmt!r}: expected one of {', '.join(FORMATS)}")
    spec = load_rules(rules_overlay)
    try:
        paths = resolve_capture_paths(capture)
        read_metadata(paths)  # refuses what is not a capture (another tool's MCAP) or mixes sessions
        diff = diff_capture(paths, spec, capture)
    except (CaptureError, SpecError) as e:
        fail(str(e))
    except OSError as e:
        fail(f"{capture}: cannot read ({e.strerror or e})")
    nothing = diff.report.nothing_read()
    if nothing is not None:  # nothing readable at all
        fail(nothing)
    if write_overlay is not None:
        _write_overlay(diff, spec, write_overlay)
    try:
        if output is None:
            write(diff, fmt, sys.stdout, color=use_color(sys.stdout))
        else:
            output.parent.mkdir(parents=True, exist_ok=True)
            with output.open("w", encoding="utf-8") as fh:
                write(diff, fmt, fh)
    except BrokenPipeError:
        pass
    except OSError as e:
        fail(f"cannot write {output or 'stdout'}: {e.strerror or e}")
    raise typer.Exit(1 if diff.disagrees else 2 if diff.report.damaged else 0)


def _write_overlay(diff: Any, spec: Any, path: Path) -> None:
    import yaml

    from analyzer import __version__
    from analyzer.checks.specdiff import overlay_document

    doc = overlay_document(diff, spec, __version__)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("x" if not path.exists() else "w", encoding="utf-8") as fh:
            fh.write("# A rules overlay: what this site's controller accepted where rules/ only inferred or assumed.\n"
                     "# Review it, then pass it with --rules-overlay to check, report, record, spec-diff and sim.\n")
            yaml.safe_dump(doc, fh, sort_keys=False, width=120)
    except OSError as e:
        fail(f"cannot write {path}: {e.strerror or e}")
    typer.echo(f"overlay: {path} ({len(doc['facts'])} fact{'s' if len(doc['facts']) != 1 else ''})", err=True)
