"""The one Finding type, and grouping of repeated findings into one readable entry.

A `Finding` is what a rule reports about one place of a capture. `FindingGroups` folds findings that are the
same mistake (same rule, topic and message key) into one `FindingGroup` with a count and the first and last
occurrence, so a 24-hour capture with the same mistake every cycle gives one entry; memory is bounded by the
number of distinct mistakes, not by the capture's length.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from analyzer.protocol.spec import Confidence, Severity


@dataclass(frozen=True, slots=True)
class Finding:
    """One rule violation at one place. `line` is the 1-based index within connection and direction."""

    rule: str  # catalog symbol, e.g. "invalid-boolean"
    code: str  # catalog code, e.g. "RP113"
    severity: Severity  # after configuration and the assumed-fact cap
    message: str
    confidence: Confidence = Confidence.DOCUMENTED
    connection: int | None = None
    line: int | None = None
    direction: str | None = None  # "client" | "controller" | None (capture-level findings)
    time_ns: int | None = None
    topic: str | None = None
    id: str | None = None
    evidence: str | None = None  # the offending line (shortened)
    key: str = ""  # what makes two findings "the same mistake" besides rule and topic
    related_line: int | None = None  # the other side: the request of a reply finding, or the reply
    related_direction: str | None = None

    @property
    def group_key(self) -> tuple[str, str | None, str]:
        return (self.rule, self.topic, self.key or self.message)

    def to_json(self) -> dict[str, object]:
        return {
            "rule": self.rule,
            "code": self.code,
            "severity": self.severity.label,
            "connection": self.connection,
            "line": self.line,
            "direction": self.direction,
            "time_ns": self.time_ns,
            "topic": self.topic,
            "id": self.id,
            "message": self.message,
            "evidence": self.evidence,
            "confidence": self.confidence.label,
        }


@dataclass(frozen=True, slots=True)
class Occurrence:
    connection: int | None
    line: int | None
    time_ns: int | None

    def to_json(self) -> dict[str, object]:
        return {"connection": self.connection, "line": self.line, "time_ns": self.time_ns}


@dataclass(slots=True)
class FindingGroup:
    """Repeated identical findings: the first one in full, how many, and where the last one was.

    `every`: each occurrence (connection, line, time_ns), only when the groups were made with `every=True`
    (the HTML report's timeline); a check keeps memory bounded by the number of distinct mistakes.
    """

    first: Finding
    count: int
    last: Occurrence
    every: list[Occurrence] | None = None

    def to_json(self) -> dict[str, object]:
        out = self.first.to_json()
        out["count"] = self.count
        out["first"] = Occurrence(self.first.connection, self.first.line, self.first.time_ns).to_json()
        out["last"] = self.last.to_json()
        return out


class FindingGroups:
    """Accumulates findings as they come (offline or live) and groups them."""

    __slots__ = ("_every", "_groups", "total")

    def __init__(self, every: bool = False) -> None:
        self._groups: dict[tuple[str, str | None, str], FindingGroup] = {}
        self.total = 0
        self._every = every  # keep each occurrence (FindingGroup.every)

    def add(self, finding: Finding) -> FindingGroup:
        """Count `finding` in its group; returns the group."""
        self.total += 1
        k = finding.group_key
        g = self._groups.get(k)
        occ = Occurrence(finding.connection, finding.line, finding.time_ns)
        if g is None:
            g = self._groups[k] = FindingGroup(finding, 1, occ, [occ] if self._every else None)
        else:
            g.count += 1
            g.last = occ
            if g.every is not None:
                g.every.append(occ)
        return g

    def extend(self, findings: Iterable[Finding]) -> None:
        for f in findings:
            self.add(f)

    def __iter__(self) -> Iterator[FindingGroup]:
        return iter(self.sorted())

    def __len__(self) -> int:
        return len(self._groups)

    def in_order(self) -> list[FindingGroup]:
        """In order of first occurrence."""
        return list(self._groups.values())

    def sorted(self) -> list[FindingGroup]:
        """Most severe first, then in order of first occurrence."""

        def order(g: FindingGroup) -> tuple[int, int, str, int]:
            f = g.first
            return (-int(f.severity), f.time_ns if f.time_ns is not None else -1, f.code, f.line or 0)

        return sorted(self._groups.values(), key=order)

    def counts(self) -> dict[Severity, int]:
        """Occurrences (not groups) per severity."""
        out = {s: 0 for s in Severity}
        for g in self._groups.values():
            out[g.first.severity] += g.count
        return out
