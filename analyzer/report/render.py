"""ReportData -> one self-contained HTML file (inline CSS, JS and data; no network).

How this works: the page is `templates/report.html` with the stylesheet, the script and two data blocks put in
place of `@@NAME@@` markers in one pass (so nothing inserted is scanned again). The data block is JSON with every
`<`, `>` and `&` written as a `\\u00XX` escape, so no string from the capture can close the `<script>` element or
open a comment; the page's script inserts every capture string as a text node. The lines table is embedded as
plain JSON when small and as gzip+base64 when large (the browser unpacks it with `DecompressionStream`); see
docs/report.md for the size budget.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import re
from collections.abc import Mapping
from datetime import UTC, datetime
from importlib import resources
from pathlib import Path
from typing import Any

import analyzer
from analyzer.report.data import Lines, ReportData
from analyzer.report.motion_data import Kinematics
from analyzer.report.static import TABS, commands, render_static, tabs_of

MAX_PER_RULE = 100  # findings listed one by one per rule; the rest are counted (and summarised by the checker)
OCC_LIMIT = 2000  # occurrences of one group embedded one by one for the timeline; above: OCC_BINS counts
OCC_BINS = 1000
PLAIN_LINES_LIMIT = 512 * 1024  # bytes of lines JSON embedded as plain JSON; above this: gzip + base64
_MARK = re.compile(r"@@([A-Z]+)@@")
_JSON_ESCAPES = {ord("<"): "\\u003c", ord(">"): "\\u003e", ord("&"): "\\u0026",
                 0x2028: "\\u2028", 0x2029: "\\u2029"}


def script_json(value: Any) -> str:
    """JSON that is safe inside `<script type="application/json">`: no `</script>`, `<!--` or `]]>` can appear."""
    return json.dumps(value, ensure_ascii=True, separators=(",", ":"), allow_nan=False).translate(_JSON_ESCAPES)


def _template(name: str) -> str:
    return resources.files("analyzer.report").joinpath("templates", name).read_text("utf-8")


def _rel(t: int | None, t0: int) -> int | None:
    return None if t is None else t - t0


def _occurrences(occ: list[Any], t0: int, duration: int) -> dict[str, Any]:
    """Each occurrence of a group for the timeline: times (delta-coded, ns from t0) and rows when there are at
    most OCC_LIMIT, else counts in OCC_BINS equal bins over the capture (drawn as a density band)."""
    if len(occ) <= OCC_LIMIT:
        ts = [int(t) - t0 for t, _ in occ]
        return {"t": [ts[0]] + [ts[i] - ts[i - 1] for i in range(1, len(ts))] if ts else [], "r": [r for _, r in occ]}
    width = max(1, -(-max(1, duration) // OCC_BINS))
    bins = [0] * OCC_BINS
    for t, _ in occ:
        bins[min(OCC_BINS - 1, max(0, (int(t) - t0) // width))] += 1
    return {"bin_ns": width, "bins": bins}


def _finding(f: Mapping[str, Any], t0: int, duration: int = 0) -> dict[str, Any]:
    out = {k: v for k, v in f.items() if k not in ("time_ns", "first", "last", "occ")}
    if f.get("occ"):
        out["occ"] = _occurrences(list(f["occ"]), t0, duration)
    for k in ("rule", "code", "severity", "message", "evidence", "topic", "id", "confidence", "direction", "robot",
              "responsibility"):
        v = out.get(k)
        if v is not None and not isinstance(v, str):
            out[k] = str(v)
    t = f.get("time_ns")
    out["t"] = _rel(t, t0) if isinstance(t, int) else None
    out.setdefault("row", -1)
    for src, dst in (("first", "first_t"), ("last", "last_t")):
        v = f.get(src)
        if isinstance(v, Mapping):  # FindingGroup occurrence {connection, line, time_ns}
            v = v.get("time_ns")
        if isinstance(v, int):
            out[dst] = v - t0
    return out


def _kinematics(k: Kinematics | None, t0: int) -> dict[str, Any] | None:
    if k is None:
        return None
    moves = []
    for m in k.moves:
        moves.append({
            "robot": m.robot, "seq": m.seq, "connection": m.connection, "label": m.label,
            "t": [t - t0 for t in m.times_ns],
            "joints": [{"name": j.name, "lower": j.lower, "upper": j.upper, "unit": j.unit,
                        "values": [float(v) for v in j.values]} for j in m.joints],
            "clearance": None if m.clearance is None else [float(v) for v in m.clearance],
            "margin": m.margin,
            "collisions": [{"t": c.time_ns - t0, "label": c.label, "view": c.view,
                            "segments": [list(map(float, q)) for q in c.segments],
                            "boxes": [list(map(float, b)) for b in c.boxes],
                            "contact": list(c.contact) if c.contact else None, "names": list(c.names),
                            "obstacle": c.obstacle} for c in m.collisions],
        })
    return {"cell": k.cell, "moves": moves}


def _lines_payload(data: ReportData, t0: int) -> dict[str, Any]:
    L = data.lines
    t = L.time_ns
    deltas = [t[0] - t0] + [t[i] - t[i - 1] for i in range(1, len(t))] if t else []
    return {"delta": True, "c": L.connection, "d": [0 if d == "client" else 1 for d in L.direction], "i": L.index,
            "t": deltas, "x": L.text, "r": L.related, "k": L.kind, "s": L.seq}


def _diff_payload(diff: Mapping[str, Any] | None, L: Lines) -> dict[str, Any] | None:
    """The diff section's data, each difference given `row`: its request's row in this capture (-1: none)."""
    if diff is None:
        return None
    rows: dict[tuple[int, int], int] = {}
    for r, d in enumerate(L.direction):
        if d == "client":
            rows[(L.connection[r], L.index[r])] = r
    out = dict(diff)
    diffs = []
    for d in diff.get("differences") or []:
        x = dict(d)
        c, i = x.get("new_connection"), x.get("new_line")
        x["row"] = rows.get((c, i), -1) if isinstance(c, int) and isinstance(i, int) else -1
        diffs.append(x)
    out["differences"] = diffs
    return out


def build_payload(data: ReportData, max_per_rule: int = MAX_PER_RULE) -> tuple[dict[str, Any], str]:
    """The JSON the page reads, and the base64 gzip of the lines table ('' when embedded as plain JSON)."""
    L = data.lines
    starts = [t for t in (*L.time_ns[:1], *(c.opened_ns for c in data.connections)) if t]
    t0 = min(starts) if starts else 0
    ends = [*L.time_ns[-1:], *(c.closed_ns or 0 for c in data.connections),
            *((m.end_ns or m.start_ns) for m in data.moves), *(iv.end_ns for iv in data.modes)]
    duration = max(0, max(ends, default=t0) - t0)

    listed: list[dict[str, Any]] = []
    per_rule: dict[str, int] = {}
    omitted: dict[str, int] = {}
    for f in sorted(data.findings, key=lambda f: (f.get("time_ns") or 0)):
        code = str(f.get("code", "?"))
        n = per_rule.get(code, 0)
        if n >= max_per_rule:
            omitted[code] = omitted.get(code, 0) + int(f.get("count") or 1)
            continue
        per_rule[code] = n + 1
        listed.append(_finding(f, t0, duration))

    robots = sorted({m.robot for m in data.moves} | {str(f["robot"]) for f in data.findings if f.get("robot")})
    payload: dict[str, Any] = {
        "v": 1,
        "capture": data.capture,
        "capture_arg": data.capture_arg,
        "cell_arg": data.cell_arg,
        "meta": dict(data.meta),
        "tool_version": analyzer.__version__,
        "api_version": analyzer.API_VERSION,
        "generated": datetime.now(UTC).strftime("%Y-%m-%d %H:%M:%SZ"),
        "t0": str(t0),
        "duration_ns": duration,
        "nlines": len(L),
        "checked": True,
        "findings": listed,
        "omitted": omitted,
        "max_per_rule": max_per_rule,
        "rules": {k: dict(v) for k, v in data.rules.items()},
        "connections": [{"id": c.id, "client": c.client, "upstream": c.upstream, "opened": _rel(c.opened_ns, t0),
                         "closed": _rel(c.closed_ns, t0), "closed_by": c.closed_by, "reason": c.reason}
                        for c in data.connections],
        "robots": robots,
        "moves": [[m.robot, m.seq, m.topic, m.connection, m.start_ns - t0, _rel(m.end_ns, t0), m.code, m.request_row]
                  for m in data.moves],
        "modes": [[iv.start_ns - t0, iv.end_ns - t0, iv.mode] for iv in data.modes],
        "kinematics": _kinematics(data.kinematics, t0),
        "cell_note": data.cell_note,
        "problems": list(data.problems),
        "gaps": [{**{k: v for k, v in g.items() if k != "time_ns"}, "t": g["time_ns"] - t0} for g in data.gaps],
        "diff": _diff_payload(data.diff, L),
        "responsibilities": {k: dict(v) for k, v in data.responsibilities.items()},
        "latency": list(data.latency),
        "slowest": [{**{k: v for k, v in x.items() if k != "time_ns"}, "t": x["time_ns"] - t0} for x in data.slowest],
        "cell": data.cell,
        "commands": commands(data),
        "tabs": [t.id for t in tabs_of(data)],
        "lines": None,
        "lines_note": "",
    }
    lines_json = script_json(_lines_payload(data, t0))
    if len(lines_json) <= PLAIN_LINES_LIMIT:
        payload["lines"] = json.loads(lines_json)
        payload["lines_note"] = f"All {len(L):,} lines are embedded."
        return payload, ""
    packed = base64.b64encode(gzip.compress(lines_json.encode("ascii"), compresslevel=6, mtime=0)).decode("ascii")
    payload["lines_note"] = (f"All {len(L):,} lines are embedded, gzip-compressed "
                             f"({len(lines_json) / 1e6:.1f} MB of JSON in {len(packed) / 1e6:.1f} MB).")
    return payload, packed


def script() -> str:
    """The page's script: the shared part, then every tab's panel (they register themselves; start() runs last)."""
    return "\n".join([_template("report.js"), *(_template(t.script) for t in TABS)])


def render_report(data: ReportData, out: Path | str | None = None, *, max_per_rule: int = MAX_PER_RULE) -> str:
    """Render `data` as one self-contained HTML document; write it to `out` when given. Returns the HTML."""
    payload, packed = build_payload(data, max_per_rule)
    parts = {
        "STATIC": render_static(data, payload),
        "TITLE": html.escape(data.capture),
        "GENERATOR": html.escape(analyzer.__version__),
        "CSS": _template("report.css"),
        "JS": script(),
        "DATA": script_json(payload),
        "LINES": packed,  # base64 alphabet only
    }
    page = _MARK.sub(lambda m: parts[m.group(1)], _template("report.html"))
    if out is not None:
        path = Path(out)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(page, "utf-8")
    return page
