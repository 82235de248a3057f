"""spec-diff: what the controller actually did, next to what rules/rapidplan-2.4.yaml says (and how sure it is).

How this works: the capture streams once through the checker (`Checker`, every rule enabled, findings thrown
away) with a `_Collector` as its observer, so requests and replies are paired by the checker's own lifecycle
(`on_link`), never by a second pairing. The controller's mode is the RP3xx tracker's (`analyzer.checks.modes`,
which runs on the shared `analyzer.protocol.modes` table): the collector reads the tracker's state when a
Response line arrives (`on_line` is called before the reply hook, so that is the state *before* the request's
own effect, exactly what RP301/RP302 judge) and keeps it until `on_link` pairs that Response with its request.
A mode counts only while the tracker knows it (GetMode answered, or a transition that fixes it succeeded, and no
mode change is still waiting for its DelayedResponse); a GetMode success counts in the mode it reports.

Facts compared, one row each (topic, fact, rules value + confidence, observed value, count, agrees):
- `replies.<kind>.yaml_keys`: the data keys of successful YAML replies per topic and reply kind
- `replies.<kind>.csv_fields`: the field count of successful CSV replies (a trailing `name*` is variable: at
  least the fixed fields)
- `seq`: whether successful Responses announced a seq
- `feedback`: whether Feedback was seen for the topic's calls
- `modes`: the modes in which the command got code 0 (each must be one the rules accept it in)
- `error_codes[N]`: every non-zero code seen, with its msg (known code? same name?)
- `GetMode wire string`: each mode string GetMode replied with (one of the `modes` names?)

- `formation: <key> <rule>`: a request our rules reject on a fact we only inferred or assumed (or observed at
  another site), which this controller accepted (code 0, and a successful DelayedResponse where one was due);
  and `formation (refused)`: a request our rules accept that the controller refused with a formation code
  (error_policy: ARGUMENTS_INVALID). Each accepted one also becomes an overlay fact (`--write-overlay`).

`agrees` is yes / no / unobserved (a reply kind the rules describe for a topic the capture used, but never
seen in that format). Documented facts are listed as well: a disagreement there matters just as much.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO

from analyzer.capture.reader import ReadReport, read_records
from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig
from analyzer.checks.modes import current_mode
from analyzer.protocol.framer import Line
from analyzer.protocol.messages import Mode, Reply, ReplyKind
from analyzer.protocol.records import ConnectionEvent
from analyzer.protocol.spec import ApiSpec, CommandSpec, Confidence, ReplySpec

if TYPE_CHECKING:
    from analyzer.protocol.events import PendingRequest, SeqState

YES, NO, UNOBSERVED = "yes", "no", "unobserved"
FORMATS = ("text", "json")
_ORDER = {NO: 0, YES: 1, UNOBSERVED: 2}
_KINDS = (ReplyKind.RESPONSE, ReplyKind.FEEDBACK, ReplyKind.DELAYED)


@dataclass(frozen=True, slots=True)
class Row:
    topic: str
    fact: str
    rules: str
    confidence: str
    observed: str
    count: int
    agrees: str


@dataclass
class SpecDiff:
    capture: str
    rows: list[Row]
    report: ReadReport = field(default_factory=ReadReport)
    overlay_facts: list[dict[str, Any]] = field(default_factory=list)  # analyzer.protocol.overlay format

    @property
    def disagrees(self) -> bool:
        return any(r.agrees == NO for r in self.rows)

    def sorted_rows(self) -> list[Row]:
        return sorted(self.rows, key=lambda r: (_ORDER[r.agrees], r.topic.lower(), r.fact))

    def summary(self) -> dict[str, int]:
        c = Counter(r.agrees for r in self.rows)
        return {"agree": c[YES], "disagree": c[NO], "unobserved": c[UNOBSERVED]}

    def to_json(self) -> dict[str, Any]:
        return {"capture": self.capture, "summary": self.summary(), "incomplete": self.report.incomplete,
                "problems": list(self.report.problems), "rows": [asdict(r) for r in self.sorted_rows()]}


@dataclass
class _Topic:
    keysets: dict[ReplyKind, Counter[tuple[str, ...]]] = field(default_factory=dict)
    csv_counts: dict[ReplyKind, Counter[int]] = field(default_factory=dict)
    with_seq: int = 0  # successful Responses that announced a seq
    without_seq: int = 0
    feedback: int = 0  # Feedback lines seen for this topic (paired or not)
    calls_feedback: int = 0  # successful calls linked, with at least one Feedback
    calls: int = 0  # successful calls linked (Response code 0)
    modes: Counter[str] = field(default_factory=Counter)
    unknown_mode: int = 0


class _Collector:
    """The checker's observer: replies per topic, and per paired request the mode its Response came in."""

    def __init__(self, spec: ApiSpec) -> None:
        self.spec = spec
        self.checker: Checker | None = None
        self.topics: dict[str, _Topic] = {}
        self.errors: dict[int, tuple[Counter[str], Counter[str]]] = {}  # code -> (msgs, topics)
        self.wire_modes: Counter[str] = Counter()
        # (topic, rule, key, expected, got, confidence) -> [count, first (connection, line, time_ns)]
        self.accepted: dict[tuple[str, str, str, str, str, str], list[Any]] = {}
        self.refused: dict[tuple[str, int], list[Any]] = {}  # (topic, code) -> [count, first place, text]
        self._formation_codes = frozenset(
            f.value for k, f in spec.error_policy.items()
            if k in ("invalid_argument", "out_of_range", "missing_argument", "unsupported_combination",
                     "unknown_topic", "invalid_request_type"))
        self._at_response: dict[tuple[int, int], str | None] = {}  # (conn, response line) -> mode before

    def _topic(self, name: str) -> _Topic:
        t = self.topics.get(name)
        if t is None:
            t = self.topics[name] = _Topic()
        return t

    def result(self, capture: str, report: ReadReport) -> SpecDiff:
        """The rows, once the checker has seen the whole capture (and `finish`ed)."""
        spec = self.spec
        rows: list[Row] = []
        for name in sorted(self.topics):
            rows.extend(_topic_rows(name, spec.command(name), self.topics[name]))
        rows.extend(_error_rows(spec, self.errors))
        rows.extend(_mode_rows(spec, self.wire_modes))
        formation, facts = _formation_rows(spec, self, capture)
        rows.extend(formation)
        return SpecDiff(capture, rows, report, facts)

    def _mode_now(self) -> str | None:
        assert self.checker is not None
        return current_mode(self.checker.ctx)

    # -- Observer ---------------------------------------------------------------------------------------

    def on_line(self, connection: int, direction: str, line: Line, time_ns: int, text: str, kind: str | None,
                topic: str | None, fmt: str | None, code: int | None, id: str | None, seq: int | None) -> None:
        if direction != "controller" or kind not in ("Response", "Feedback", "DelayedResponse") or topic is None:
            return
        assert self.checker is not None
        r = self.checker.lifecycle.parse(text)  # the checker just parsed this line: a cache hit, not a second parser
        if not isinstance(r, Reply):
            return
        t = self._topic(r.topic)
        if r.kind is ReplyKind.FEEDBACK:
            t.feedback += 1
        if r.code != 0:
            msgs, topics = self.errors.setdefault(r.code, (Counter(), Counter()))
            msgs[r.error_msg if r.error_msg is not None else ""] += 1
            topics[r.topic] += 1
        else:
            if r.format.value == "yaml":
                t.keysets.setdefault(r.kind, Counter())[tuple(sorted(r.data))] += 1
            else:
                t.csv_counts.setdefault(r.kind, Counter())[len(r.fields)] += 1
        if r.kind is ReplyKind.RESPONSE:
            mode = self._mode_now()
            if r.code == 0:
                if r.seq is not None:
                    t.with_seq += 1
                else:
                    t.without_seq += 1
                if r.topic == "GetMode":
                    raw = r.data.get("mode")
                    if raw is None and r.fields:
                        raw = r.fields[0]
                    if raw is not None:
                        wire = str(raw).strip()
                        self.wire_modes[wire] += 1
                        if wire.upper() in Mode.__members__:
                            mode = wire.upper()  # GetMode does not change the mode: it ran in the one it reports
            self._at_response[(connection, line.index)] = mode

    def on_link(self, request: PendingRequest, response_line: int | None, response_ns: int | None,
                response_code: int | None, seq: SeqState | None) -> None:
        if response_line is None:
            return
        mode = self._at_response.pop((request.connection, response_line), None)
        self._formation(request, response_ns, response_code, seq)
        if response_code != 0 or request.command is None or request.rejecting:
            return
        t = self._topic(request.command.name)
        t.calls += 1
        if seq is not None and seq.feedback:
            t.calls_feedback += 1
        if mode is None:
            t.unknown_mode += 1
        else:
            t.modes[mode] += 1

    def _formation(self, p: PendingRequest, response_ns: int | None, code: int | None, seq: SeqState | None) -> None:
        where = (p.connection, p.line, p.time_ns)
        accepted = code == 0 and (seq is None or seq.delayed_code in (None, 0))
        if accepted and p.rejecting:
            for v in p.rejecting:
                if v.confidence >= Confidence.DOCUMENTED:
                    continue  # a documented fact stays: that is RP211, a controller bug or spec drift
                k = (p.topic or "", v.rule, v.key or "", v.expected or "", v.got or "", v.confidence.label)
                entry = self.accepted.setdefault(k, [0, where])
                entry[0] += 1
        elif code in self._formation_codes and not p.rejecting and p.command is not None:
            entry = self.refused.setdefault((p.command.name, code), [0, where, p.text])
            entry[0] += 1

    def on_connection(self, event: ConnectionEvent) -> None:
        pass

    def on_setting(self, connection: int, time_ns: int, line: int, name: str, value: str) -> None:
        pass


# ------------------------------------------------------------------------------------------------ rows


def _fmt_counter(c: Counter[Any], show: Any = str) -> str:
    return ", ".join(f"{show(k)} x{n}" for k, n in c.most_common())


def _keys(keys: Sequence[str]) -> str:
    return "[" + ", ".join(keys) + "]"


def _reply_rows(name: str, cmd: CommandSpec | None, t: _Topic) -> list[Row]:
    rows: list[Row] = []
    for kind in _KINDS:
        rs: ReplySpec | None = cmd.replies.get(kind) if cmd is not None else None
        conf = rs.confidence.label if rs is not None else "-"
        keysets = t.keysets.get(kind)
        counts = t.csv_counts.get(kind)
        if rs is None and not keysets and not counts:
            continue
        fact = f"replies.{kind.value}.yaml_keys"
        if keysets:
            want = tuple(sorted(rs.yaml_keys)) if rs is not None else None
            ok = want is not None and set(keysets) == {want}
            rows.append(Row(name, fact, _keys(rs.yaml_keys) if rs is not None else "(no such reply)", conf,
                            _fmt_counter(keysets, _keys), sum(keysets.values()), YES if ok else NO))
        elif rs is not None:
            rows.append(Row(name, fact, _keys(rs.yaml_keys), conf, "-", 0, UNOBSERVED))
        fact = f"replies.{kind.value}.csv_fields"
        if counts:
            if rs is None:
                rules, ok = "(no such reply)", False
            else:
                n = rs.csv_field_count
                rules = _keys(rs.csv_fields) + (f" = {n} fields" if n is not None else
                                                 f" = {len(rs.csv_fields) - 1}+ fields")
                ok = all(c == n for c in counts) if n is not None else all(c >= len(rs.csv_fields) - 1 for c in counts)
            rows.append(Row(name, fact, rules, conf, _fmt_counter(counts, lambda k: f"{k} fields"),
                            sum(counts.values()), YES if ok else NO))
        elif rs is not None:
            rows.append(Row(name, fact, _keys(rs.csv_fields), conf, "-", 0, UNOBSERVED))
    return rows


def _topic_rows(name: str, cmd: CommandSpec | None, t: _Topic) -> list[Row]:
    rows = _reply_rows(name, cmd, t)
    if cmd is None:
        return rows
    n = t.with_seq + t.without_seq
    if n:
        obs = f"seq in {t.with_seq} of {n} successful Responses"
        ok = (t.with_seq == n) if cmd.seq.value else (t.with_seq == 0)
        rows.append(Row(name, "seq", str(cmd.seq.value).lower(), cmd.seq.confidence.label, obs, n, YES if ok else NO))
    if t.calls or t.feedback:
        seq_calls = t.with_seq
        if t.feedback:
            obs, ok = f"{t.feedback} Feedback lines ({t.calls_feedback} of {t.calls} calls)", cmd.feedback.value
        elif seq_calls:
            obs, ok = f"none in {t.calls} calls", not cmd.feedback.value
        else:
            obs, ok = f"none in {t.calls} calls (no seq announced)", not cmd.feedback.value
        rows.append(Row(name, "feedback", str(cmd.feedback.value).lower(), cmd.feedback.confidence.label, obs,
                        t.feedback or t.calls, YES if ok else NO))
    if t.modes or t.unknown_mode:
        allowed = [m.value for m in Mode if m.value in cmd.modes.value]
        extra = f" (+{t.unknown_mode} in an unknown mode)" if t.unknown_mode else ""
        if t.modes:
            ok = all(m in cmd.modes.value for m in t.modes)
            rows.append(Row(name, "modes (code 0 in)", "/".join(allowed) or "(any)", cmd.modes.confidence.label,
                            _fmt_counter(t.modes) + extra, sum(t.modes.values()), YES if ok else NO))
        else:
            rows.append(Row(name, "modes (code 0 in)", "/".join(allowed) or "(any)", cmd.modes.confidence.label,
                            f"mode unknown at all {t.unknown_mode} successes", 0, UNOBSERVED))
    return rows


def _error_rows(spec: ApiSpec, errors: dict[int, tuple[Counter[str], Counter[str]]]) -> list[Row]:
    rows = []
    for code in sorted(errors):
        msgs, topics = errors[code]
        known = spec.error_codes.get(code)
        where = ", ".join(sorted(topics)[:4]) + (", ..." if len(topics) > 4 else "")
        seen = [m for m in msgs if m]
        obs = _fmt_counter(Counter({m or "(no msg)": n for m, n in msgs.items()}))
        ok = known is not None and all(m == known.name for m in seen)
        rows.append(Row(where, f"error_codes[{code}]", known.name if known else "(unknown code)",
                        known.confidence.label if known else "-", obs, sum(msgs.values()), YES if ok else NO))
    return rows


def _mode_rows(spec: ApiSpec, wire: Counter[str]) -> list[Row]:
    names = {f.value: f for f in spec.modes}
    rows = []
    for s, n in wire.most_common():
        f = names.get(s)
        conf = f.confidence if f is not None else min((x.confidence for x in spec.modes), default=Confidence.ASSUMED)
        rows.append(Row("GetMode", "GetMode wire string", "|".join(names), conf.label, s, n,
                        YES if f is not None else NO))
    return rows


_SEGMENT = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)\[\d+\]\.(.+)$")


def _overlay_target(spec: ApiSpec, topic: str, key: str) -> tuple[str, str | None] | None:
    """Where a violation's key lives in rules/: (topic, argument key), a segment's key under its command."""
    if key == "topic":
        return topic, None
    if not key.startswith("data."):
        return None
    rest = key[5:]
    cmd = spec.command(topic)
    m = _SEGMENT.match(rest)
    if m is not None and cmd is not None:
        a = cmd.arg(m.group(1))
        if a is not None and a.segment_of is not None:
            topic, rest = a.segment_of, m.group(2)
            cmd = spec.command(topic)
    if "." in rest or "[" in rest:
        return None  # a nested mapping key: listed, not learned
    return topic, rest


def _iso(ns: int) -> str:
    return datetime.fromtimestamp(ns / 1e9, tz=UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def _formation_rows(spec: ApiSpec, c: _Collector, capture: str) -> tuple[list[Row], list[dict[str, Any]]]:
    rows: list[Row] = []
    facts: dict[tuple[str, str | None, str], dict[str, Any]] = {}
    for (topic, rule, key, expected, got, conf), (n, (conn, line, t)) in sorted(c.accepted.items()):
        short = key[5:] if key.startswith("data.") else key
        rows.append(Row(topic, f"formation: {short} {rule}", expected or "reject", conf,
                        f"accepted {got!r}" if got else "accepted", n, NO))
        target = _overlay_target(spec, topic, key)
        if target is None or rule == "unknown-argument":
            continue  # a nested key, or an ignored one: nothing to learn from code 0
        otopic, okey = target
        if rule == "unknown-topic" or okey is None:
            fk: tuple[str, str | None, str] = (otopic, None, "known")
            fact = facts.setdefault(fk, {"topic": otopic, "known": True})
        elif rule == "missing-required-argument":
            fact = facts.setdefault((otopic, okey, "required"), {"topic": otopic, "key": okey, "required": False})
        elif rule == "argument-out-of-range":
            try:
                x = float(got)
            except ValueError:
                continue  # a segment count (max_items): listed only
            cmd = spec.command(otopic)
            arg = cmd.arg(okey) if cmd is not None else None
            lo, hi = arg.range if arg is not None and arg.range is not None else (None, None)
            fact = facts.setdefault((otopic, okey, "range"), {"topic": otopic, "key": okey, "range": [lo, hi]})
            lo, hi = fact["range"]
            fact["range"] = [x if lo is None or x < lo else lo, x if hi is None or x > hi else hi]
        elif got:
            fact = facts.setdefault((otopic, okey, "accepted"), {"topic": otopic, "key": okey, "accepted": []})
            if got not in fact["accepted"]:
                fact["accepted"].append(got)
        else:
            continue
        fact.setdefault("confidence", "observed")
        fact.setdefault("source", f"{capture} connection {conn} line {line} at {_iso(t)}")
    for (topic, code), (n, _where, text) in sorted(c.refused.items()):
        rows.append(Row(topic, "formation (refused)", "accept", "-",
                        f"refused {code} {spec.error_name(code) or ''}: {text[:80]}".rstrip(), n, NO))
    return rows, list(facts.values())


def spec_diff(paths: Sequence[Path], spec: ApiSpec, capture: str = "") -> SpecDiff:
    """Stream the files of one capture; CaptureError propagates for files that cannot be read at all."""
    collector = _Collector(spec)
    checker = Checker(spec, CheckConfig(), collector)  # every rule: the RP3xx mode tracker must run
    collector.checker = checker
    report = ReadReport()
    feed = checker.feed
    for r in read_records(paths, report):
        feed(r)
    checker.finish(report)
    return collector.result(capture or ", ".join(str(p) for p in paths), report)


def overlay_document(diff: SpecDiff, spec: ApiSpec, tool_version: str) -> dict[str, Any]:
    """The rules overlay (analyzer.protocol.overlay) that teaches the validator what this controller accepted."""
    from analyzer.protocol.overlay import OVERLAY_FORMAT

    refused = [{"topic": r.topic, "observed": r.observed, "count": r.count}
               for r in diff.rows if r.fact == "formation (refused)"]
    doc: dict[str, Any] = {
        "rapidplan_rules_overlay": OVERLAY_FORMAT,
        "api_version": spec.version,
        "written_by": f"rapidplan-analyzer {tool_version} spec-diff",
        "capture": diff.capture,
        "written": datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z"),
        "facts": diff.overlay_facts,
    }
    if refused:
        doc["refused"] = refused  # for review: requests our rules accept that this controller refused
    return doc


# ------------------------------------------------------------------------------------------------ output


def write(diff: SpecDiff, fmt: str, out: TextIO, color: bool = False) -> None:
    if fmt == "json":
        json.dump(diff.to_json(), out, indent=2)
        out.write("\n")
        return
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    from analyzer.term import printable

    console = Console(file=out, force_terminal=color, no_color=not color, width=200 if not color else None)
    s = diff.summary()
    console.print(Text(printable(f"spec-diff {diff.capture}: {s['disagree']} disagree, {s['agree']} agree, "
                  f"{s['unobserved']} unobserved (rules/rapidplan-2.4.yaml vs what the controller did)")))
    if diff.report.incomplete:
        for p in diff.report.problems or ["capture incomplete"]:
            console.print(Text(printable(f"{'DAMAGED' if diff.report.damaged else 'INCOMPLETE'}: {p}")))
    table = Table(box=None, header_style="bold")
    for col in ("topic", "fact", "rules", "confidence", "observed", "count", "agrees"):
        table.add_column(col, justify="right" if col == "count" else "left", overflow="fold")
    style = {NO: "bold red", YES: "green", UNOBSERVED: "dim"}
    for r in diff.sorted_rows():
        cells = (r.topic, r.fact, r.rules, r.confidence, r.observed, str(r.count), r.agrees)
        table.add_row(*(Text(printable(c, newlines=False)) for c in cells), style=style[r.agrees])
    console.print(table)


# The collector for a caller that runs the checker itself (check_capture(spec_diff=True), in the fleet batch).
SpecDiffCollector = _Collector

__all__ = ["FORMATS", "NO", "UNOBSERVED", "YES", "Row", "SpecDiff", "SpecDiffCollector", "overlay_document",
           "spec_diff", "write"]
