from __future__ import annotations

import contextlib
from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules
from analyzer.term import is_interactive


def record(
    listen: Annotated[str, typer.Option(help="HOST:PORT to listen on (binds only there)")],
    upstream: Annotated[str, typer.Option(help="HOST:PORT of the RapidPlan controller")],
    out: Annotated[Path | None, typer.Option(help="capture file (default captures/<UTC time>.mcap)")] = None,
    live: Annotated[bool, typer.Option("--live/--no-live", help="terminal view, or one line per event")] = True,
    check: Annotated[bool, typer.Option("--check/--no-check", help="run the rule checker live; findings in the"
                                        " view (--live) or one line each (--no-live)")] = True,
    allow: Annotated[list[str] | None, typer.Option(help="client address or CIDR allowed to connect (repeat); "
                                                    "default loopback and the upstream's /24; 'any' for all")] = None,
    rotate_size: Annotated[float | None, typer.Option(help="start a new numbered file after this many MB")] = None,
    rotate_time: Annotated[float | None, typer.Option(help="start a new numbered file after this many minutes")] = None,
    observe_joints: Annotated[float | None, typer.Option("--observe-joints", metavar="HZ",
                                                         help="poll moving robots' joints at HZ on a connection of"
                                                         " our own (recorded as its own connection; RP4xx). Costs"
                                                         " 10-25 us of the proxy's loop per forwarded line")] = None,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP +
                                                       " (for the live checks)")] = None,
    max_connections: Annotated[int, typer.Option(help="clients served at once; more are refused at once "
                                                 "(a working one is never evicted)")] = 16,
    idle_timeout: Annotated[float | None, typer.Option(metavar="S", help="close a connection on which nothing "
                                                       "moved for S seconds (default: never)")] = None,
    overwrite: Annotated[bool, typer.Option("--overwrite", help="replace an existing --out file")] = False,
    disk_reserve: Annotated[float, typer.Option(metavar="MB", help="stop recording (file finished, forwarding "
                                                "goes on) when the disk has less than this free")] = 64.0,
    per_client_source: Annotated[bool, typer.Option("--per-client-source", help="Linux, root: connect to the "
                                                    "controller from each client's own address (IP_TRANSPARENT;"
                                                    " see docs/proxy.md)")] = False,
    site: Annotated[str | None, typer.Option(help="site name, stored in the capture's metadata (fleet batch)")] = None,
    cell_id: Annotated[str | None, typer.Option(help="cell id, stored in the capture's metadata (fleet batch)")] = None,
    cell: Annotated[Path | None, typer.Option("--cell", help="store this cell model (cell.yaml, its URDF and"
                                              " meshes) in the capture; check and report then use it, and so do the live"
                                              " check (RP4xx) and --foxglove-ws (the robots moving)")] = None,
    foxglove_ws: Annotated[str | None, typer.Option("--foxglove-ws", metavar="HOST:PORT", help="serve the"
                                                    " traffic live to Foxglove (WebSocket; binds only there)")] = None,
) -> None:
    """Record: a transparent TCP proxy that logs every line of both directions to MCAP."""
    from analyzer.capture.format import CaptureError, check_label
    from analyzer.proxy.addresses import (
        default_allow,
        loops_back,
        parse_allow,
        parse_hostport,
        per_client_source_unavailable,
    )
    from analyzer.taps.run import open_writer, run_record

    try:
        listen_addr = parse_hostport(listen)
        upstream_addr = parse_hostport(upstream)
        if allow and [a.lower() for a in allow] == ["any"]:
            networks = []
        else:
            networks = parse_allow(allow) if allow else default_allow(upstream_addr)
    except ValueError as e:
        fail(str(e))
    if loops_back(listen_addr, upstream_addr):
        fail(f"--upstream {upstream} is the listen address {listen}: the proxy would connect to itself")
    if max_connections < 1:
        fail("--max-connections must be at least 1")
    if idle_timeout is not None and idle_timeout <= 0:
        fail("--idle-timeout must be positive")
    if disk_reserve < 0:
        fail("--disk-reserve must be 0 or more (MB)")
    if per_client_source and (why := per_client_source_unavailable()) is not None:
        fail(why)
    if (rotate_size is not None and rotate_size <= 0) or (rotate_time is not None and rotate_time <= 0):
        fail("--rotate-size and --rotate-time must be positive")
    if observe_joints is not None and not 0 < observe_joints <= 100:
        fail("--observe-joints: HZ must be in (0, 100]")
    live_checker = _live_checker(check, rules_overlay, per_client_source, cell)  # a bad overlay fails first
    try:  # who recorded what: the fleet's `batch` groups by these
        labels = {k: check_label(v, f"--{k.replace('_', '-')}") for k, v in (("site", site), ("cell_id", cell_id))
                  if v is not None}
    except ValueError as e:
        fail(str(e))
    bundle = None
    if cell is not None:  # checked before anything is written
        from analyzer.commands.cellarg import read_bundle

        bundle = read_bundle(cell)
    unique = out is None
    if out is None:  # microseconds, and a -N suffix if taken (O_EXCL): two runs never share a file
        out = Path("captures") / (datetime.now(UTC).strftime("%Y%m%dT%H%M%S.%fZ") + ".mcap")
    fox = _foxglove_live(foxglove_ws, cell) if foxglove_ws is not None else None
    try:
        writer = open_writer(
            out, listen, upstream,
            int(rotate_size * 1024 * 1024) if rotate_size else None,
            rotate_time * 60 if rotate_time else None,
            reserve_bytes=int(disk_reserve * 1024 * 1024), overwrite=overwrite, unique=unique,
            per_client_source=per_client_source, extra_metadata=labels,
        )
    except CaptureError as e:
        fail(str(e))
    if bundle is not None:
        from analyzer.commands.cellarg import attach_cell

        attach_cell(writer, bundle)
    import sys

    from analyzer.proxy.console import ConsoleOut

    err, stdout = ConsoleOut(sys.stderr, name="stderr"), ConsoleOut(sys.stdout, name="stdout")
    try:
        if fox is not None:
            from analyzer.foxglove.live import wrap_checker
            live_checker = wrap_checker(fox, live_checker)
        result = run_record(listen_addr, upstream_addr, writer, live and is_interactive(), networks,
                            live_checker=live_checker, observe_hz=observe_joints,
                            max_connections=max_connections, idle_timeout=idle_timeout,
                            per_client_source=per_client_source, err=err, out=stdout)
    except OSError as e:  # cannot bind
        writer.close()
        fail(f"cannot listen on {listen}: {e.strerror or e}")
    from analyzer.protocol.records import Direction

    s = result.stats
    for text in (
        f"connections: {s.connections} (refused {s.refused}, rejected {s.rejected}"
        + (f", {s.full} over --max-connections" if s.full else "") + f", errors {s.errors})",
        f"lines: client→controller {result.lines[Direction.CLIENT]}, "
        f"controller→client {result.lines[Direction.CONTROLLER]}",
        f"gaps: {result.gaps} ({result.lines_lost} lines not recorded)",
        *(f"file: {p}" for p in result.files),
    ):
        stdout.write(text)
    if result.error:
        err.write(f"rapidplan-analyzer: RECORDING FAILED during the run: {result.error}")
    if result.console_dropped:
        err.write(f"rapidplan-analyzer: {result.console_dropped} lines of console output were dropped (the "
                  "terminal was blocked or closed); forwarding was not affected")
    _exit_quietly(stdout, err)


def _exit_quietly(*outs: object) -> None:
    """Let the last lines out (2 s at most on a blocked terminal); a broken one must not end in a traceback."""
    import os

    from analyzer.proxy.console import ConsoleOut

    broken = False
    for o in outs:
        assert isinstance(o, ConsoleOut)
        broken = not o.flush(2.0) or o.broken or broken
    if broken:  # interpreter shutdown would flush into the dead stream and print "Exception ignored"
        devnull = os.open(os.devnull, os.O_WRONLY)
        for fd in (1, 2):
            with contextlib.suppress(OSError):
                os.dup2(devnull, fd)


def _live_checker(enabled: bool, overlay: Path | None = None, per_client_source: bool = False,  # type: ignore[no-untyped-def]
                  cell: Path | None = None):
    """The live checking tap factory for the proxy run (the proxy itself knows no rule). With a cell model the
    child checks RP4xx live too, and its kinematic replay moves the robots in the Foxglove view."""
    if not enabled:
        return None
    from analyzer.taps.livecheck import LiveChecker

    spec = load_rules(overlay)
    meta = {"listen": "", "client_source": "per-client" if per_client_source else "shared"}
    cell_path = str(cell.resolve()) if cell is not None else None
    return lambda console: LiveChecker(console, spec, metadata=meta, cell_path=cell_path)


def _foxglove_live(hostport: str, cell: Path | None = None):  # type: ignore[no-untyped-def]
    """The Foxglove WebSocket tap (analyzer/foxglove/live.py): binds now, before anything listens for the cell."""
    from analyzer.foxglove.live import start_live

    model = None
    if cell is not None:  # validated already (read_bundle)
        from analyzer.cell import load_cell

        model = load_cell(cell)
    try:
        fox = start_live(hostport, model)
    except ValueError as e:
        fail(str(e))
        raise
    typer.echo(f"rapidplan-analyzer: foxglove: serving {fox.url}", err=True)
    return fox
