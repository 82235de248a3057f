"""RP1xx request formation: one unit per catalog rule, each reporting the matching `check_line` violation.

The validation itself is the protocol core's (`analyzer.protocol.validate.check_line`, no second parser); these
units turn its `Violation`s into findings with the request's place, topic and id.
"""

from __future__ import annotations

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import ViolationEvent
from analyzer.protocol.spec import Severity
from analyzer.protocol.validate import FORMATION_RULES


def report_violation(ctx: Context, ev: ViolationEvent) -> None:
    r, v = ev.request, ev.violation
    message = v.message
    if ev.accepted:
        # The controller is the better witness than a fact we only inferred or assumed: one warning, and
        # spec-diff lists the disagreement (no RP211 "controller bug" either).
        message += (f"; rules/ has this as {v.confidence.label} only, and this controller accepted the request "
                    "(code 0): see `spec-diff`")
    ctx.emit(
        v.rule,
        message,
        max_severity=Severity.WARNING if ev.accepted else None,
        confidence=v.confidence,
        connection=r.connection,
        line=r.line.index,
        direction="client",
        time_ns=r.time_ns,
        topic=r.topic,
        id=r.id,
        evidence=r.text,
        key=f"{v.key or ''}|{v.expected or ''}|{v.got if v.rule in ('unknown-argument', 'unknown-topic') else ''}",
    )


for _symbol in FORMATION_RULES:
    rule(_symbol, "violation")(report_violation)
