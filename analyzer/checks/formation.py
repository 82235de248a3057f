"""RP1xx request formation: one unit per catalog rule, each reporting the matching `check_line` violation.

The validation itself is the protocol core's (`analyzer.protocol.validate.check_line`, no second parser); these
units turn its `Violation`s into findings with the request's place, topic and id.
"""

from __future__ import annotations

from analyzer.checks.checker import Context
from analyzer.checks.events import ViolationEvent
from analyzer.checks.registry import rule
from analyzer.protocol.validate import FORMATION_RULES


def report_violation(ctx: Context, ev: ViolationEvent) -> None:
    r, v = ev.request, ev.violation
    ctx.emit(
        v.rule,
        v.message,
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
