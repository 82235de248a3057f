"""What a rule unit gets: the spec, the configuration, per-run state, and `emit()`."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from analyzer.checks.config import CheckConfig
from analyzer.checks.finding import Finding
from analyzer.protocol.spec import ApiSpec, Confidence, RuleMeta, Severity

EVIDENCE_CHARS = 300


def shorten(text: str, n: int = EVIDENCE_CHARS) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


class Context:
    """What a rule unit gets: the spec, the configuration and `emit()`. `emit` fills in code and severity from
    the catalog and configuration and caps findings that rest on an `assumed` fact at warning unless strict."""

    __slots__ = ("_meta", "_sev", "cell", "config", "out", "spec", "state", "strict")

    def __init__(self, spec: ApiSpec, config: CheckConfig, enabled: Iterable[RuleMeta]) -> None:
        self.spec = spec
        self.config = config
        self.strict = config.strict
        self.out: list[Finding] = []
        self.cell: Any = None  # analyzer.cell.Cell when RP4xx runs (check --cell)
        self.state: dict[str, Any] = {}  # per-run state of rule modules, by module (e.g. the RP3xx tracker)
        self._meta: dict[str, RuleMeta] = {m.symbol: m for m in enabled}
        self._sev: dict[str, Severity] = {m.symbol: config.severity_of(m) for m in self._meta.values()}

    def enabled(self, symbol: str) -> bool:
        return symbol in self._meta

    def emit(
        self,
        symbol: str,
        message: str,
        *,
        confidence: Confidence = Confidence.DOCUMENTED,
        connection: int | None = None,
        line: int | None = None,
        direction: str | None = None,
        time_ns: int | None = None,
        topic: str | None = None,
        id: str | None = None,
        evidence: str | None = None,
        key: str = "",
        related_line: int | None = None,
        related_direction: str | None = None,
        max_severity: Severity | None = None,
    ) -> None:
        meta = self._meta.get(symbol)
        if meta is None:
            return
        sev = self._sev[symbol]
        if confidence is Confidence.ASSUMED and not self.strict and sev > Severity.WARNING:
            sev = Severity.WARNING
        if max_severity is not None and sev > max_severity and not self.strict:
            sev = max_severity  # the controller's own answer outweighs a guess; --strict trusts rules/ entirely
        self.out.append(
            Finding(symbol, meta.code, sev, message, confidence, connection, line, direction, time_ns, topic, id,
                    None if evidence is None else shorten(evidence), key, related_line, related_direction)
        )
