"""RP5xx transport and capture: connection ends, recorder gaps and damaged files."""

from __future__ import annotations

from analyzer.capture.reader import ReadReport
from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import ConnectionSeen
from analyzer.protocol.records import ConnectionEventKind, GapRecord
from analyzer.protocol.spec import Confidence

_ORDERLY = (None, "eof", "shutdown")


@rule("connection-reset", "connection")
def connection_reset(ctx: Context, seen: ConnectionSeen) -> None:
    ev = seen.event
    where = {"connection": ev.connection, "time_ns": ev.time_ns, "evidence": f"{ev.client} -> {ev.upstream}"}
    by = f" by the {ev.closed_by.value}" if ev.closed_by is not None else ""
    if ev.kind is ConnectionEventKind.ERROR:
        ctx.emit("connection-reset", f"connection {ev.connection} failed{by}: {ev.reason or 'error'}",
                 key=f"error|{ev.reason}", **where)  # type: ignore[arg-type]
    elif ev.kind is ConnectionEventKind.REFUSED:
        ctx.emit("connection-reset", f"the controller refused connection {ev.connection}: {ev.reason or 'refused'}",
                 key="refused", **where)  # type: ignore[arg-type]
    elif ev.kind is ConnectionEventKind.CLOSE:
        left = []
        if seen.unanswered:
            left.append(f"{seen.unanswered} request(s) without Response")
        if seen.undelayed:
            left.append(f"{seen.undelayed} seq(s) without DelayedResponse")
        if seen.errored:
            return  # the error event was reported already
        if ev.reason not in _ORDERLY:
            ctx.emit("connection-reset", f"connection {ev.connection} ended{by} with {ev.reason}"
                     + (f", leaving {' and '.join(left)}" if left else ""), key=f"close|{ev.reason}",
                     **where)  # type: ignore[arg-type]
        elif left and ev.reason != "shutdown":
            ctx.emit("connection-reset", f"connection {ev.connection} closed{by} leaving {' and '.join(left)}",
                     key="unanswered", **where)  # type: ignore[arg-type]


@rule("capture-gap", "gap")
def capture_gap(ctx: Context, g: GapRecord) -> None:
    if g.lines_lost == 0 and g.bytes_lost > 0 and g.direction is not None:  # a hole in a stream (a pcap's)
        message = (f"the capture lacks {g.bytes_lost} bytes of the {g.direction.value} stream of connection "
                   f"{g.connection}: {g.reason}; the lines they cut are not judged, findings around here are "
                   "unreliable")
    else:
        what = f"{g.direction.value} lines" if g.direction is not None else "connection events"
        message = (f"the recorder lost {g.lines_lost} {what} ({g.bytes_lost} bytes) of connection {g.connection}: "
                   f"{g.reason}; findings around here are unreliable")
    ctx.emit("capture-gap", message, connection=g.connection,
             direction=g.direction.value if g.direction is not None else None, time_ns=g.time_ns,
             confidence=Confidence.DOCUMENTED, key=g.reason)


@rule("incomplete-capture", "capture")
def incomplete_capture(ctx: Context, report: ReadReport) -> None:
    if not report.incomplete:
        return
    for problem in report.problems or ["the capture was not finished cleanly"]:
        ctx.emit("incomplete-capture", f"recovered a damaged or unfinished file: {problem}", key=problem)
