"""RP1xx request formation: one unit per catalog rule, each reporting the matching `check_line` violation.

The validation itself is the protocol core's (`analyzer.protocol.validate.check_line`, no second parser); these
units turn its `Violation`s into findings with the request's place, topic and id.
"""

from __future__ import annotations

from analyzer.checks.checker import Context
from analyzer.checks.events import ViolationEvent
from analyzer.checks.registry import rule
from analyzer.protocol.spec import Confidence

SYMBOLS = (
    "missing-crlf",
    "request-too-long",
    "not-inline-yaml",
    "missing-topic",
    "unknown-topic",
    "invalid-request-type",
    "invalid-id",
    "missing-required-argument",
    "invalid-argument-value",
    "argument-out-of-range",
    "invalid-string-characters",
    "invalid-boolean",
    "null-like-string",
    "unknown-argument",
    "deprecated-topic",
    "non-ascii",
    "unsupported-move-combination",
)


def report_violation(ctx: Context, ev: ViolationEvent) -> None:
    r, v = ev.request, ev.violation
    confidence = v.confidence
    if v.rule == "request-too-long" and r.line.offset + len(r.line.data) > ctx.spec.formation.max_request_bytes.value:
        # Only the exact boundary (2048 vs 2000 bytes) is assumed; a longer line breaks "less than 2KB" either way.
        confidence = max(confidence, Confidence.DOCUMENTED)
    detail = []
    if v.expected:
        detail.append(f"expected {v.expected}")
    if v.got is not None and v.rule not in ("not-inline-yaml",):
        detail.append(f"got {v.got!r}")
    ctx.emit(
        v.rule,
        v.message,
        confidence=confidence,
        connection=r.connection,
        line=r.line.index,
        direction="client",
        time_ns=r.time_ns,
        topic=r.topic,
        id=r.id,
        evidence=r.text,
        key=f"{v.key or ''}|{v.expected or ''}|{v.got if v.rule in ('unknown-argument', 'unknown-topic') else ''}",
    )


for _symbol in SYMBOLS:
    rule(_symbol, "violation")(report_violation)
