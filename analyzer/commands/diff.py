from __future__ import annotations

import json
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail, progress


class DiffFormat(StrEnum):
    TEXT = "text"
    JSON = "json"


Tolerances = Annotated[
    list[str] | None,
    typer.Option("--tolerance", help="NUMBER for every number, or KEY=NUMBER for one data key (joints, pose, ...)"),
]
LatencyFactor = Annotated[float | None, typer.Option(help="latency difference only beyond this factor (default 3)")]
LatencyFloor = Annotated[
    float | None, typer.Option(help="... and beyond this many milliseconds (default 50)")
]


def diff(
    old: Annotated[str, typer.Argument(help="the original capture (file, directory or glob)")],
    new: Annotated[str, typer.Argument(help="the capture to compare with it (e.g. a replay)")],
    format: Annotated[str, typer.Option("--format", help="text | json")] = "text",  # a <str>, as in check
    output: Annotated[Path | None, typer.Option("-o", "--output", help="write the result here instead of stdout")] = None,
    tolerance: Tolerances = None,
    latency_factor: LatencyFactor = None,
    latency_floor_ms: LatencyFloor = None,
    feedback_tolerance: Annotated[int | None, typer.Option(help="Feedback count difference allowed")] = None,
    html: Annotated[Path | None, typer.Option(
        "--html", help="also write the HTML report of NEW with a 'Replay diff' section here")] = None,
) -> None:
    """Diff two captures request by request: exit 0 when they agree, 1 when a difference beyond tolerance exists,
    2 when an input cannot be read."""
    from analyzer.checks.run import tune_gc_for_batch

    tune_gc_for_batch()
    from analyzer.capture.format import CaptureError
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError
    from analyzer.replay.diff import config_from_options, diff_conversations, format_text, parse_replay_map
    from analyzer.replay.source import load_capture

    if format not in tuple(DiffFormat):
        fail(f"--format {format!r}: expected one of {', '.join(DiffFormat)}")
    try:
        config = config_from_options(tolerance or [], latency_factor, latency_floor_ms, feedback_tolerance)
        spec = load_spec()
        a = load_capture(old, spec, progress("reading OLD"))
        b = load_capture(new, spec, progress("reading NEW"))
    except (ValueError, CaptureError, SpecError) as e:
        fail(str(e))
    result = diff_conversations(a.conversation, b.conversation, spec, config, parse_replay_map(b.metadata),
                                old, new, a.notes + b.notes)
    from analyzer.term import printable

    text = json.dumps(result.to_json(), indent=2) if format == DiffFormat.JSON else printable(format_text(result))
    if output is not None:
        try:
            output.write_text(text + "\n")
        except OSError as e:
            fail(f"cannot write {output}: {e.strerror or e}")
    else:
        typer.echo(text)
    if html is not None:
        from analyzer.report import build_report_data, render_report
        from analyzer.report.diffsection import diff_section

        try:
            data = build_report_data(new)
            data.diff = diff_section(result, a.conversation, b.conversation)
            render_report(data, html)
        except CaptureError as e:
            fail(f"--html: {e}")
        except OSError as e:
            fail(f"cannot write {html}: {e.strerror or e}")
        typer.echo(f"report: {html}", err=True)
    raise typer.Exit(1 if result.differs else 0)
