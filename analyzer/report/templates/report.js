/* rapidplan-analyzer report. Everything from the capture is inserted as text nodes (textContent / createTextNode),
   never as markup, so a capture cannot inject elements or scripts into its own report. */
"use strict";
(function () {
  var D = JSON.parse(document.getElementById("rp-data").textContent);
  var SVGNS = "http://www.w3.org/2000/svg";
  var SEVS = ["error", "warning", "info"];
  var KIND = ["req", "resp", "fb", "done", ""];
  var KIND_LONG = ["request", "Response", "Feedback", "DelayedResponse", "unparsed line"];
  var MODE_COL = { CONFIG: "var(--m-config)", OPERATION: "var(--m-operation)", FAULT: "var(--m-fault)",
    CALIBRATION: "var(--m-calibration)", UNKNOWN: "var(--m-unknown)" };
  var L = null;            // lines table once decoded: {c, d, i, t, x, r, k, s}
  var children = null;     // request row -> reply rows (built on first use)
  var findingsByRow = null;
  var linesWaiters = [];

  // ------------------------------------------------------------------ helpers
  function h(tag, attrs) {
    var el = document.createElement(tag);
    if (attrs) for (var k in attrs) {
      var v = attrs[k];
      if (v === null || v === undefined || v === false) continue;
      if (k === "class") el.className = v;
      else if (k === "text") el.textContent = v;
      else if (k.slice(0, 2) === "on") el.addEventListener(k.slice(2), v);
      else el.setAttribute(k, v === true ? "" : String(v));
    }
    for (var i = 2; i < arguments.length; i++) add(el, arguments[i]);
    return el;
  }
  function add(el, c) {
    if (c === null || c === undefined || c === false) return;
    if (Array.isArray(c)) { c.forEach(function (x) { add(el, x); }); return; }
    el.appendChild(typeof c === "object" ? c : document.createTextNode(String(c)));
  }
  function s(tag, attrs) {
    var el = document.createElementNS(SVGNS, tag);
    if (attrs) for (var k in attrs) {
      if (k === "text") el.textContent = attrs[k];
      else if (k.slice(0, 2) === "on") el.addEventListener(k.slice(2), attrs[k]);
      else el.setAttribute(k, String(attrs[k]));
    }
    for (var i = 2; i < arguments.length; i++) if (arguments[i]) el.appendChild(arguments[i]);
    return el;
  }
  function title(text) { var t = document.createElementNS(SVGNS, "title"); t.textContent = text; return t; }
  function fmtRel(ns) {
    if (ns === null || ns === undefined) return "—";
    var sec = ns / 1e9;
    if (Math.abs(sec) < 60) return "+" + sec.toFixed(3) + " s";
    var m = Math.floor(sec / 60), r = sec - m * 60;
    if (m < 60) return "+" + m + ":" + (r < 10 ? "0" : "") + r.toFixed(3);
    var hh = Math.floor(m / 60); m = m % 60;
    return "+" + hh + ":" + (m < 10 ? "0" : "") + m + ":" + (r < 10 ? "0" : "") + r.toFixed(3);
  }
  function fmtDur(ns) {
    var sec = ns / 1e9;
    if (sec < 1) return (ns / 1e6).toFixed(1) + " ms";
    if (sec < 120) return sec.toFixed(2) + " s";
    var m = Math.floor(sec / 60);
    if (m < 120) return m + " min " + Math.round(sec - m * 60) + " s";
    return Math.floor(m / 60) + " h " + (m % 60) + " min";
  }
  function absTime(rel) {
    // t0 is a decimal string of ns since the epoch: split it so no precision is lost
    var sub = Number(D.t0.slice(-6)) + rel, ms = Number(D.t0.slice(0, -6) || "0") + Math.floor(sub / 1e6);
    var us = Math.floor((((sub % 1e6) + 1e6) % 1e6) / 1e3);
    return new Date(ms).toISOString().replace("Z", "") + String(us).padStart(3, "0") + "Z";
  }
  function plural(n, w) { return n + " " + w + (n === 1 ? "" : "s"); }
  function shellQuote(x) { return /^[\w@%+=:,./-]+$/.test(x) ? x : "'" + x.replace(/'/g, "'\\''") + "'"; }
  function nf(n) { return Number(n).toLocaleString("en-US"); }
  function whenLines(fn) { if (L) fn(); else linesWaiters.push(fn); }

  // ------------------------------------------------------------------ lines
  function decodeLines() {
    if (D.lines) { setLines(D.lines); return Promise.resolve(); }
    var b64 = document.getElementById("rp-lines").textContent.trim();
    if (!b64) { setLines({ c: [], d: [], i: [], t: [], x: [], r: [], k: [], s: [] }); return Promise.resolve(); }
    if (typeof DecompressionStream === "undefined") {
      return Promise.reject(new Error("this browser cannot unpack the embedded lines (needs DecompressionStream: " +
        "Chrome 80+, Firefox 113+, Safari 16.4+); findings and their evidence are still shown"));
    }
    var bin = atob(b64), n = bin.length, bytes = new Uint8Array(n);
    for (var i = 0; i < n; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
    return new Response(stream).text().then(function (txt) { setLines(JSON.parse(txt)); });
  }
  function setLines(l) {
    var t = l.t, acc = 0;
    if (l.delta) { for (var i = 0; i < t.length; i++) { acc += t[i]; t[i] = acc; } }
    L = l;
    findingsByRow = new Map();
    D.findings.forEach(function (f) {
      if (f.row >= 0) { var a = findingsByRow.get(f.row); if (!a) findingsByRow.set(f.row, a = []); a.push(f); }
    });
    var w = linesWaiters; linesWaiters = [];
    w.forEach(function (fn) { fn(); });
  }
  function childrenOf(row) {
    if (!children) {
      children = new Map();
      for (var r = 0; r < L.r.length; r++) {
        var q = L.r[r];
        if (q >= 0) { var a = children.get(q); if (!a) children.set(q, a = []); a.push(r); }
      }
    }
    return children.get(row) || [];
  }
  function family(row) {
    var req = L.k[row] === 0 ? row : L.r[row];
    if (req < 0) return [row];
    return [req].concat(childrenOf(req));
  }

  // ------------------------------------------------------------------ verdict
  function counts() {
    var c = { error: 0, warning: 0, info: 0 };
    D.findings.forEach(function (f) { c[f.severity] = (c[f.severity] || 0) + (f.count || 1); });
    Object.keys(D.omitted || {}).forEach(function (code) {
      var sev = (D.rules[code] || {}).severity || "info"; c[sev] += D.omitted[code];
    });
    return c;
  }
  function verdict() {
    var c = counts();
    var state = !D.checked ? "unchecked" : c.error > 0 ? "fail" : "pass";
    var label = state === "fail" ? "FAIL" : state === "pass" ? "PASS" : "NOT CHECKED";
    var sub = state === "fail" ? plural(c.error, "error") + " found: the session broke rules the controller enforces."
      : state === "pass" ? (c.warning ? "No errors; " + plural(c.warning, "warning") + " worth a look." : "No errors and no warnings.")
      : "Findings were not computed for this report (" + (D.checker_note || "checker not available") + ").";
    var cs = h("div", { class: "v-counts", id: "counts" }, SEVS.map(function (sv) {
      return h("span", { class: "count " + sv + (c[sv] ? "" : " zero"), "data-sev": sv }, nf(c[sv]) + " " + sv + (c[sv] === 1 ? "" : "s"));
    }));
    var robots = D.robots.length ? D.robots.join(", ") : "—";
    var clients = uniq(D.connections.map(function (x) { return x.client; }));
    var uplinks = uniq(D.connections.map(function (x) { return x.upstream; }).concat(D.meta.upstream ? [D.meta.upstream] : []));
    var facts = [
      ["Duration", fmtDur(D.duration_ns)],
      ["Started (UTC)", D.t0 !== "0" ? absTime(0) : "—"],
      ["Lines", nf(D.nlines)],
      ["Connections", String(D.connections.length)],
      ["Robots", robots],
      ["Controller", uplinks.join(", ") || "—"],
      ["Client(s)", clients.slice(0, 4).join(", ") + (clients.length > 4 ? " … (+" + (clients.length - 4) + ")" : "") || "—"],
      ["Proxy listened on", D.meta.listen || "—"],
      ["API version", D.meta.api_version || D.api_version],
      ["Recorded with", "rapidplan-analyzer " + (D.meta.tool_version || "?") + " (format " + (D.meta.format_version || "?") + ")"],
      ["Report by", "rapidplan-analyzer " + D.tool_version + " at " + D.generated],
    ];
    var probs = (D.problems || []).concat((D.gaps || []).map(function (g) {
      return "recorder lost " + plural(g.lines_lost, "line") + " on connection #" + g.connection +
        (g.direction ? " (" + g.direction + ")" : "") + " at " + fmtRel(g.t) + ": " + g.reason;
    }));
    return h("header", { class: "verdict", id: "verdict" }, h("div", { class: "wrap" },
      h("div", { class: "v-top" }, h("span", { class: "v-badge " + state, id: "verdict-badge" }, label), h("h1", { text: D.capture }), cs),
      h("p", { class: "v-sub" }, sub),
      h("dl", { class: "facts" }, facts.map(function (f) { return h("div", null, h("dt", { text: f[0] }), h("dd", { text: f[1] })); })),
      probs.length ? h("ul", { class: "problems" }, probs.map(function (p) { return h("li", { text: p }); })) : null));
  }
  function uniq(a) { var seen = {}, out = []; a.forEach(function (x) { if (x && !seen[x]) { seen[x] = 1; out.push(x); } }); return out; }

  // ------------------------------------------------------------------ findings
  var F = { sev: "all", rule: "", conn: "", robot: "" };
  var findingsBox, findingsShown;
  function findingsPanel() {
    var c = counts();
    var seg = h("div", { class: "seg", role: "group", "aria-label": "severity", id: "sev-filter" },
      ["all"].concat(SEVS).map(function (sv) {
        var n = sv === "all" ? c.error + c.warning + c.info : c[sv];
        return h("button", { "data-sev": sv, "aria-pressed": sv === F.sev ? "true" : "false", onclick: function () {
          F.sev = sv; seg.querySelectorAll("button").forEach(function (b) { b.setAttribute("aria-pressed", b.getAttribute("data-sev") === sv ? "true" : "false"); });
          drawFindings();
        } }, (sv === "all" ? "All" : sv[0].toUpperCase() + sv.slice(1) + "s") + " (" + nf(n) + ")");
      }));
    var codes = uniq(D.findings.map(function (f) { return f.code; }).concat(Object.keys(D.omitted || {}))).sort();
    var conns = uniq(D.findings.map(function (f) { return f.connection == null ? "" : String(f.connection); })).sort(function (a, b) { return a - b; });
    var robots = uniq(D.findings.map(function (f) { return f.robot || ""; })).sort();
    function sel(id, label, opts, key, fmt) {
      var el = h("select", { id: id, onchange: function () { F[key] = el.value; drawFindings(); } },
        h("option", { value: "" }, "all"), opts.map(function (o) { return h("option", { value: o }, fmt ? fmt(o) : o); }));
      return h("label", null, label, el);
    }
    findingsBox = h("div", { id: "finding-groups" });
    var shown = findingsShown = h("span", { class: "shown", id: "findings-shown" });
    var body = !D.checked && !D.findings.length
      ? h("p", { class: "empty" }, "No findings in this report: " + (D.checker_note || "the checker did not run") + ". Run ",
        h("code", { text: "rapidplan-analyzer check " + shellQuote(D.capture_arg) }), " for the verdict.")
      : [h("div", { class: "filters" }, seg,
          sel("rule-filter", "Rule", codes, "rule", function (x) { return x + " " + ((D.rules[x] || {}).symbol || ""); }),
          sel("conn-filter", "Connection", conns, "conn", function (x) { return "#" + x; }),
          sel("robot-filter", "Robot", robots, "robot"), shown),
        findingsBox];
    var sec = h("section", { class: "panel", id: "findings" }, h("h2", null, "Findings", h("small", { text: "grouped by rule; each links to its line in the conversation" })), body);
    drawFindings();
    return sec;
  }
  function matches(f) {
    return (F.sev === "all" || f.severity === F.sev) && (!F.rule || f.code === F.rule) &&
      (!F.conn || String(f.connection) === F.conn) && (!F.robot || (f.robot || "") === F.robot);
  }
  function drawFindings() {
    if (!findingsBox) return;
    findingsBox.textContent = "";
    var groups = new Map(), total = 0;
    D.findings.forEach(function (f) {
      if (!matches(f)) return;
      var g = groups.get(f.code); if (!g) groups.set(f.code, g = []); g.push(f); total += f.count || 1;
    });
    if (!F.conn && !F.robot) Object.keys(D.omitted || {}).forEach(function (code) {
      var sev = (D.rules[code] || {}).severity;
      if ((F.sev === "all" || sev === F.sev) && (!F.rule || F.rule === code) && !groups.has(code)) groups.set(code, []);
    });
    var rank = { error: 0, warning: 1, info: 2 };
    var order = Array.from(groups.keys()).sort(function (a, b) {
      var ga = groups.get(a), gb = groups.get(b);
      var sa = ga.length ? ga[0].severity : (D.rules[a] || {}).severity, sb = gb.length ? gb[0].severity : (D.rules[b] || {}).severity;
      return (rank[sa] - rank[sb]) || (a < b ? -1 : 1);
    });
    if (findingsShown) findingsShown.textContent = nf(total) + " shown";
    if (!order.length) {
      findingsBox.appendChild(h("p", { class: "empty" }, D.findings.length || Object.keys(D.omitted || {}).length
        ? "No finding matches these filters." : "No findings: the checker found nothing wrong in this capture."));
      return;
    }
    order.forEach(function (code, gi) { findingsBox.appendChild(ruleGroup(code, groups.get(code), gi < 6)); });
  }
  function ruleGroup(code, fs, open) {
    var meta = D.rules[code] || {};
    var sev = fs.length ? fs[0].severity : meta.severity || "info";
    var n = fs.reduce(function (a, f) { return a + (f.count || 1); }, 0) + (!F.conn && !F.robot ? (D.omitted || {})[code] || 0 : 0);
    var list = h("div", { class: "flist" });
    var det = h("details", { class: "rule", "data-code": code, open: open },
      h("summary", null, h("span", { class: "sev " + sev, text: sev }), h("span", { class: "r-code", text: code }),
        h("span", { class: "r-sym", text: meta.symbol || (fs[0] && fs[0].rule) || "" }),
        h("span", { class: "r-n", text: plural(n, "finding") }),
        meta.rationale ? h("span", { class: "r-why", text: meta.rationale }) : null),
      list);
    var page = 0, PAGE = 20;
    function more() {
      var start = page * PAGE, end = Math.min(fs.length, start + PAGE);
      var old = list.querySelector(".more"); if (old) old.remove();
      for (var i = start; i < end; i++) list.appendChild(findingCard(fs[i]));
      page++;
      if (end < fs.length) list.appendChild(h("button", { class: "btn more", onclick: more }, "Show " + Math.min(PAGE, fs.length - end) + " more (" + nf(fs.length - end) + " left)"));
    }
    more();
    var om = (D.omitted || {})[code];
    if (om && !F.conn && !F.robot) list.appendChild(h("div", { class: "summary-row" }, nf(om) + " more " + code +
      " findings are not listed one by one in this report (the first " + nf(D.max_per_rule) + " are). Run the reproduce command for all of them."));
    return det;
  }
  function findingCard(f) {
    var dirWord = f.direction === "client" ? "client line" : f.direction === "controller" ? "controller line" : "line";
    var meta = [];
    if (f.connection != null) meta.push(h("span", null, "connection ", h("b", { text: "#" + f.connection })));
    if (f.line != null) meta.push(h("span", null, dirWord + " ", h("b", { text: String(f.line) })));
    if (f.t != null) meta.push(h("span", { title: absTime(f.t) }, h("b", { text: fmtRel(f.t) })));
    if (f.topic) meta.push(h("span", null, "topic ", h("b", { text: String(f.topic) })));
    if (f.id != null && f.id !== "") meta.push(h("span", null, "id ", h("b", { text: String(f.id) })));
    if (f.robot) meta.push(h("span", null, "robot ", h("b", { text: String(f.robot) })));
    if (f.confidence) meta.push(h("span", null, "confidence ", h("b", { text: String(f.confidence) })));
    if (f.count > 1) meta.push(h("span", null, h("b", { text: "×" + nf(f.count) }), " from " + fmtRel(f.first_t) + " to " + fmtRel(f.last_t)));
    var ctx = h("div", { class: "ctx" });
    var card = h("div", { class: "finding", "data-row": f.row, "data-sev": f.severity, "data-code": f.code },
      h("div", { class: "f-msg", text: f.message || f.rule }),
      h("div", { class: "f-meta" }, meta),
      f.evidence ? h("pre", { class: "evidence", text: f.evidence }) : null,
      f.row >= 0 ? ctx : null,
      h("div", { class: "f-actions" },
        f.row >= 0 ? h("button", { class: "btn goto", onclick: function () { jumpTo(f.row); } }, "Show in conversation →") : null,
        h("span", null, "Reproduce: "),
        h("code", { class: "repro", text: "rapidplan-analyzer check " + shellQuote(D.capture_arg) +
          (f.code.startsWith("RP4") && D.cell_arg ? " --cell " + shellQuote(D.cell_arg) : "") + " --select " + f.code }),
        f.t != null ? h("span", { class: "note", text: "at " + absTime(f.t) }) : null));
    if (f.row >= 0) whenLines(function () { fillContext(ctx, f.row); });
    return card;
  }
  function fillContext(box, row) {
    var conn = L.c[row], fam = family(row), rows = {}, list = [];
    fam.slice(0, 6).forEach(function (r) { rows[r] = "rel"; });
    // two lines of the same connection before and after, in capture order
    var before = 0, after = 0;
    for (var r = row - 1; r >= 0 && before < 2 && row - r < 5000; r--) if (L.c[r] === conn) { rows[r] = rows[r] || ""; before++; }
    for (r = row + 1; r < L.c.length && after < 2 && r - row < 5000; r++) if (L.c[r] === conn) { rows[r] = rows[r] || ""; after++; }
    rows[row] = "hit";
    Object.keys(rows).map(Number).sort(function (a, b) { return a - b; }).forEach(function (r, i, arr) {
      if (i > 0 && r - arr[i - 1] > 1 && !sameConnBetween(arr[i - 1], r, conn)) list.push(h("div", { class: "cl" }, h("span", { class: "t", text: "⋯" }), h("span"), h("span")));
      var cls = L.d[r] === 0 ? "dir-c" : "dir-s";
      list.push(h("div", { class: "cl " + rows[r], title: L.x[r] }, h("span", { class: "t", text: fmtRel(L.t[r]) }),
        h("span", { class: cls, text: L.d[r] === 0 ? "→" : "←" }), h("span", { class: cls, text: L.x[r] })));
    });
    box.textContent = "";
    add(box, list);
  }
  function sameConnBetween(a, b, conn) { for (var r = a + 1; r < b; r++) if (L.c[r] === conn) return false; return true; }

  // ------------------------------------------------------------------ replay diff
  // D.diff: DiffResult.to_json() of OLD -> this capture (docs/replay.md), each difference with old_line (OLD
  // capture, text only), new_connection / new_line and row (this capture's request row, -1: no link).
  var DF = { kind: "", box: null, shown: null };
  function diffPanel() {
    var Dd = D.diff, sm = Dd.summary || {}, n = sm.differences || 0;
    var same = n === 0;
    var head = h("div", { class: "v-top" },
      h("span", { class: "v-badge " + (same ? "pass" : "fail"), id: "diff-verdict" }, same ? "SAME" : "DIFFERENT"),
      h("span", { class: "df-files" }, h("span", { class: "note", text: "old " }), h("code", { text: String(Dd.old) }),
        h("span", { class: "note", text: " → new " }), h("code", { text: String(Dd.new) }), h("span", { class: "note", text: " (this report)" })));
    var sub = same
      ? "No differences: every one of the " + plural(sm.requests || 0, "request") + " compared on " + plural(sm.connections || 0, "connection") +
        " got the same answers as in the old capture (within tolerance)."
      : plural(n, "difference") + " in " + plural(sm.differing_requests || 0, "request") + " of " + nf(sm.requests || 0) +
        " compared on " + plural(sm.connections || 0, "connection") + ".";
    var body = [head, h("p", { class: "v-sub", id: "diff-summary", text: sub })];
    if ((Dd.notes || []).length) body.push(h("ul", { class: "problems" }, Dd.notes.map(function (x) { return h("li", { text: String(x) }); })));
    var conns = (Dd.connections || []).map(function (c) {
      return (c.old == null ? "—" : "#" + c.old) + " → " + (c.new == null ? "—" : "#" + c.new);
    });
    if (conns.length) body.push(h("p", { class: "note" }, "Connections (old → new): ", conns.join(", ")));
    if (!same) {
      var kinds = Object.keys(sm.by_kind || {}).sort();
      body.push(h("div", { class: "df-kinds", id: "diff-by-kind" }, h("span", { class: "note", text: "By kind: " }),
        kinds.map(function (k) { return h("span", { class: "chip bad", "data-kind": k, text: k + " " + nf(sm.by_kind[k]) }); })));
      var topics = Object.keys(Dd.by_topic || {}).filter(function (t) { return Dd.by_topic[t].differing; });
      body.push(h("table", { class: "df-topics", id: "diff-by-topic" },
        h("thead", null, h("tr", null, ["topic", "requests", "differing", "kinds"].map(function (x) { return h("th", { text: x }); }))),
        h("tbody", null, topics.map(function (t) {
          var v = Dd.by_topic[t], ks = Object.keys(v.kinds || {}).sort().map(function (k) { return k + " " + v.kinds[k]; }).join(", ");
          return h("tr", null, h("td", { text: t }), h("td", { text: nf(v.requests) }), h("td", { text: nf(v.differing) }), h("td", { text: ks }));
        }))));
      var sel = h("select", { id: "diff-kind", onchange: function () { DF.kind = sel.value; drawDiffs(); } },
        h("option", { value: "" }, "all"), uniq((Dd.differences || []).map(function (d) { return String(d.kind); })).sort().map(function (k) { return h("option", { value: k }, k); }));
      DF.shown = h("span", { class: "shown", id: "diff-shown" });
      DF.box = h("div", { class: "df-list", id: "diff-list" });
      body.push(h("div", { class: "filters" }, h("label", null, "Kind ", sel), DF.shown), DF.box);
      drawDiffs();
    }
    return h("section", { class: "panel", id: "replay-diff" },
      h("h2", null, "Replay diff", h("small", { text: "what the controller answered differently, request by request; links go to this capture's conversation" })),
      body);
  }
  function drawDiffs() {
    var all = (D.diff.differences || []).filter(function (d) { return !DF.kind || d.kind === DF.kind; });
    DF.box.textContent = "";
    DF.shown.textContent = nf(all.length) + " shown";
    var page = 0, PAGE = 50;
    function more() {
      var old = DF.box.querySelector(".more"); if (old) old.remove();
      var end = Math.min(all.length, (page + 1) * PAGE);
      for (var i = page * PAGE; i < end; i++) DF.box.appendChild(diffCard(all[i]));
      page++;
      if (end < all.length) DF.box.appendChild(h("button", { class: "btn more", onclick: more }, "Show " + Math.min(PAGE, all.length - end) + " more (" + nf(all.length - end) + " left)"));
    }
    more();
  }
  function diffCard(d) {
    var meta = [];
    var oc = d.connection, nc = d.new_connection;
    meta.push(h("span", null, "old ", h("b", { text: (oc == null ? "—" : "#" + oc) + (d.old_line != null ? " line " + d.old_line : "") })));
    meta.push(h("span", null, "new ", h("b", { text: (nc == null ? "—" : "#" + nc) + (d.new_line != null ? " line " + d.new_line : " (no line)") })));
    if (d.topic) meta.push(h("span", null, "topic ", h("b", { text: String(d.topic) })));
    if (d.id != null && d.id !== "") meta.push(h("span", null, "id ", h("b", { text: String(d.id) })));
    if (d.reply) meta.push(h("span", null, "reply ", h("b", { text: String(d.reply) })));
    if (d.key) meta.push(h("span", null, "key ", h("b", { text: String(d.key) })));
    var what = (d.old != null || d.new != null) ? h("div", { class: "df-what" },
      h("code", { class: "df-old", text: d.old == null ? "—" : String(d.old) }), h("span", { class: "note", text: " → " }),
      h("code", { class: "df-new", text: d.new == null ? "—" : String(d.new) })) : null;
    return h("div", { class: "df-item", "data-kind": d.kind, "data-row": d.row },
      h("div", { class: "f-msg" }, h("span", { class: "chip bad", text: String(d.kind) }), String(d.message || "")),
      h("div", { class: "f-meta" }, meta), what,
      h("div", { class: "f-actions" }, d.row >= 0
        ? h("button", { class: "btn goto", onclick: function () { jumpTo(d.row); } }, "Show in conversation →")
        : h("span", { class: "note", text: "no line of this capture to show" })));
  }

  // ------------------------------------------------------------------ timeline
  var T = { v0: 0, v1: 1, svg: null, box: null };
  function timelinePanel() {
    T.box = h("div", { class: "tl-box", id: "timeline-box" });
    var bar = h("div", { class: "tl-bar" },
      h("button", { class: "btn", onclick: function () { zoom(0.5, 0.5); } }, "Zoom in"),
      h("button", { class: "btn", onclick: function () { zoom(2, 0.5); } }, "Zoom out"),
      h("button", { class: "btn", onclick: function () { T.v0 = 0; T.v1 = Math.max(1, D.duration_ns); drawTimeline(); } }, "Whole capture"),
      h("span", { class: "hint", text: "wheel: zoom at the pointer · drag: pan · click a bar or marker: show its line" }));
    var legend = h("div", { class: "tl-legend" },
      ["CONFIG", "OPERATION", "FAULT", "UNKNOWN"].map(function (m) { return h("span", null, h("i", { style: "background:" + MODE_COL[m] }), m === "UNKNOWN" ? "mode not yet known" : m); }),
      h("span", null, h("i", { style: "background:#7d9cbd" }), "move (Response → DelayedResponse)"),
      h("span", null, h("i", { style: "background:#c2655d" }), "move failed / never finished"),
      h("span", null, h("i", { style: "background:var(--err)" }), "finding"));
    T.v0 = 0; T.v1 = Math.max(1, D.duration_ns);
    var sec = h("section", { class: "panel", id: "timeline" }, h("h2", null, "Timeline", h("small", { text: "modes, connections, moves per robot and findings over the capture" })), bar, T.box, legend);
    setTimeout(drawTimeline, 0);
    window.addEventListener("resize", function () { drawTimeline(); });
    return sec;
  }
  function zoom(f, at) {
    var span = T.v1 - T.v0, c = T.v0 + span * at, ns = Math.max(1e5, Math.min(Math.max(1, D.duration_ns) * 1.2, span * f));
    T.v0 = c - ns * at; T.v1 = T.v0 + ns; clampView(); drawTimeline();
  }
  function clampView() {
    var span = T.v1 - T.v0, full = Math.max(1, D.duration_ns);
    if (span >= full) { T.v0 = (full - span) / 2; T.v1 = T.v0 + span; return; }
    if (T.v0 < 0) { T.v0 = 0; T.v1 = span; }
    if (T.v1 > full) { T.v1 = full; T.v0 = full - span; }
  }
  function drawTimeline() {
    var box = T.box; if (!box || !box.isConnected) return;
    var W = Math.max(600, box.clientWidth || 1000), LBL = 118, PAD = 12, x0 = LBL, x1 = W - PAD;
    var robots = D.robots.length ? D.robots : [];
    var conns = D.connections.slice(0, 12);
    var y = 0, lanes = [];
    function lane(name, hgt) { var l = { name: name, y: y, h: hgt }; lanes.push(l); y += hgt + 4; return l; }
    y = 24;
    var lm = lane("mode", 18);
    var lc = conns.map(function (c) { return lane("conn #" + c.id, 10); });
    var lr = robots.map(function (r) { return lane(r, 20); });
    var lf = lane("findings", 18);
    var H = y + 6;
    var span = T.v1 - T.v0, k = (x1 - x0) / span;
    function X(t) { return x0 + (t - T.v0) * k; }
    function vis(a, b) { return b >= T.v0 && a <= T.v1; }
    var svg = s("svg", { width: W, height: H, viewBox: "0 0 " + W + " " + H, id: "timeline-svg", role: "img", "aria-label": "timeline" });
    var clip = s("clipPath", { id: "tlclip" }, s("rect", { x: x0, y: 0, width: x1 - x0, height: H }));
    svg.appendChild(s("defs", null, clip));
    // axis
    var step = niceStep(span / Math.max(2, (x1 - x0) / 110));
    var ax = s("g", { "font-size": 10.5, fill: "#8a919a" });
    for (var t = Math.ceil(T.v0 / step) * step; t <= T.v1; t += step) {
      ax.appendChild(s("line", { x1: X(t), x2: X(t), y1: 16, y2: H - 4, stroke: "#ecece8" }));
      ax.appendChild(s("text", { x: X(t) + 3, y: 12, text: fmtRel(t) }));
    }
    svg.appendChild(ax);
    var labels = s("g", { "font-size": 11.5, fill: "#5f6670" });
    lanes.forEach(function (l) { labels.appendChild(s("text", { x: 8, y: l.y + l.h / 2 + 4, text: l.name.length > 16 ? l.name.slice(0, 15) + "…" : l.name })); });
    svg.appendChild(labels);
    var g = s("g", { "clip-path": "url(#tlclip)" });
    svg.appendChild(g);
    D.modes.forEach(function (m) {
      if (!vis(m[0], m[1])) return;
      var a = Math.max(x0 - 2, X(m[0])), b = Math.min(x1 + 2, X(m[1]));
      g.appendChild(s("rect", { x: a, y: lm.y, width: Math.max(1, b - a), height: lm.h, fill: MODE_COL[m[2]] || MODE_COL.UNKNOWN },
        title(m[2] + " " + fmtRel(m[0]) + " – " + fmtRel(m[1]))));
      if (b - a > 60) g.appendChild(s("text", { x: a + 5, y: lm.y + 13, "font-size": 10.5, fill: "#4a5058", text: m[2] }));
    });
    conns.forEach(function (c, i) {
      var l = lc[i], a = c.opened == null ? 0 : c.opened, b = c.closed == null ? D.duration_ns : c.closed;
      if (!vis(a, b)) return;
      var xa = Math.max(x0 - 2, X(a)), xb = Math.min(x1 + 2, X(b));
      g.appendChild(s("rect", { x: xa, y: l.y + 2, width: Math.max(1, xb - xa), height: l.h - 4, rx: 3, fill: "#c9d3de" },
        title("connection #" + c.id + " " + c.client + " → " + c.upstream + (c.closed_by ? ", closed by " + c.closed_by : "") + (c.reason ? " (" + c.reason + ")" : ""))));
    });
    // moves: cull to view, aggregate per pixel column when dense
    var laneOf = {}; robots.forEach(function (r, i) { laneOf[r] = lr[i]; });
    var dense = {};
    D.moves.forEach(function (m) {
      var end = m[5] == null ? D.duration_ns : m[5];
      if (!vis(m[4], end)) return;
      var l = laneOf[m[0]]; if (!l) return;
      var xa = X(m[4]), xb = X(end), bad = m[5] == null || (m[6] != null && m[6] !== 0);
      if (xb - xa < 1.5) {
        var key = m[0] + ":" + Math.round(xa); if (dense[key] && !bad) return; dense[key] = 1;
      }
      var r = s("rect", { x: xa, y: l.y + 2, width: Math.max(1.5, xb - xa), height: l.h - 4, rx: 2,
        fill: bad ? "#c2655d" : "#7d9cbd", class: "tl-move", "data-row": m[7] });
      r.appendChild(title(m[2] + " seq " + (m[1] == null ? "—" : m[1]) + " on " + m[0] + " (conn #" + m[3] + ")\n" + fmtRel(m[4]) + " → " +
        (m[5] == null ? "never finished" : fmtRel(m[5]) + " (" + fmtDur(m[5] - m[4]) + ")") + (m[6] ? "\ncode " + m[6] : "")));
      if (m[7] >= 0) r.addEventListener("click", function (ev) { if (!T.moved) jumpTo(m[7]); });
      g.appendChild(r);
    });
    var used = {}, colour = { error: "#a8322a", warning: "#b98a1c", info: "#2f5d8a" };
    var marks = [];
    D.findings.forEach(function (f) {
      if (f.t != null) marks.push([f.t, f]);
      if (f.count > 1 && f.last_t != null && f.last_t !== f.t) marks.push([f.last_t, f]);  // a group: its last one too
    });
    marks.sort(function (a, b) { return (a[1].severity === "error") - (b[1].severity === "error"); }).forEach(function (mk) {
      var f = mk[1], ft = mk[0];
      if (ft < T.v0 || ft > T.v1) return;
      var x = X(ft), key = Math.round(x / 2);
      if (used[key] === "error" || (used[key] && f.severity !== "error")) return;
      used[key] = f.severity;
      var p = s("path", { d: "M" + x + " " + (lf.y + 2) + " l5 7 l-5 7 l-5 -7 z", fill: colour[f.severity] || "#888", class: "tl-finding" },
        title(f.code + " " + (f.rule || "") + " at " + fmtRel(ft) + (f.count > 1 ? " (one of " + f.count + ")" : "") + "\n" + (f.message || "")));
      if (f.row >= 0) p.addEventListener("click", function () { if (!T.moved) jumpTo(f.row); });
      g.appendChild(p);
    });
    box.textContent = "";
    box.appendChild(svg);
    T.svg = svg;
    bindPan(svg, x0, x1);
  }
  function niceStep(raw) {
    var p = Math.pow(10, Math.floor(Math.log10(Math.max(raw, 1))));
    var r = raw / p;
    return p * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
  }
  function bindPan(svg, x0, x1) {
    svg.addEventListener("wheel", function (ev) {
      ev.preventDefault();
      var rect = svg.getBoundingClientRect(), at = Math.min(1, Math.max(0, (ev.clientX - rect.left - x0) / (x1 - x0)));
      zoom(ev.deltaY > 0 ? 1.25 : 0.8, at);
    }, { passive: false });
    svg.addEventListener("mousedown", function (ev) {
      var sx = ev.clientX, v0 = T.v0, v1 = T.v1, k = (v1 - v0) / (x1 - x0);
      T.moved = false; svg.classList.add("drag");
      function mv(e) { var dx = e.clientX - sx; if (Math.abs(dx) > 3) T.moved = true; T.v0 = v0 - dx * k; T.v1 = v1 - dx * k; clampView(); requestDraw(); }
      function up() { window.removeEventListener("mousemove", mv); window.removeEventListener("mouseup", up); if (T.svg) T.svg.classList.remove("drag"); setTimeout(function () { T.moved = false; }, 0); }
      window.addEventListener("mousemove", mv); window.addEventListener("mouseup", up);
    });
  }
  var drawPending = false;
  function requestDraw() { if (drawPending) return; drawPending = true; requestAnimationFrame(function () { drawPending = false; drawTimeline(); }); }

  // ------------------------------------------------------------------ conversation
  var C = { rows: null, conn: "", q: "", view: null, spacer: null, sel: -1, detail: null, status: null };
  var ROW = 22;
  function conversationPanel() {
    var connSel = h("select", { id: "conv-conn", onchange: function () { C.conn = connSel.value; refilter(); } },
      h("option", { value: "" }, "all connections"),
      D.connections.map(function (c) { return h("option", { value: String(c.id) }, "#" + c.id + "  " + c.client); }));
    var q = h("input", { type: "search", id: "conv-search", placeholder: "filter lines containing…", oninput: debounce(function () { C.q = q.value; refilter(); }, 200) });
    C.status = h("span", { class: "shown", id: "conv-status", text: "unpacking lines…" });
    C.view = h("div", { class: "cv-view", id: "conv-view" });
    C.spacer = h("div", { class: "cv-spacer" });
    C.view.appendChild(C.spacer);
    C.view.addEventListener("scroll", function () { requestRows(); });
    C.detail = h("div", { class: "cv-detail", id: "conv-detail", hidden: true });
    C.connSel = connSel;
    return h("section", { class: "panel", id: "conversation" },
      h("h2", null, "Conversation", h("small", { text: "client requests on the left, controller replies on the right, in capture order" })),
      h("div", { class: "cv-bar" }, h("label", null, "Connection ", connSel), h("label", null, "Search ", q), C.status),
      h("div", { class: "cv-head" }, h("span", { text: "time" }), h("span", { text: "conn" }), h("span", { text: "#" }), h("span", { text: "client → controller" }), h("span", { text: "#" }), h("span", { text: "controller → client" })),
      C.view, C.detail);
  }
  function debounce(fn, ms) { var t; return function () { clearTimeout(t); t = setTimeout(fn, ms); }; }
  function refilter() {
    if (!L) return;
    var n = L.c.length, conn = C.conn ? Number(C.conn) : null, q = C.q.toLowerCase();
    var out = [];
    for (var r = 0; r < n; r++) {
      if (conn !== null && L.c[r] !== conn) continue;
      if (q && L.x[r].toLowerCase().indexOf(q) < 0) continue;
      out.push(r);
    }
    C.rows = out;
    C.status.textContent = nf(out.length) + " of " + nf(n) + " lines";
    C.spacer.style.height = (out.length * ROW) + "px";
    drawRows();
  }
  var rowsPending = false;
  function requestRows() { if (rowsPending) return; rowsPending = true; requestAnimationFrame(function () { rowsPending = false; drawRows(); }); }
  function drawRows() {
    if (!C.rows) return;
    var top = C.view.scrollTop, hgt = C.view.clientHeight || 500;
    var a = Math.max(0, Math.floor(top / ROW) - 10), b = Math.min(C.rows.length, Math.ceil((top + hgt) / ROW) + 10);
    var fam = C.sel >= 0 ? family(C.sel) : [];
    var frag = document.createDocumentFragment();
    for (var i = a; i < b; i++) frag.appendChild(rowEl(C.rows[i], i, fam));
    C.spacer.textContent = "";
    C.spacer.appendChild(frag);
  }
  function rowEl(r, i, fam) {
    var client = L.d[r] === 0, k = L.k[r];
    var fs = findingsByRow.get(r);
    var cls = "cv-row" + (r === C.sel ? " hl" : fam.indexOf(r) >= 0 ? " rel" : "") + (fs ? " has-f" + (fs.some(function (f) { return f.severity === "error"; }) ? " f-error" : "") : "");
    var textCell = h("span", null, KIND[k] ? h("span", { class: "kind", text: KIND[k] }) : null,
      L.s[r] >= 0 ? h("span", { class: "chip", text: "seq " + L.s[r] }) : null, L.x[r]);
    var el = h("div", { class: cls, "data-row": r, style: "top:" + (i * ROW) + "px", title: L.x[r],
      onclick: function () { select(r); } },
      h("span", { class: "t", text: fmtRel(L.t[r]) }), h("span", { class: "cn", text: "#" + L.c[r] }),
      h("span", { class: client ? "n nf" : "n", text: client ? String(L.i[r]) : "" }), client ? textCell : h("span"),
      h("span", { class: client ? "n" : "n nf", text: client ? "" : String(L.i[r]) }), client ? h("span") : textCell);
    return el;
  }
  function select(r) {
    C.sel = r;
    drawRows();
    var fam = family(r), d = C.detail;
    d.hidden = false; d.textContent = "";
    var fs = findingsByRow.get(r) || [];
    add(d, [h("h3", null, (L.d[r] === 0 ? "client" : "controller") + " line " + L.i[r] + " of connection #" + L.c[r] + " · " + KIND_LONG[L.k[r]] + " · " + fmtRel(L.t[r]) + " (" + absTime(L.t[r]) + ")"),
      h("pre", { text: L.x[r] }),
      fam.length > 1 ? h("div", { class: "rels" }, "Request and replies: ", fam.map(function (x) {
        return h("a", { href: "#conversation", onclick: function (ev) { ev.preventDefault(); jumpTo(x, true); } },
          (x === r ? "▸ " : "") + (L.d[x] === 0 ? "request" : KIND_LONG[L.k[x]]) + (L.s[x] >= 0 ? " seq " + L.s[x] : "") + " @" + fmtRel(L.t[x]));
      })) : null,
      fs.length ? h("div", null, h("b", null, "Findings on this line: "), fs.map(function (f) { return h("div", null, h("span", { class: "sev " + f.severity, text: f.code }), " ", f.message || f.rule); })) : null]);
  }
  function jumpTo(row, keepPage) {
    whenLines(function () {
      if (C.rows === null) refilter();
      var pos = bsearch(C.rows, row);
      if (pos < 0) { C.conn = ""; C.q = ""; C.connSel.value = ""; document.getElementById("conv-search").value = ""; refilter(); pos = bsearch(C.rows, row); }
      if (!keepPage) document.getElementById("conversation").scrollIntoView({ block: "start" });
      C.view.scrollTop = Math.max(0, pos * ROW - C.view.clientHeight / 2 + ROW);
      select(row);
    });
  }
  function bsearch(a, x) { var lo = 0, hi = a.length - 1; while (lo <= hi) { var m = (lo + hi) >> 1; if (a[m] === x) return m; if (a[m] < x) lo = m + 1; else hi = m - 1; } return -1; }

  // ------------------------------------------------------------------ kinematics
  function kinematicsPanel() {
    var sec = h("section", { class: "panel", id: "kinematics" }, h("h2", null, "Kinematics", h("small", { text: "joint positions vs limits, clearance vs margin, collisions" })));
    var K = D.kinematics;
    if (!K || !K.moves || !K.moves.length) {
      sec.appendChild(h("p", { class: "empty", id: "kin-empty" }, K ? "The cell model gave no moves to replay." : D.cell_note));
      return sec;
    }
    var view = h("div", { id: "kin-view" }), list = h("div", { class: "km-list" });
    // Open on the first move that collided: that is what the reader came for.
    var first = 0;
    for (var k = 0; k < K.moves.length; k++) { if ((K.moves[k].collisions || []).length) { first = k; break; } }
    K.moves.forEach(function (m, i) {
      var bad = (m.collisions || []).length ? " · " + plural(m.collisions.length, "collision") : "";
      list.appendChild(h("button", { "aria-pressed": i === first ? "true" : "false", onclick: function (ev) {
        list.querySelectorAll("button").forEach(function (b) { b.setAttribute("aria-pressed", "false"); });
        ev.currentTarget.setAttribute("aria-pressed", "true"); drawMove(view, m);
      } }, (m.label || ("seq " + (m.seq == null ? "—" : m.seq))) + " · " + m.robot + bad));
    });
    sec.appendChild(h("p", { class: "note", text: "Cell: " + K.cell }));
    sec.appendChild(h("div", { class: "km-grid" }, list, view));
    drawMove(view, K.moves[first]);
    return sec;
  }
  // Limits come from radians in the URDF: show them as the degrees (or mm) a user wrote, not 180.0000000005848.
  function limit(x) { return String(Math.round(x * 100) / 100); }
  function drawMove(view, m) {
    view.textContent = "";
    var t = m.t;
    view.appendChild(h("div", { class: "km-section", text: "Joint positions" }));
    var grid = h("div", { class: "km-charts" });
    m.joints.forEach(function (j) {
      var over = j.values.some(function (v) { return v < j.lower || v > j.upper; });
      grid.appendChild(h("div", { class: "km-chart" + (over ? " over" : "") }, h("h4", null, j.name + " ", h("small", { text: "limits " + limit(j.lower) + " … " + limit(j.upper) + (over ? " · outside limits" : "") })),
        chart(t, j.values, [j.lower, j.upper], "limit")));
    });
    view.appendChild(grid);
    if (m.clearance) {
      view.appendChild(h("div", { class: "km-section", text: "Minimum clearance" + (m.margin != null ? " (margin " + m.margin + " mm)" : "") }));
      var below = m.margin != null && m.clearance.some(function (v) { return v < m.margin; });
      view.appendChild(h("div", { class: "km-charts" }, h("div", { class: "km-chart" + (below ? " over" : "") },
        h("h4", null, "clearance ", h("small", { text: "min " + Math.min.apply(null, m.clearance).toFixed(1) + " mm" + (below ? " · below margin" : "") })),
        chart(t, m.clearance, m.margin != null ? [m.margin, null] : [null, null], "margin"))));
    }
    if (m.collisions && m.collisions.length) {
      view.appendChild(h("div", { class: "km-section", text: "Collisions" }));
      var cg = h("div", { class: "km-charts" });
      m.collisions.forEach(function (c) { cg.appendChild(h("div", { class: "km-chart" }, h("h4", null, c.label + " ", h("small", { text: fmtRel(c.t) + " · view " + c.view })), snapshot(c))); });
      view.appendChild(cg);
    }
  }
  function chart(t, vals, lim, limName) {
    var W = 280, H = 110, P = 26;
    var lo = Math.min.apply(null, vals.concat(lim.filter(function (x) { return x != null; })));
    var hi = Math.max.apply(null, vals.concat(lim.filter(function (x) { return x != null; })));
    if (hi === lo) { hi += 1; lo -= 1; }
    var pad = (hi - lo) * 0.08; lo -= pad; hi += pad;
    var ta = t[0], tb = t[t.length - 1] === ta ? ta + 1 : t[t.length - 1];
    function X(x) { return P + (x - ta) / (tb - ta) * (W - P - 6); }
    function Y(v) { return 6 + (hi - v) / (hi - lo) * (H - 22); }
    var svg = s("svg", { width: "100%", viewBox: "0 0 " + W + " " + H, class: "chart" });
    if (lim[1] != null) svg.appendChild(s("rect", { x: P, y: 0, width: W - P, height: Math.max(0, Y(lim[1])), fill: "#fbeceb" }));
    if (lim[0] != null) svg.appendChild(s("rect", { x: P, y: Y(lim[0]), width: W - P, height: Math.max(0, H - 16 - Y(lim[0])), fill: "#fbeceb" }));
    lim.forEach(function (v) { if (v != null) svg.appendChild(s("line", { x1: P, x2: W, y1: Y(v), y2: Y(v), stroke: "#a8322a", "stroke-dasharray": "4 3" }, title(limName + " " + v))); });
    var d = vals.map(function (v, i) { return (i ? "L" : "M") + X(t[i]).toFixed(1) + " " + Y(v).toFixed(1); }).join("");
    svg.appendChild(s("path", { d: d, fill: "none", stroke: "#2f5d8a", "stroke-width": 1.6 }));
    svg.appendChild(s("text", { x: 2, y: 12, "font-size": 9.5, fill: "#8a919a", text: hi.toFixed(1) }));
    svg.appendChild(s("text", { x: 2, y: H - 18, "font-size": 9.5, fill: "#8a919a", text: lo.toFixed(1) }));
    svg.appendChild(s("text", { x: P, y: H - 3, "font-size": 9.5, fill: "#8a919a", text: fmtRel(ta) }));
    svg.appendChild(s("text", { x: W - 4, y: H - 3, "font-size": 9.5, fill: "#8a919a", "text-anchor": "end", text: fmtRel(tb) }));
    return svg;
  }
  function snapshot(c) {
    var xs = [], ys = [];
    c.segments.forEach(function (g) { xs.push(g[0], g[2]); ys.push(g[1], g[3]); });
    c.boxes.forEach(function (b) { xs.push(b[0], b[0] + b[2]); ys.push(b[1], b[1] + b[3]); });
    if (!xs.length) return h("p", { class: "note", text: "no geometry" });
    var minx = Math.min.apply(null, xs), maxx = Math.max.apply(null, xs), miny = Math.min.apply(null, ys), maxy = Math.max.apply(null, ys);
    var w = Math.max(1, maxx - minx), hh = Math.max(1, maxy - miny), m = Math.max(w, hh) * 0.08;
    // y up: flip with a transform so the picture reads like a side view
    var svg = s("svg", { width: "100%", viewBox: (minx - m) + " " + (-(maxy + m)) + " " + (w + 2 * m) + " " + (hh + 2 * m), class: "snap" });
    var g = s("g", { transform: "scale(1,-1)" });
    var sw = Math.max(w, hh) / 120;
    c.boxes.forEach(function (b) { g.appendChild(s("rect", { x: b[0], y: b[1], width: b[2], height: b[3], fill: "#f3d3cf", stroke: "#a8322a", "stroke-width": sw })); });
    c.segments.forEach(function (q) { g.appendChild(s("line", { x1: q[0], y1: q[1], x2: q[2], y2: q[3], stroke: "#2f5d8a", "stroke-width": sw * 4, "stroke-linecap": "round" })); });
    if (c.contact) g.appendChild(s("circle", { cx: c.contact[0], cy: c.contact[1], r: sw * 5, fill: "#a8322a" }));
    svg.appendChild(g);
    return svg;
  }

  // ------------------------------------------------------------------ page
  function start() {
    var app = document.getElementById("app");
    app.textContent = "";
    var tabs = [["#findings", "Findings"], ["#timeline", "Timeline"], ["#conversation", "Conversation"], ["#kinematics", "Kinematics"]];
    if (D.diff) tabs.splice(1, 0, ["#replay-diff", "Replay diff"]);
    var nav = h("nav", { class: "tabs" }, h("div", { class: "wrap" },
      tabs.map(function (x) { return h("a", { href: x[0] }, x[1]); })));
    var main = h("main", { class: "wrap" }, findingsPanel(), D.diff ? diffPanel() : null, timelinePanel(), conversationPanel(), kinematicsPanel(),
      h("footer", null, "Self-contained report: no network access, everything is embedded in this file. ", h("span", { text: D.lines_note })));
    add(app, [verdict(), nav, main]);
    decodeLines().then(function () { refilter(); }, function (err) {
      C.status.textContent = "";
      C.view.textContent = "";
      C.view.appendChild(h("p", { class: "empty", text: "Lines not available: " + err.message }));
    });
  }
  start();
})();
