"""The part of the report that needs no script: verdict, counts, who must fix what, findings, latency.

How this works: `render_static(data, payload)` writes plain HTML (every capture string through `html.escape`)
from the same payload the page's script reads, so a mail preview, a ticket viewer or a browser with scripts
off shows the verdict and every listed finding with its lines; the script then adds filters, links into the
conversation, the timeline, the conversation and the charts on top (templates/*.js), without drawing these again.

`TABS` is the one list of the report's panels: the tab bar, the page's sections (the script-free panel, or a
placeholder) and the scripts that draw them (templates/panel-<id>.js) all come from it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from html import escape
from pathlib import Path, PurePosixPath
from typing import Any

from analyzer.report.data import KIND_REQUEST, ReportData

SEVERITIES = ("error", "warning", "info")
_RANK = {"error": 0, "warning": 1, "info": 2}
_SAFE_ARG = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_@%+=:,./-")


def e(x: object) -> str:
    return escape(str(x), quote=True)


def shell_quote(x: str) -> str:
    return x if x and set(x) <= _SAFE_ARG else "'" + x.replace("'", "'\\''") + "'"


def fmt_rel(ns: int | None) -> str:
    if ns is None:
        return "—"
    sec = ns / 1e9
    if abs(sec) < 60:
        return f"+{sec:.3f} s"
    m, r = divmod(sec, 60)
    if m < 60:
        return f"+{int(m)}:{r:06.3f}"
    h, m = divmod(m, 60)
    return f"+{int(h)}:{int(m):02d}:{r:06.3f}"


def fmt_dur(ns: int) -> str:
    sec = ns / 1e9
    if sec < 1:
        return f"{ns / 1e6:.1f} ms"
    if sec < 120:
        return f"{sec:.2f} s"
    m = int(sec // 60)
    if m < 120:
        return f"{m} min {round(sec - m * 60)} s"
    return f"{m // 60} h {m % 60} min"


def fmt_ms(ms: float) -> str:
    if ms >= 10_000:
        return f"{ms / 1000:.1f} s"
    if ms >= 1000:
        return f"{ms / 1000:.2f} s"
    return f"{ms:.1f} ms" if ms < 100 else f"{ms:.0f} ms"


def abs_time(t0: int, rel: int) -> str:
    ns = t0 + rel
    return datetime.fromtimestamp(ns // 1_000_000_000, UTC).strftime("%Y-%m-%dT%H:%M:%S") + f".{ns % 1_000_000_000 // 1000:06d}Z"


def plural(n: int, word: str) -> str:
    return f"{n:,} {word}{'' if n == 1 else 's'}"


def counts(payload: Mapping[str, Any]) -> dict[str, int]:
    """Occurrences per severity: listed findings (with their repeat counts) plus those not listed one by one."""
    c = dict.fromkeys(SEVERITIES, 0)
    for f in payload["findings"]:
        sev = f.get("severity")
        if sev in c:
            c[sev] += int(f.get("count") or 1)
    for code, n in (payload.get("omitted") or {}).items():
        sev = (payload["rules"].get(code) or {}).get("severity", "info")
        c[sev] += int(n)
    return c


def commands(data: ReportData) -> dict[str, str]:
    """The command lines of the report, relative to the directory that holds the capture."""
    cap = shell_quote(PurePosixPath(Path(data.capture_arg).as_posix()).name or data.capture_arg)
    cell = data.cell or {}
    cell_opt = f" --cell {shell_quote(cell['ref'])}" if cell.get("ref") else ""
    stem = Path(data.capture_arg).stem.replace("*", "_") or "capture"
    return {
        "check": f"rapidplan-analyzer check {cap}",
        "cell_opt": cell_opt,
        "foxglove": f"rapidplan-analyzer export {cap} --foxglove {shell_quote(stem + '.foxglove.mcap')}{cell_opt}",
    }


# ------------------------------------------------------------------------------------------------ header


def who_summary(findings: Iterable[Mapping[str, Any]], resp: Mapping[str, Mapping[str, str]]) -> list[dict[str, Any]]:
    """Per responsibility: distinct findings (groups) by severity, occurrences and codes, most urgent first."""
    out: dict[str, dict[str, Any]] = {}
    for f in findings:
        who = f.get("responsibility") or "client"
        o = out.setdefault(who, {"name": who, "label": (resp.get(who) or {}).get("label", who),
                                 "text": (resp.get(who) or {}).get("text", ""), "codes": {},
                                 "error": 0, "warning": 0, "info": 0, "n": 0})
        sev = f.get("severity", "info")
        o[sev] = o.get(sev, 0) + 1
        o["n"] += int(f.get("count") or 1)
        c = o["codes"].setdefault(str(f.get("code")), [sev, 0])
        c[1] += 1
    return sorted(out.values(), key=lambda o: (-o["error"], -o["warning"], -o["info"], o["name"]))


def who_sentence(who: Sequence[Mapping[str, Any]]) -> str:
    """"2 for the PLC / robot program, 1 for the controller" (errors and warnings: what someone must fix)."""
    parts = [f"{o['error'] + o['warning']} for {o['label']}" for o in who if o["error"] + o["warning"]]
    return ", ".join(parts)


def _header(data: ReportData, payload: Mapping[str, Any]) -> str:
    c = counts(payload)
    state = "fail" if c["error"] else "pass"
    label = "FAIL" if c["error"] else "PASS"
    if c["error"]:
        sub = f"{plural(c['error'], 'error')} found: the session broke rules the controller enforces."
    elif c["warning"]:
        sub = f"No errors; {plural(c['warning'], 'warning')} worth a look."
    else:
        sub = "No errors and no warnings."
    cs = "".join(f'<span class="count {s}{"" if c[s] else " zero"}" data-sev="{s}">{c[s]:,} {s}{"" if c[s] == 1 else "s"}'
                 "</span>" for s in SEVERITIES)
    t0 = int(payload["t0"])
    clients = list(dict.fromkeys(x["client"] for x in payload["connections"] if x["client"]))
    uplinks = list(dict.fromkeys([x["upstream"] for x in payload["connections"] if x["upstream"]]
                                 + ([data.meta["upstream"]] if data.meta.get("upstream") else [])))
    meta = payload["meta"]
    cell = data.cell
    facts = [
        ("Duration", fmt_dur(payload["duration_ns"])),
        ("Started (UTC)", abs_time(t0, 0) if t0 else "—"),
        ("Lines", f"{payload['nlines']:,}"),
        ("Connections", str(len(payload["connections"]))),
        ("Robots", ", ".join(payload["robots"]) or "—"),
        ("Controller", ", ".join(uplinks) or "—"),
        ("Client(s)", (", ".join(clients[:4]) + (f" … (+{len(clients) - 4})" if len(clients) > 4 else "")) or "—"),
        ("Proxy listened on", meta.get("listen") or "—"),
        ("Cell model", f"{cell['name']} {cell['digest']}" + (" (stored in the capture)" if cell["attached"] else "")
         if cell else "none (kinematic rules RP4xx not run)"),
        ("API version", meta.get("api_version") or payload["api_version"]),
        ("Recorded with", f"rapidplan-analyzer {meta.get('tool_version', '?')} (format {meta.get('format_version', '?')})"),
        ("Report by", f"rapidplan-analyzer {payload['tool_version']} at {payload['generated']}"),
    ]
    probs = list(payload["problems"]) + [
        f"recorder lost {plural(int(g['lines_lost']), 'line')} on connection #{g['connection']}"
        + (f" ({g['direction']})" if g.get("direction") else "") + f" at {fmt_rel(g['t'])}: {g['reason']}"
        for g in payload["gaps"]]
    who = who_summary(data.findings, data.responsibilities)
    out = ['<header class="verdict" id="verdict"><div class="wrap">',
           f'<div class="v-top"><span class="v-badge {state}" id="verdict-badge">{label}</span>'
           f'<h1>{e(data.capture)}</h1><div class="v-counts" id="counts">{cs}</div></div>',
           f'<p class="v-sub">{e(sub)}</p>']
    sentence = who_sentence(who)
    out.append('<div class="who" id="who"><h2>Who must fix what</h2>')
    if who:
        out.append(f'<p class="who-line" id="who-line">{e(sentence + ".") if sentence else "Nothing to fix; notes only."}</p><ul>')
        for o in who:
            sev = ", ".join(f"{o[s]} {s}{'' if o[s] == 1 or s == 'info' else 's'}" for s in SEVERITIES if o[s])
            codes = " ".join(f'<a class="sev-link {v[0]}" href="#rule-{e(k)}">{e(k)} '
                             f'{e((payload["rules"].get(k) or {}).get("symbol", ""))}</a>'
                             for k, v in sorted(o["codes"].items(), key=lambda kv: (_RANK[kv[1][0]], kv[0])))
            fix = o["error"] + o["warning"]
            what = (f"<b>{fix:,} to fix</b>" if fix else "<b>notes only</b>") + f" ({e(sev)}; {plural(o['n'], 'occurrence')})"
            out.append(f'<li data-resp="{e(o["name"])}"><span class="who-tag who-{e(o["name"])}">{e(o["label"])}</span> '
                       f'{what} <span class="note">— {e(o["text"])}</span><br>{codes}</li>')
        out.append("</ul>")
    else:
        out.append('<p class="who-line" id="who-line">Nothing to fix: no findings.</p>')
    out.append("</div>")
    out.append('<dl class="facts">' + "".join(f"<div><dt>{e(k)}</dt><dd>{e(v)}</dd></div>" for k, v in facts) + "</dl>")
    if probs:
        out.append('<ul class="problems">' + "".join(f"<li>{e(p)}</li>" for p in probs) + "</ul>")
    out.append("</div></header>")
    return "".join(out)


# ------------------------------------------------------------------------------------------------ findings


class _Context:
    """The lines around a finding, as the report's script used to pick them: its request and replies, and two
    lines before and after on the same connection."""

    def __init__(self, data: ReportData, t0: int) -> None:
        self.L = data.lines
        self.t0 = t0
        self.children: dict[int, list[int]] | None = None

    def family(self, row: int) -> list[int]:
        L = self.L
        if self.children is None:
            ch: dict[int, list[int]] = {}
            for r, q in enumerate(L.related):
                if q >= 0:
                    ch.setdefault(q, []).append(r)
            self.children = ch
        req = row if L.kind[row] == KIND_REQUEST else L.related[row]
        return [row] if req < 0 else [req, *self.children.get(req, [])]

    def html(self, row: int) -> str:
        L = self.L
        conn = L.connection[row]
        marks: dict[int, str] = {r: "rel" for r in self.family(row)[:6]}
        n = len(L)
        before = after = 0
        r = row - 1
        while r >= 0 and before < 2 and row - r < 5000:
            if L.connection[r] == conn:
                marks.setdefault(r, "")
                before += 1
            r -= 1
        r = row + 1
        while r < n and after < 2 and r - row < 5000:
            if L.connection[r] == conn:
                marks.setdefault(r, "")
                after += 1
            r += 1
        marks[row] = "hit"
        out = []
        prev = -1
        for r in sorted(marks):
            if prev >= 0 and r - prev > 1 and any(L.connection[x] == conn for x in range(prev + 1, r)):
                out.append('<div class="cl"><span class="t">⋯</span><span></span><span></span></div>')
            prev = r
            client = L.direction[r] == "client"
            cls = "dir-c" if client else "dir-s"
            out.append(f'<div class="cl {marks[r]}" title="{e(L.text[r])}"><span class="t">{fmt_rel(L.time_ns[r] - self.t0)}'
                       f'</span><span class="{cls}">{"→" if client else "←"}</span><span class="{cls}">{e(L.text[r])}</span></div>')
        return '<div class="ctx">' + "".join(out) + "</div>"


def _card(f: Mapping[str, Any], payload: Mapping[str, Any], cmds: Mapping[str, str], ctx: _Context) -> str:
    t0 = int(payload["t0"])
    d = f.get("direction")
    dir_word = "client line" if d == "client" else "controller line" if d == "controller" else "line"
    meta = []
    if f.get("connection") is not None:
        meta.append(f"<span>connection <b>#{e(f['connection'])}</b></span>")
    if f.get("line") is not None:
        meta.append(f"<span>{dir_word} <b>{e(f['line'])}</b></span>")
    t = f.get("t")
    if t is not None:
        meta.append(f'<span title="{abs_time(t0, t)}"><b>{fmt_rel(t)}</b></span>')
    for key, word in (("topic", "topic"), ("id", "id"), ("robot", "robot"), ("confidence", "confidence")):
        if f.get(key) not in (None, ""):
            meta.append(f"<span>{word} <b>{e(f[key])}</b></span>")
    n = int(f.get("count") or 1)
    if n > 1:
        meta.append(f"<span><b>×{n:,}</b> from {fmt_rel(f.get('first_t'))} to {fmt_rel(f.get('last_t'))}</span>")
    who = f.get("responsibility") or ""
    label = (payload["responsibilities"].get(who) or {}).get("label", who)
    if who:
        meta.append(f'<span class="who-tag who-{e(who)}" title="who must act on it">for {e(label)}</span>')
    row = int(f.get("row", -1))
    code = str(f.get("code", ""))
    repro = cmds["check"] + (cmds["cell_opt"] if code.startswith("RP4") else "") + f" --select {code}"
    parts = [
        f'<div class="finding" data-i="{f.get("_i", -1)}" data-row="{row}" data-sev="{e(f.get("severity", ""))}" data-code="{e(code)}" '
        f'data-conn="{e("" if f.get("connection") is None else f["connection"])}" data-robot="{e(f.get("robot") or "")}" '
        f'data-resp="{e(who)}">',
        f'<div class="f-msg">{e(f.get("message") or f.get("rule") or "")}</div>',
        f'<div class="f-meta">{"".join(meta)}</div>',
    ]
    if f.get("evidence"):
        parts.append(f'<pre class="evidence">{e(f["evidence"])}</pre>')
    if 0 <= row < len(ctx.L):
        parts.append(ctx.html(row))
    parts.append('<div class="f-actions"><span class="goto-slot"></span><span>Reproduce: </span>'
                 f'<code class="repro">{e(repro)}</code>'
                 + (f'<span class="note">at {abs_time(t0, t)}</span>' if t is not None else "") + "</div>")
    if t is not None:
        parts.append(f'<div class="f-fox">Foxglove: <code class="repro">{e(cmds["foxglove"])}</code> '
                     f'<span class="note">then open the file and go to</span> <b>{abs_time(t0, t)}</b> '
                     f'<span class="note">({fmt_rel(t)} from the start)</span></div>')
    parts.append("</div>")
    return "".join(parts)


def _findings(data: ReportData, payload: Mapping[str, Any], cmds: Mapping[str, str]) -> str:
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for i, f in enumerate(payload["findings"]):
        groups.setdefault(str(f.get("code")), []).append({**f, "_i": i})
    for code in payload.get("omitted") or {}:
        groups.setdefault(code, [])
    rules = payload["rules"]

    def sev_of(code: str) -> str:
        fs = groups[code]
        return str(fs[0].get("severity")) if fs else (rules.get(code) or {}).get("severity", "info")

    order = sorted(groups, key=lambda c: (_RANK.get(sev_of(c), 3), c))
    ctx = _Context(data, int(payload["t0"]))
    out = ['<section class="panel" id="findings"><h2>Findings <small>grouped by rule, errors first; '
           'each with its lines and the command that reproduces it</small></h2>',
           f'<p class="note where">Commands run in the folder that holds <code>{e(Path(data.capture_arg).name)}</code>.'
           + (f" The cell model is {e(data.cell['name'])} ({e(data.cell['digest'])})"
              + (": the capture carries it, no --cell needed." if data.cell["attached"]
                 else f"; put that file there as <code>{e(data.cell['ref'])}</code>.")
              if data.cell else "") + "</p>",
           '<div id="finding-groups">']
    if not order:
        out.append('<p class="empty">No findings: the checker found nothing wrong in this capture.</p>')
    for gi, code in enumerate(order):
        fs = groups[code]
        meta = rules.get(code) or {}
        sev = sev_of(code)
        n = sum(int(f.get("count") or 1) for f in fs) + int((payload.get("omitted") or {}).get(code, 0))
        who = meta.get("responsibility", "")
        who_label = (payload["responsibilities"].get(who) or {}).get("label", who)
        out.append(f'<details class="rule" id="rule-{e(code)}" data-code="{e(code)}"{" open" if gi < 6 else ""}>'
                   f'<summary><span class="sev {e(sev)}">{e(sev)}</span><span class="r-code">{e(code)}</span>'
                   f'<span class="r-sym">{e(meta.get("symbol") or (fs[0].get("rule") if fs else ""))}</span>'
                   + (f'<span class="who-tag who-{e(who)}">for {e(who_label)}</span>' if who else "")
                   + f'<span class="r-n">{plural(n, "finding")}</span>'
                   + (f'<span class="r-why">{e(meta["rationale"])}</span>' if meta.get("rationale") else "")
                   + '</summary><div class="flist">')
        out.extend(_card(f, payload, cmds, ctx) for f in fs)
        om = int((payload.get("omitted") or {}).get(code, 0))
        if om:
            out.append(f'<div class="summary-row">{om:,} more {e(code)} findings are not listed one by one in this '
                       f'report (the first {payload["max_per_rule"]:,} are). Run the reproduce command for all of them.</div>')
        out.append("</div></details>")
    out.append("</div></section>")
    return "".join(out)


# ------------------------------------------------------------------------------------------------ latency


def _latency(payload: Mapping[str, Any]) -> str:
    lat = payload.get("latency") or []
    out = ['<section class="panel" id="latency"><h2>Latency <small>request → Response and request → '
           'DelayedResponse, per topic, from the checker\'s own pairing</small></h2>']
    if not lat:
        out.append('<p class="empty">No request got a reply in this capture.</p></section>')
        return "".join(out)
    out.append('<table class="lat" id="latency-table"><thead><tr><th>topic</th><th>reply</th><th class="num">count</th>'
               '<th class="num">p50</th><th class="num">p95</th><th class="num">max</th><th class="num">failed</th>'
               '<th>slowest</th></tr></thead><tbody>')
    for r in lat:
        link = (f'<a class="row-link" href="#conversation" data-row="{r["row"]}">show</a>' if r["row"] >= 0 else "")
        out.append(f'<tr data-kind="{e(r["kind"])}"><td>{e(r["topic"])}</td><td>{e(r["kind"])}</td>'
                   f'<td class="num">{r["count"]:,}</td><td class="num">{fmt_ms(r["p50"])}</td>'
                   f'<td class="num">{fmt_ms(r["p95"])}</td><td class="num">{fmt_ms(r["max"])}</td>'
                   f'<td class="num">{r["failed"] or ""}</td><td>{link}</td></tr>')
    out.append("</tbody></table>")
    slow = payload.get("slowest") or []
    if slow:
        out.append('<h3>Slowest requests</h3><table class="lat" id="slowest"><thead><tr><th>reply</th><th>topic</th>'
                   '<th class="num">latency</th><th>where</th><th>sent at</th><th>code</th></tr></thead><tbody>')
        t0 = int(payload["t0"])
        for s in slow:
            where = f"connection #{s['connection']} client line {s['line']}"
            link = (f'<a class="row-link" href="#conversation" data-row="{s["row"]}">{e(where)}</a>'
                    if s["row"] >= 0 else e(where))
            out.append(f'<tr><td>{e(s["kind"])}</td><td>{e(s["topic"])}</td><td class="num">{fmt_ms(s["ms"])}</td>'
                       f'<td>{link}</td><td title="{abs_time(t0, 0)} + {fmt_rel(s["t"])}">{abs_time(t0, s["t"])}</td>'
                       f'<td>{"" if s["code"] in (None, 0) else e(s["code"])}</td></tr>')
        out.append("</tbody></table>")
    out.append('<p class="note">The same rows, one per reply: <code>rapidplan-analyzer export CAPTURE --table replies'
               "</code> (CSV or Parquet).</p></section>")
    return "".join(out)


# ------------------------------------------------------------------------------------------------ page


@dataclass(frozen=True, slots=True)
class Tab:
    """One panel: its tab, its `<section id=id>` and its script, templates/panel-<id>.js.

    `html` renders the script-free panel (the script adds to it); None: a placeholder saying `needs` needs
    scripts, which the script replaces. `shown`: whether this report has the panel (default: always)."""

    id: str
    title: str
    html: Callable[[ReportData, Mapping[str, Any], Mapping[str, str]], str] | None = None
    needs: str = ""
    shown: Callable[[ReportData], bool] | None = None

    @property
    def script(self) -> str:
        return f"panel-{self.id}.js"


TABS: tuple[Tab, ...] = (
    Tab("findings", "Findings", _findings),
    Tab("latency", "Latency", lambda data, payload, cmds: _latency(payload)),
    Tab("replay-diff", "Replay diff", needs="The replay diff", shown=lambda data: data.diff is not None),
    Tab("timeline", "Timeline", needs="The timeline (modes, connections, moves, findings over time)"),
    Tab("conversation", "Conversation", needs="The full conversation"),
    Tab("kinematics", "Kinematics", needs="The joint, clearance and collision charts"),
)


def tabs_of(data: ReportData) -> list[Tab]:
    """The tabs this report shows, in page order."""
    return [t for t in TABS if t.shown is None or t.shown(data)]


def _placeholder(tab: Tab) -> str:
    return (f'<section class="panel" id="{tab.id}"><h2>{e(tab.title)}</h2><p class="empty needs-js">{e(tab.needs)} '
            "needs scripts: open this file in a browser with JavaScript on.</p></section>")


def render_static(data: ReportData, payload: Mapping[str, Any]) -> str:
    """The script-free page body: header, tabs, their panels (placeholders for those the script draws)."""
    cmds = commands(data)
    by_id = {t.id: t for t in TABS}
    tabs = [by_id[i] for i in payload["tabs"]]
    nav = ('<nav class="tabs"><div class="wrap" id="tabs">' + "".join(f'<a href="#{t.id}">{e(t.title)}</a>' for t in tabs)
           + "</div></nav>")
    return "".join([
        _header(data, payload), nav, '<main class="wrap" id="main">',
        *(t.html(data, payload, cmds) if t.html is not None else _placeholder(t) for t in tabs),
        '<footer>Self-contained report: no network access, everything is embedded in this file. '
        f'<span>{e(payload["lines_note"])}</span></footer></main>',
    ])
