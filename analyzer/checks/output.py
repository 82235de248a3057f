"""Report formats of `check`: text (rich), json (the findings contract), junit and sarif 2.1.0."""

from __future__ import annotations

import json
import re
from datetime import UTC, datetime
from typing import IO, Any
from xml.etree import ElementTree as ET

import analyzer
from analyzer.capture.reader import ReadReport
from analyzer.checks.finding import Finding, FindingGroup
from analyzer.checks.run import CheckResult
from analyzer.protocol.spec import ApiSpec, RuleMeta, Severity
from analyzer.term import plural, printable

FORMATS = ("text", "json", "junit", "sarif")
_SARIF_LEVEL = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}


def summary(result: CheckResult) -> dict[str, int]:
    c = result.counts()
    return {"lines": result.lines, "requests": result.requests, "connections": result.connections,
            "error": c[Severity.ERROR], "warning": c[Severity.WARNING], "info": c[Severity.INFO]}


def read_state(report: ReadReport | None) -> dict[str, Any]:
    """How much of the capture could be read: `complete`, `incomplete` (the tail is lost) or `damaged`."""
    if report is None or not report.incomplete:
        return {"state": "complete", "bytes_unread": 0, "problems": []}
    return {"state": "damaged" if report.damaged else "incomplete", "bytes_unread": report.bytes_unread,
            "problems": list(report.problems)}


def verdict(result: CheckResult) -> str:
    """The one word a check ends with. Never OK for a capture that was not read whole: a damaged or cut-off
    file can hide the very lines that would fail it."""
    state = read_state(result.report)
    if result.counts()[Severity.ERROR]:
        return "FAIL"
    if state["state"] == "damaged":
        return f"DAMAGED ({state['bytes_unread']:,} bytes unread)" if state["bytes_unread"] else "DAMAGED"
    if state["state"] == "incomplete":
        return f"INCOMPLETE ({state['bytes_unread']:,} bytes unread)" if state["bytes_unread"] else "INCOMPLETE"
    return "OK"


def to_json(result: CheckResult) -> dict[str, Any]:
    out = {
        "capture": result.capture,
        "api_version": result.spec.version,
        "tool_version": analyzer.__version__,
        "summary": summary(result),
        "findings": [finding_json(g, result.spec) for g in result.groups.sorted()],
    }
    state = read_state(result.report)
    if state["state"] != "complete":  # an added field, only then: a capture read whole keeps the exact shape
        out["read"] = state
    if result.spec.overlay is not None:  # an added field: which site overlay the findings were judged with
        out["rules_overlay"] = result.spec.overlay
    return out


def finding_json(g: FindingGroup, spec: ApiSpec) -> dict[str, Any]:
    """A group as the JSON contract has it, plus who must act on it (the catalog's `responsibility`)."""
    out: dict[str, Any] = g.to_json()
    meta = spec.catalog.by_code.get(g.first.code)
    out["responsibility"] = meta.responsibility if meta is not None else None
    return out


def _counterpart(result: CheckResult, f: Finding) -> tuple[str, str] | None:
    """The other side of a finding: the reply to a request, or the request a reply answers."""
    s = result.session
    if s is None or f.connection is None or f.line is None:
        return None
    if f.related_line is not None and f.related_direction is not None:
        text = s.line_text(f.connection, f.related_direction, f.related_line)
        mark = ">" if f.related_direction == "client" else "<"
        return (mark, text) if text is not None else None
    if f.direction == "client":
        text = s.reply_of(f.connection, f.line)
        return ("<", text) if text is not None else None
    return None


def _where(f: Finding) -> str:
    if f.connection is None:
        return "capture"
    parts = [f"connection {f.connection}"]
    if f.line is not None:
        parts.append(f"{f.direction or ''} line {f.line}".strip())
    return ", ".join(parts)


def _time(ns: int | None) -> str:
    if ns is None:
        return ""
    return datetime.fromtimestamp(ns / 1e9, UTC).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3]


def write_text(result: CheckResult, out: IO[str], color: bool = False) -> None:
    from rich.console import Console

    con = Console(file=out, force_terminal=color, no_color=not color, width=120, highlight=False)
    style = {Severity.ERROR: "bold red", Severity.WARNING: "yellow", Severity.INFO: "cyan"}
    groups = result.groups.sorted()
    for sev in (Severity.ERROR, Severity.WARNING, Severity.INFO):
        mine = [g for g in groups if g.first.severity is sev]
        if not mine:
            continue
        con.print(f"[{style[sev]}]{sev.label.upper()}S ({sum(g.count for g in mine)})[/]")
        for g in mine:
            f = g.first
            times = f" ×{g.count}, last {_where_last(g)}" if g.count > 1 else ""
            topic = f" {f.topic}" if f.topic else ""
            con.print(f"  [{style[sev]}]{f.code} {f.rule}[/]{_safe(topic)}  {_safe(_where(f))}  {_time(f.time_ns)}"
                      f"{_safe(times)}  [dim]({f.confidence.label})[/]")
            con.print(f"      {_safe(f.message)}")
            if f.evidence is not None:
                mark = "<" if f.direction == "controller" else ">"
                con.print(f"      [dim]{mark}[/] {_safe(f.evidence)}")
            other = _counterpart(result, f)
            if other is not None:
                con.print(f"      [dim]{other[0]}[/] {_safe(other[1][:300])}")
    s = summary(result)
    word, state = verdict(result), read_state(result.report)["state"]
    shown = f"[bold red]{word}[/]" if word != "OK" else "[bold green]OK[/]"
    if word == "FAIL" and state != "complete":  # the errors stand; what was not read may hold more
        shown += f" [bold red]({state.upper()})[/]"
    con.print(f"{shown} {_safe(result.capture)}: {plural(s['lines'], 'line')}, {plural(s['requests'], 'request')}, "
              f"{plural(s['connections'], 'connection')}; {plural(s['error'], 'error')}, "
              f"{plural(s['warning'], 'warning')}, {s['info']} info ({plural(len(groups), 'distinct finding')})")


def _safe(text: str) -> str:
    """Capture text for rich: its markup escaped, its control characters shown, not obeyed."""
    from rich.markup import escape

    return escape(printable(text, newlines=False))


def _where_last(g: FindingGroup) -> str:
    last = g.last
    return f"connection {last.connection} line {last.line} {_time(last.time_ns)}".strip()


def write_json(result: CheckResult, out: IO[str]) -> None:
    json.dump(to_json(result), out, indent=2)
    out.write("\n")


def _rules(result: CheckResult, enabled_only: bool = True) -> list[RuleMeta]:
    from analyzer.checks.registry import registry

    impls = registry()
    return [m for m in result.spec.catalog.rules if m.symbol in impls]


_NOT_XML = re.compile("[\ud800-\udfff\ufffe\uffff]")


def _xml(text: str) -> str:
    """Text XML 1.0 can hold: control characters (which it forbids) and lone surrogates shown as escapes."""
    return _NOT_XML.sub(lambda m: f"\\u{ord(m.group()):04x}", printable(text))


def write_junit(result: CheckResult, out: IO[str], rules: list[RuleMeta] | None = None) -> None:
    """JUnit XML as CI servers read it (one `<testsuite>`, a `<testcase>` per rule); it validates against
    tests/data/junit.xsd. A capture not read whole adds a testcase with an `<error>`."""
    rules = rules if rules is not None else _rules(result)
    by_rule: dict[str, list[FindingGroup]] = {}
    for g in result.groups.sorted():
        by_rule.setdefault(g.first.rule, []).append(g)
    name = "rapidplan-analyzer check"
    classname = _xml(f"rapidplan.{result.capture}")
    stamp = datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S")
    suite = ET.Element("testsuite", name=name, timestamp=stamp, time="0")
    failures = errors = 0
    state = read_state(result.report)
    if state["state"] != "complete":
        errors += 1
        tc = ET.SubElement(suite, "testcase", classname=classname, name="capture read whole", time="0")
        ET.SubElement(tc, "error", type=state["state"], message=_xml(verdict(result))).text = _xml(
            "\n".join(state["problems"]))
    for m in rules:
        tc = ET.SubElement(suite, "testcase", classname=classname, name=f"{m.code} {m.symbol}", time="0")
        groups = by_rule.get(m.symbol, [])
        bad = [g for g in groups if g.first.severity >= Severity.WARNING]
        if bad:
            failures += 1
            text = "\n".join(f"{_where(g.first)}: {g.first.message} (×{g.count})\n  {g.first.evidence or ''}"
                             for g in bad)
            fail = ET.SubElement(tc, "failure", type=bad[0].first.severity.label,
                                 message=_xml(f"{sum(g.count for g in bad)} finding(s): {bad[0].first.message}"))
            fail.text = _xml(text)
        elif groups:
            ET.SubElement(tc, "system-out").text = _xml("\n".join(
                f"{_where(g.first)}: {g.first.message} (×{g.count})" for g in groups))
    tests = len(rules) + (1 if state["state"] != "complete" else 0)
    suite.set("tests", str(tests))
    suite.set("failures", str(failures))
    suite.set("errors", str(errors))
    suite.set("skipped", "0")
    out.write('<?xml version="1.0" encoding="UTF-8"?>\n')
    out.write(ET.tostring(suite, encoding="unicode"))
    out.write("\n")


def to_sarif(result: CheckResult) -> dict[str, Any]:
    rules = _rules(result)
    index = {m.symbol: i for i, m in enumerate(rules)}
    results = []
    for g in result.groups.sorted():
        f = g.first
        logical = _where(f)
        results.append({
            "ruleId": f.code,
            "ruleIndex": index.get(f.rule, -1),
            "level": _SARIF_LEVEL[f.severity],
            "message": {"text": f.message},
            "locations": [{
                "physicalLocation": {"artifactLocation": {"uri": result.capture}},
                "logicalLocations": [{"name": logical, "kind": "member"}],
            }],
            "properties": {**{k: v for k, v in g.to_json().items() if k not in ("message", "code")}},
        })
    return {
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": {"driver": {
                "name": "rapidplan-analyzer",
                "version": analyzer.__version__,
                "informationUri": "https://github.com/rapidplan-analyzer",
                "rules": [{
                    "id": m.code,
                    "name": m.symbol,
                    "shortDescription": {"text": m.symbol},
                    "fullDescription": {"text": m.rationale},
                    "defaultConfiguration": {"level": _SARIF_LEVEL[m.severity]},
                    "properties": {"section": m.section, "live": m.live},
                } for m in rules],
            }},
            "results": results,
        }],
    }


def write_sarif(result: CheckResult, out: IO[str]) -> None:
    json.dump(to_sarif(result), out, indent=2)
    out.write("\n")


def write(result: CheckResult, fmt: str, out: IO[str], color: bool = False) -> None:
    if fmt == "text":
        write_text(result, out, color)
    elif fmt == "json":
        write_json(result, out)
    elif fmt == "junit":
        write_junit(result, out)
    elif fmt == "sarif":
        write_sarif(result, out)
    else:
        raise ValueError(f"unknown format {fmt!r}")
