from __future__ import annotations

from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules


def record(
    listen: Annotated[str, typer.Option(help="HOST:PORT to listen on (binds only there)")],
    upstream: Annotated[str, typer.Option(help="HOST:PORT of the RapidPlan controller")],
    out: Annotated[Path | None, typer.Option(help="capture file (default captures/<UTC time>.mcap)")] = None,
    live: Annotated[bool, typer.Option("--live/--no-live", help="terminal view, or one line per event")] = True,
    check: Annotated[bool, typer.Option("--check/--no-check", help="run the rule checker live; findings in the"
                                        " view (--live) or one line each (--no-live)")] = True,
    allow: Annotated[list[str] | None, typer.Option(help="client address or CIDR allowed to connect (repeat)")] = None,
    rotate_size: Annotated[float | None, typer.Option(help="start a new numbered file after this many MB")] = None,
    rotate_time: Annotated[float | None, typer.Option(help="start a new numbered file after this many minutes")] = None,
    observe_joints: Annotated[float | None, typer.Option("--observe-joints", metavar="HZ",
                                                         help="poll moving robots' joints at HZ on a connection of"
                                                         " our own (recorded as its own connection; RP4xx). Costs"
                                                         " 10-25 us of the proxy's loop per forwarded line")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP +
                                                       " (for the live checks)")] = None,
    site: Annotated[str | None, typer.Option(help="site name, stored in the capture's metadata (fleet batch)")] = None,
    cell_id: Annotated[str | None, typer.Option(help="cell id, stored in the capture's metadata (fleet batch)")] = None,
) -> None:
    """Record: a transparent TCP proxy that logs every line of both directions to MCAP."""
    from analyzer.capture.format import check_label
    from analyzer.capture.writer import CaptureError
    from analyzer.proxy.run import open_writer, run_record
    from analyzer.proxy.server import parse_allow, parse_hostport

    try:
        listen_addr = parse_hostport(listen)
        upstream_addr = parse_hostport(upstream)
        networks = parse_allow(allow or [])
    except ValueError as e:
        fail(str(e))
    if (rotate_size is not None and rotate_size <= 0) or (rotate_time is not None and rotate_time <= 0):
        fail("--rotate-size and --rotate-time must be positive")
    if observe_joints is not None and not 0 < observe_joints <= 100:
        fail("--observe-joints: HZ must be in (0, 100]")
    live_checker = _live_checker(check, rules_overlay)  # a bad overlay fails before anything is opened
    try:  # who recorded what: the fleet's `batch` groups by these
        labels = {k: check_label(v, f"--{k.replace('_', '-')}") for k, v in (("site", site), ("cell_id", cell_id))
                  if v is not None}
    except ValueError as e:
        fail(str(e))
    if out is None:
        out = Path("captures") / (datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ") + ".mcap")
    try:
        writer = open_writer(
            out, listen, upstream,
            int(rotate_size * 1024 * 1024) if rotate_size else None,
            rotate_time * 60 if rotate_time else None, labels,
        )
    except CaptureError as e:
        fail(str(e))
    try:
        result = run_record(listen_addr, upstream_addr, writer, live, networks, live_checker=live_checker,
                            observe_hz=observe_joints)
    except OSError as e:  # cannot bind
        writer.close()
        fail(f"cannot listen on {listen}: {e.strerror or e}")
    from analyzer.capture.records import Direction

    s = result.stats
    typer.echo(
        f"connections: {s.connections} (refused {s.refused}, rejected {s.rejected}, errors {s.errors})\n"
        f"lines: client→controller {result.lines[Direction.CLIENT]}, "
        f"controller→client {result.lines[Direction.CONTROLLER]}\n"
        f"gaps: {result.gaps} ({result.lines_lost} lines not recorded)\n"
        + "".join(f"file: {p}\n" for p in result.files),
        nl=False,
    )
    if result.error:
        typer.echo(f"rapidplan-analyzer: RECORDING FAILED during the run: {result.error}", err=True)


def _live_checker(enabled: bool, overlay: Path | None = None):  # type: ignore[no-untyped-def]
    """The live checking tap factory for the proxy run (the proxy itself knows no rule)."""
    if not enabled:
        return None
    from analyzer.proxy.livecheck import LiveChecker

    spec = load_rules(overlay)
    return lambda console: LiveChecker(console, spec)
