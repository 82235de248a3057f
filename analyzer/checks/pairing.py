"""RP2xx replies and pairing: each unit looks at one `ReplyEvent` (or an unanswered request / seq) from the
checker's reply lifecycle (analyzer/checks/checker.py) and reports one rule."""

from __future__ import annotations

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import (
    MalformedEvent,
    PendingRequest,
    ReplyEvent,
    SeqStatus,
    UnansweredEvent,
    UndelayedEvent,
)
from analyzer.protocol.messages import ReplyFormat, ReplyKind
from analyzer.protocol.spec import Confidence


def _at_reply(ev: ReplyEvent) -> dict[str, object]:
    p = ev.request
    return {
        "connection": ev.connection,
        "line": ev.line,
        "direction": "controller",
        "time_ns": ev.time_ns,
        "topic": ev.reply.topic,
        "id": p.id if p is not None else (ev.reply.id if isinstance(ev.reply.id, str) else None),
        "evidence": ev.text,
        "related_line": p.line if p is not None else None,
        "related_direction": "client" if p is not None else None,
    }


def _at_request(p: PendingRequest) -> dict[str, object]:
    return {
        "connection": p.connection,
        "line": p.line,
        "direction": "client",
        "time_ns": p.time_ns,
        "topic": p.topic,
        "id": p.id,
        "evidence": p.text,
    }


_WHY = {
    "closed": "before the connection closed",
    "timeout": "within the response timeout",
    "skipped": "(a later request was answered first)",
    "end": "before the capture ended",
}


@rule("missing-response", "unanswered")
def missing_response(ctx: Context, ev: UnansweredEvent) -> None:
    p = ev.request
    ctx.emit("missing-response", f"{p.topic or 'request'} got no Response {_WHY.get(ev.why, ev.why)}",
             confidence=p.answer_conf, key=ev.why, **_at_request(p))  # type: ignore[arg-type]


@rule("unsolicited-response", "reply")
def unsolicited_response(ctx: Context, ev: ReplyEvent) -> None:
    if ev.reply.kind is ReplyKind.RESPONSE and ev.request is None:
        ctx.emit("unsolicited-response", f"{ev.reply.topic} Response with no request outstanding on connection "
                 f"{ev.connection}", **_at_reply(ev))  # type: ignore[arg-type]


@rule("response-topic-mismatch", "reply")
def response_topic_mismatch(ctx: Context, ev: ReplyEvent) -> None:
    p = ev.request
    if p is None or p.topic is None:
        return
    if (ev.reply.kind is ReplyKind.RESPONSE or ev.seq_status is SeqStatus.KNOWN) and (
        ev.reply.topic.lower() != p.topic.lower()
    ):
        ctx.emit("response-topic-mismatch", f"{ev.reply.kind.value} topic {ev.reply.topic} answers a "
                 f"{p.topic} request (line {p.line})", key=f"{p.topic}->{ev.reply.topic}",
                 **_at_reply(ev))  # type: ignore[arg-type]


@rule("response-id-mismatch", "reply")
def response_id_mismatch(ctx: Context, ev: ReplyEvent) -> None:
    p = ev.request
    r = ev.reply
    if p is None or p.id is None or r.format is not ReplyFormat.YAML:
        return
    got = r.id if isinstance(r.id, str) else None
    if got == p.id:
        return
    # Section 3.3: "If a client provided an id, the same id will be returned in the responses" (all of them; the
    # Feedback and DelayedResponse templates carry it too).
    conf = Confidence.DOCUMENTED
    what = f"id {got}" if got is not None else "no id"
    ctx.emit("response-id-mismatch", f"{r.kind.value} carries {what}, the request (line {p.line}) has id {p.id}",
             confidence=conf, key=r.kind.value, **_at_reply(ev))  # type: ignore[arg-type]


@rule("missing-delayed-response", "undelayed")
def missing_delayed_response(ctx: Context, ev: UndelayedEvent) -> None:
    s = ev.seq
    p = s.request
    topic = p.topic if p is not None else None
    ctx.emit("missing-delayed-response", f"{topic or 'request'} announced seq {s.seq} but no DelayedResponse "
             f"followed {_WHY.get(ev.why, ev.why)}", connection=s.connection, line=s.response_line,
             direction="controller", time_ns=s.response_ns, topic=topic, id=p.id if p else None,
             evidence=s.response_text or None, key=ev.why, related_line=p.line if p else None,
             related_direction="client" if p else None)


@rule("orphan-delayed-response", "reply")
def orphan_delayed_response(ctx: Context, ev: ReplyEvent) -> None:
    if ev.seq_status is SeqStatus.ORPHAN:
        seq = f"seq {ev.reply.seq}" if ev.reply.seq is not None else "no seq (and no outstanding request)"
        ctx.emit("orphan-delayed-response", f"{ev.reply.kind.value} for {seq} that no Response announced",
                 confidence=Confidence.DOCUMENTED if ev.reply.seq is not None else Confidence.ASSUMED,
                 key=ev.reply.kind.value, **_at_reply(ev))  # type: ignore[arg-type]


@rule("duplicate-seq", "reply")
def duplicate_seq(ctx: Context, ev: ReplyEvent) -> None:
    r = ev.reply
    if ev.seq_status is SeqStatus.DUPLICATE:
        ctx.emit("duplicate-seq", f"seq {r.seq} announced again (seq is globally unique)", key="announced",
                 **_at_reply(ev))  # type: ignore[arg-type]
    elif ev.seq_status is SeqStatus.AFTER_DELAYED and r.kind is ReplyKind.DELAYED:
        ctx.emit("duplicate-seq", f"a second DelayedResponse for seq {r.seq}", key="delayed-twice",
                 **_at_reply(ev))  # type: ignore[arg-type]


@rule("feedback-after-delayed", "reply")
def feedback_after_delayed(ctx: Context, ev: ReplyEvent) -> None:
    if ev.seq_status is SeqStatus.AFTER_DELAYED and ev.reply.kind is ReplyKind.FEEDBACK:
        ctx.emit("feedback-after-delayed", f"Feedback for seq {ev.reply.seq} after its DelayedResponse",
                 **_at_reply(ev))  # type: ignore[arg-type]


@rule("wrong-response-format", "reply")
def wrong_response_format(ctx: Context, ev: ReplyEvent) -> None:
    exp = ev.expected_format
    if exp is None or ev.reply.format is exp:
        return
    ctx.emit("wrong-response-format", f"{ev.reply.format.value.upper()} reply on a connection whose replies are "
             f"{exp.value.upper()}", confidence=ev.format_confidence, key=f"{exp.value}",
             **_at_reply(ev))  # type: ignore[arg-type]


@rule("malformed-response", "malformed")
def malformed_response(ctx: Context, ev: MalformedEvent) -> None:
    p = ev.request
    ctx.emit("malformed-response", f"neither a YAML nor a CSV reply ({ev.error.reason})", connection=ev.connection,
             line=ev.line, direction="controller", time_ns=ev.time_ns, topic=p.topic if p else None,
             id=p.id if p else None, evidence=ev.text, key=ev.error.reason,
             related_line=p.line if p else None, related_direction="client" if p else None)


@rule("accepted-invalid-request", "reply")
def accepted_invalid_request(ctx: Context, ev: ReplyEvent) -> None:
    p = ev.request
    if p is None or not p.rejecting or ev.reply.kind is not ReplyKind.RESPONSE or ev.reply.code != 0:
        return
    # Only a documented fact makes an accepting controller wrong; against an inferred or assumed one it is the
    # better witness (the formation finding itself says so, and spec-diff lists it).
    documented = [x for x in p.rejecting if x.confidence >= Confidence.DOCUMENTED]
    if not documented:
        return
    v = documented[0]
    conf = min(x.confidence for x in documented)
    ctx.emit("accepted-invalid-request", f"the controller accepted {p.topic or 'the request'} (code 0) although "
             f"it must be rejected: {v.message} [{v.rule}]", confidence=conf, key=f"{v.rule}|{v.key}",
             **_at_reply(ev))  # type: ignore[arg-type]


@rule("request-failed", "reply")
def request_failed(ctx: Context, ev: ReplyEvent) -> None:
    r = ev.reply
    if r.code == 0 or r.kind is ReplyKind.FEEDBACK:
        return
    ec = ctx.spec.error_codes.get(r.code)
    name = ec.name if ec is not None else "unknown code"
    msg = f": {r.error_msg}" if r.error_msg and r.error_msg != name else ""
    ctx.emit("request-failed", f"{r.topic} {r.kind.value} failed with {r.code} {name}{msg}",
             confidence=ec.confidence if ec is not None else Confidence.DOCUMENTED, key=str(r.code),
             **_at_reply(ev))  # type: ignore[arg-type]


@rule("oversize-not-closed", "reply")
def oversize_not_closed(ctx: Context, ev: ReplyEvent) -> None:
    o = ev.after_oversize
    if o is None:
        return
    conf = ctx.spec.formation.max_request_bytes.confidence
    ctx.emit("oversize-not-closed", f"the connection stayed open after the 2 KB+ request on line {o.line}: the "
             "controller answered a later request", confidence=conf, connection=o.connection, line=o.line,
             direction="client", time_ns=o.time_ns, topic=o.topic, id=o.id, evidence=o.text,
             related_line=ev.line, related_direction="controller")


@rule("slow-response", "reply")
def slow_response(ctx: Context, ev: ReplyEvent) -> None:
    p = ev.request
    if p is None or ev.reply.kind is not ReplyKind.RESPONSE:
        return
    dt = ev.time_ns - p.time_ns
    limit = ctx.config.thresholds.slow_response_s
    own = p.command.slow_response_s if p.command is not None else None
    if own is not None and own.value > limit:
        limit = own.value  # Connect, EnterOperationMode: connecting the robots may take this long
    if dt > limit * 1e9:
        ctx.emit("slow-response", f"{ev.reply.topic} Response after {dt / 1e9:.3f} s (threshold {limit:g} s)",
                 key="slow", **_at_reply(ev))  # type: ignore[arg-type]


@rule("csv-field-count", "reply")
def csv_field_count(ctx: Context, ev: ReplyEvent) -> None:
    r = ev.reply
    if r.format is not ReplyFormat.CSV or r.code != 0:
        return
    cmd = ctx.spec.command(r.topic)
    if cmd is None:
        return
    rs = cmd.replies.get(r.kind)
    if rs is None:
        return
    n = rs.csv_field_count
    if n is None:
        want = len(rs.csv_fields) - 1  # a trailing name* takes the rest (zero or more)
        if len(r.fields) >= want:
            return
        expected = f"at least {want}"
    else:
        if len(r.fields) == n:
            return
        expected = str(n)
    ctx.emit("csv-field-count", f"{r.wire_topic} has {len(r.fields)} fields after the code, the spec says "
             f"{expected} ({', '.join(rs.csv_fields) or 'none'})", confidence=rs.confidence,
             key=f"{r.wire_topic}|{len(r.fields)}", **_at_reply(ev))  # type: ignore[arg-type]


@rule("data-on-error-reply", "reply")
def data_on_error_reply(ctx: Context, ev: ReplyEvent) -> None:
    r = ev.reply
    if r.format is not ReplyFormat.YAML or r.code == 0:
        return
    # The seq is the pairing key every reply of a long command carries (section 3.3), not returned data.
    extra = [k for k in r.data if k != "seq"] if isinstance(r.data, dict) else []
    if extra:
        ctx.emit("data-on-error-reply", f"{r.kind.value} with error {r.code} also carries data "
                 f"({', '.join(map(str, extra[:4]))}): if an error occurs, data is not returned",
                 key="data", **_at_reply(ev))  # type: ignore[arg-type]
    elif r.error_msg is None:
        ctx.emit("data-on-error-reply", f"{r.kind.value} error {r.code} has no msg: the error key holds code and msg",
                 key="msg", **_at_reply(ev))  # type: ignore[arg-type]


@rule("delayed-without-seq", "reply")
def delayed_without_seq(ctx: Context, ev: ReplyEvent) -> None:
    r = ev.reply
    s = ev.seq_state
    if r.kind is not ReplyKind.DELAYED or r.seq is not None or s is None:
        return
    topic = s.request.topic if s.request is not None else r.topic
    ctx.emit("delayed-without-seq", f"{topic} DelayedResponse carries no seq; its Response announced seq {s.seq} "
             "(both the immediate and the delayed response carry the globally unique seq)",
             key=r.format.value, **_at_reply(ev))  # type: ignore[arg-type]
