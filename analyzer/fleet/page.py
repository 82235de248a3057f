"""DIR/fleet.html: one self-contained page over the captures table and the findings dataset.

Sections: captures by verdict, the top rules across the fleet, rules by site and by day, the captures whose
verdict changed in the latest batch, and every capture that did not pass, each with the command that writes its
report. Plain HTML and CSS, no script, nothing fetched: it opens offline and from a mail attachment.
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow.parquet as pq

from analyzer.fleet.store import FAIL, PASS, UNREADABLE, Store, capture_id

_TOP = 15  # rules in the top list and as columns of the by-site / by-day tables
_ROWS = 500  # captures listed at most in one table (the Parquet files have them all)
_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:2em;color:#222;max-width:1400px}
h1{font-size:1.5em}h2{font-size:1.15em;margin-top:2em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.5em 0}td,th{padding:2px 8px;border-bottom:1px solid #eee;text-align:left;
vertical-align:top}th{background:#f5f5f5}td.n{text-align:right;font-variant-numeric:tabular-nums}
.pass{color:#176f2c}.fail{color:#b00020;font-weight:600}.unreadable{color:#8a5a00;font-weight:600}
.bar{display:inline-block;height:.8em;background:#8aa4c8}code{font-size:12px;background:#f5f5f5;padding:1px 4px;
word-break:break-all}.muted{color:#777}
"""


def _e(v: Any) -> str:
    return "" if v is None or (isinstance(v, float) and pd.isna(v)) else html.escape(str(v))


def _n(v: Any) -> str:
    return "" if v is None or pd.isna(v) else str(int(v))


def _verdict(v: str | None) -> str:
    return f'<span class="{_e(v)}">{_e(v)}</span>' if v else '<span class="muted">new</span>'


def _table(head: list[str], body: list[list[str]], numeric: set[int] | None = None) -> str:
    numeric = numeric or set()
    out = ["<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"]
    for row in body:
        out.append("<tr>" + "".join(f'<td class="n">{c}</td>' if i in numeric else f"<td>{c}</td>"
                                    for i, c in enumerate(row)) + "</tr>")
    out.append("</table>")
    return "".join(out)


def _capture_cell(r: Any) -> str:
    return f'<a href="#c-{capture_id(r["capture"])}">{_e(Path(str(r["capture"])).name)}</a>'


def _pivot(findings: pd.DataFrame, by: str, rules: list[str]) -> str:
    if findings.empty:
        return '<p class="muted">no findings</p>'
    p = findings[findings["code"].isin(rules)].pivot_table(index=by, columns="code", values="count",
                                                           aggfunc="sum", fill_value=0, observed=True)
    cols = [c for c in rules if c in p.columns]
    body = [[_e(idx)] + [str(int(p.loc[idx, c])) if int(p.loc[idx, c]) else "" for c in cols]
            for idx in sorted(p.index, key=str)]
    return _table([by] + [_e(c) for c in cols], body, set(range(1, len(cols) + 1)))


def render(captures: pd.DataFrame, findings: pd.DataFrame, batch_id: str) -> str:
    parts = [f"<!doctype html><html><head><meta charset=utf-8><title>rapidplan-analyzer fleet</title>"
             f"<style>{_CSS}</style></head><body>",
             f"<h1>Fleet: {len(captures)} captures</h1>",
             f'<p class="muted">latest batch {_e(batch_id)}; the tables behind this page: captures.parquet and '
             f"findings/ (docs/fleet.md)</p>"]
    # captures by verdict
    counts = captures["verdict"].value_counts() if not captures.empty else pd.Series(dtype=int)
    total = max(int(counts.sum()) if not counts.empty else 0, 1)
    rows = [[_verdict(v), str(int(counts.get(v, 0))), f'<span class="bar" style="width:{300 * int(counts.get(v, 0)) // total}px"></span>']
            for v in (PASS, FAIL, UNREADABLE)]
    parts += ["<h2>Captures by verdict</h2>", _table(["verdict", "captures", ""], rows, {1})]
    # top rules
    parts.append("<h2>Top rules across the fleet</h2>")
    top: list[str] = []
    if findings.empty:
        parts.append('<p class="muted">no findings</p>')
    else:
        g = findings.groupby(["code", "rule", "severity"], observed=True).agg(
            occurrences=("count", "sum"), captures=("capture", "nunique"), sites=("site", "nunique")).reset_index()
        g = g.sort_values(["occurrences", "captures"], ascending=False).head(_TOP)
        top = list(dict.fromkeys(g["code"]))  # one column per code (a rule can be capped at warning)
        parts.append(_table(["code", "rule", "severity", "occurrences", "captures", "sites"],
                            [[_e(r["code"]), _e(r["rule"]), _e(r["severity"]), _n(r["occurrences"]),
                              _n(r["captures"]), _n(r["sites"])] for r in g.to_dict("records")], {3, 4, 5}))
    parts += ["<h2>Rules by site</h2>", _pivot(findings, "site", top),
              "<h2>Rules by day</h2>", _pivot(findings, "day", top)]
    # verdict changes
    parts.append("<h2>Verdict changed in the latest batch</h2>")
    if captures.empty:
        changed = captures
    else:
        changed = captures[(captures["seen_in_batch"] == batch_id) & captures["previous_verdict"].notna()
                           & (captures["previous_verdict"] != captures["verdict"])]
    if changed.empty:
        parts.append('<p class="muted">none</p>')
    else:
        parts.append(_table(["capture", "site", "cell id", "before", "now", "report"],
                            [[_capture_cell(r), _e(r["site"]), _e(r["cell_id"]), _verdict(r["previous_verdict"]),
                              _verdict(r["verdict"]), f"<code>{_e(r['report_command'])}</code>"]
                             for _, r in changed.iterrows()]))
    # captures that need a look (and an anchor for every capture linked above)
    parts.append("<h2>Captures that did not pass</h2>")
    if captures.empty:
        bad = captures
    else:
        order = {UNREADABLE: 0, FAIL: 1, PASS: 2}
        bad = captures.assign(_o=captures["verdict"].map(order)).sort_values(["_o", "errors", "capture"],
                                                                            ascending=[True, False, True])
        bad = bad[(bad["verdict"] != PASS) | bad["capture"].isin(set(changed["capture"]))].head(_ROWS)
    if bad.empty:
        parts.append('<p class="muted">none</p>')
    else:
        body = []
        for _, r in bad.iterrows():
            cid = capture_id(r["capture"])
            problem = r["read_error"] if isinstance(r["read_error"], str) else ""
            body.append([f'<span id="c-{cid}">{_e(r["capture"])}</span>', _e(r["site"]), _e(r["cell_id"]),
                         _e(r["controller"]), _verdict(r["verdict"]),
                         *(str(int(r[k])) if pd.notna(r[k]) else "" for k in ("errors", "warnings", "lines")),
                         _e(problem), f"<code>{_e(r['report_command'])}</code>"])
        parts.append(_table(["capture", "site", "cell id", "controller", "verdict", "errors", "warnings", "lines",
                             "read error", "report"], body, {5, 6, 7}))
    parts.append("</body></html>\n")
    return "".join(parts)


def write_page(store: Store, batch_id: str) -> Path:
    captures = pq.read_table(store.captures_path).to_pandas() if store.captures_path.is_file() else pd.DataFrame(
        columns=["capture", "verdict"])
    findings = store.read_all_findings()
    text = render(captures, findings, batch_id)
    tmp = store.page_path.with_suffix(".html.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(store.page_path)
    return store.page_path
