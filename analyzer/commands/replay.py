from __future__ import annotations

import json
import shlex
from datetime import UTC, datetime
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail, progress
from analyzer.commands.diff import LatencyFactor, LatencyFloor, Tolerances
from analyzer.term import is_interactive, plural

SIM_UPSTREAM = "sim"


class TimingOption(StrEnum):
    LOCKSTEP = "lockstep"
    RECORDED = "recorded"


def replay(
    capture: Annotated[str, typer.Argument(help="the capture to replay (file, directory or glob)")],
    upstream: Annotated[str, typer.Option(help="HOST:PORT of the controller, or 'sim' for an in-process simulator")],
    timing: Annotated[TimingOption, typer.Option(help="lockstep: wait for replies as a careful PLC; recorded: "
                                                      "the original send times")] = TimingOption.LOCKSTEP,
    rate: Annotated[float, typer.Option(help="recorded timing: play this many times faster")] = 1.0,
    connection: Annotated[list[int] | None, typer.Option(help="replay only this original connection (repeat)")] = None,
    out: Annotated[Path | None, typer.Option(help="new capture (default captures/<name>-replay-<UTC time>.mcap)")] = None,
    live: Annotated[bool, typer.Option("--live/--no-live", help="terminal view, or one line per event")] = True,
    i_understand_this_moves_robots: Annotated[bool, typer.Option(
        "--i-understand-this-moves-robots", help="allow a target that is neither the simulator nor loopback")] = False,
    fault: Annotated[str | None, typer.Option(help="with --upstream sim: fault profile(s), comma-separated")] = None,
    speedup: Annotated[float | None, typer.Option(
        help="with --upstream sim: simulated time speedup (default: the one the capture was made with, else 1)"
    )] = None,
    timeout_factor: Annotated[float, typer.Option(help="lockstep: wait up to this x the original latency ...")] = 4.0,
    timeout_min: Annotated[float, typer.Option(help="... plus this many seconds for each reply")] = 1.0,
    tolerance: Tolerances = None,
    latency_factor: LatencyFactor = None,
    latency_floor_ms: LatencyFloor = None,
    diff_output: Annotated[Path | None, typer.Option(help="write the diff as JSON here")] = None,
) -> None:
    """Re-send a recorded session to a controller and record what it answers, then diff the two runs.

    Exit 0: the controller answered as in the original; 1: differences beyond tolerance; 2: nothing replayed."""
    from analyzer.capture.format import CaptureError
    from analyzer.capture.writer import CaptureWriter, check_writable, metadata_for
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.spec import SpecError
    from analyzer.proxy.addresses import parse_hostport
    from analyzer.proxy.console import LiveView, PlainLog
    from analyzer.replay.diff import config_from_options, diff_conversations, format_text
    from analyzer.replay.driver import connection_order, run_replay
    from analyzer.replay.plan import PlanError, Timing, WaitPolicy, check_target, describe, plan_replay
    from analyzer.replay.source import load_capture
    from analyzer.sim.faults import FaultError, parse_faults

    is_sim = upstream.strip().lower() == SIM_UPSTREAM
    try:
        target = None if is_sim else parse_hostport(upstream)
        faults = parse_faults(fault)
        config = config_from_options(tolerance or [], latency_factor, latency_floor_ms)
    except (ValueError, FaultError) as e:
        fail(str(e))
    if faults and not is_sim:
        fail("--fault needs --upstream sim (it configures the in-process simulator)")
    refusal = check_target(target[0], False, i_understand_this_moves_robots) if target is not None else None
    if refusal is not None:
        fail(f"refusing to replay: {refusal}")  # before reading anything: nothing is connected
    try:
        spec = load_spec()
        original = load_capture(capture, spec, progress("reading"))
        plan = plan_replay(original.conversation, capture, connection, Timing(timing.value), rate,
                           WaitPolicy(timeout_factor, timeout_min))
    except (CaptureError, SpecError, PlanError) as e:
        fail(str(e))
    if out is None:
        stem = original.paths[0].stem
        out = Path("captures") / f"{stem}-replay-{datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')}.mcap"
    try:
        check_writable(out)
    except CaptureError as e:
        fail(str(e))
    label = "the in-process simulator" + (f" (faults: {fault})" if faults else "") if is_sim else upstream
    typer.echo(describe(plan, label), err=True)
    order = connection_order(plan)

    def open_writer(upstream_label: str) -> CaptureWriter:
        meta = metadata_for(
            "replay", upstream_label, replay_of=",".join(str(p) for p in original.paths),
            replay_timing=plan.timing.value, replay_rate=f"{plan.rate:g}",
            replay_connections=",".join(map(str, order)),
        )
        return CaptureWriter(out, meta)

    console = LiveView() if live and is_interactive() else PlainLog()  # a pipe or a log gets plain lines
    try:
        if speedup is None:  # a capture recorded from the simulator says how fast it ran; match it
            try:
                speedup = float(original.metadata.get("sim_speedup", "1"))
            except ValueError:
                speedup = 1.0
        result = run_replay(plan, target, open_writer, spec, console, faults, speedup)
    except CaptureError as e:
        fail(str(e))
    except OSError as e:
        fail(f"cannot replay toward {upstream}: {e.strerror or e}")
    if result.refused and result.refused >= len(plan.connections):
        fail(f"cannot replay: {upstream} refused every connection (or cannot be reached); the new capture "
             f"{result.files[0] if result.files else out} records the attempts")
    lateness = sorted(abs(s.sent_s - s.scheduled_s) for s in result.sent)
    typer.echo(f"replayed {plural(len(result.sent), 'line')} in {result.duration_s:.2f} s"
               + (f", {result.not_sent} not sent (connection closed by the controller)" if result.not_sent else "")
               + (f", {plural(len(result.timeouts), 'wait')} timed out" if result.timeouts else "")
               + (f"; send time error p99 {lateness[int(0.99 * (len(lateness) - 1))] * 1e3:.3f} ms"
                  if lateness and plan.timing is Timing.RECORDED else ""), err=True)
    for f in result.files:
        typer.echo(f"file: {f}", err=True)
    if result.recorder_error:
        typer.echo(f"rapidplan-analyzer: RECORDING FAILED during the run: {result.recorder_error}", err=True)
    try:
        new = load_capture(str(result.files[0]) if len(result.files) == 1 else str(out), spec,
                           progress("reading the replay"))
    except CaptureError as e:
        fail(f"cannot read the new capture back: {e}")
    diffed = diff_conversations(original.conversation, new.conversation, spec, config, list(order), capture,
                                str(result.files[0]), original.notes + new.notes)
    from analyzer.term import printable

    typer.echo(printable(format_text(diffed)))
    new_arg = str(result.files[0]) if len(result.files) == 1 else str(out)
    typer.echo(f"HTML: rapidplan-analyzer report {shlex.quote(new_arg)} --baseline {shlex.quote(capture)}", err=True)
    if diff_output is not None:
        try:
            diff_output.write_text(json.dumps(diffed.to_json(), indent=2) + "\n")
        except OSError as e:
            fail(f"cannot write {diff_output}: {e.strerror or e}")
    raise typer.Exit(1 if diffed.differs else 0)
