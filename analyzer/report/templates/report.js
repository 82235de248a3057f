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

  // ------------------------------------------------------------------ verdict and findings
  // The verdict, "who must fix what" and every finding card are in the page already (analyzer/report/static.py),
  // readable without scripts; here they get filters, paging and links into the conversation.
  function counts() {
    var c = { error: 0, warning: 0, info: 0 };
    D.findings.forEach(function (f) { c[f.severity] = (c[f.severity] || 0) + (f.count || 1); });
    Object.keys(D.omitted || {}).forEach(function (code) {
      var sev = (D.rules[code] || {}).severity || "info"; c[sev] += D.omitted[code];
    });
    return c;
  }
  function uniq(a) { var seen = {}, out = []; a.forEach(function (x) { if (x && !seen[x]) { seen[x] = 1; out.push(x); } }); return out; }
  var F = { sev: "all", rule: "", conn: "", robot: "", resp: "" };
  var PAGE = 20;
  function enhanceFindings() {
    var sec = document.getElementById("findings"), box = document.getElementById("finding-groups");
    if (!sec || !box) return;
    var c = counts();
    var seg = h("div", { class: "seg", role: "group", "aria-label": "severity", id: "sev-filter" },
      ["all"].concat(SEVS).map(function (sv) {
        var n = sv === "all" ? c.error + c.warning + c.info : c[sv];
        return h("button", { "data-sev": sv, "aria-pressed": sv === F.sev ? "true" : "false", onclick: function () {
          F.sev = sv; seg.querySelectorAll("button").forEach(function (b) { b.setAttribute("aria-pressed", b.getAttribute("data-sev") === sv ? "true" : "false"); });
          applyFilters();
        } }, (sv === "all" ? "All" : sv[0].toUpperCase() + sv.slice(1) + "s") + " (" + nf(n) + ")");
      }));
    var codes = uniq(D.findings.map(function (f) { return f.code; }).concat(Object.keys(D.omitted || {}))).sort();
    var conns = uniq(D.findings.map(function (f) { return f.connection == null ? "" : String(f.connection); })).sort(function (a, b) { return a - b; });
    var robots = uniq(D.findings.map(function (f) { return f.robot || ""; })).sort();
    var resps = uniq(D.findings.map(function (f) { return f.responsibility || ""; })).sort();
    function sel(id, label, opts, key, fmt) {
      var el = h("select", { id: id, onchange: function () { F[key] = el.value; applyFilters(); } },
        h("option", { value: "" }, "all"), opts.map(function (o) { return h("option", { value: o }, fmt ? fmt(o) : o); }));
      return h("label", null, label, el);
    }
    var shown = h("span", { class: "shown", id: "findings-shown" });
    var bar = h("div", { class: "filters" }, seg,
      sel("resp-filter", "For", resps, "resp", function (x) { return ((D.responsibilities || {})[x] || {}).label || x; }),
      sel("rule-filter", "Rule", codes, "rule", function (x) { return x + " " + ((D.rules[x] || {}).symbol || ""); }),
      sel("conn-filter", "Connection", conns, "conn", function (x) { return "#" + x; }),
      sel("robot-filter", "Robot", robots, "robot"), shown);
    if (D.findings.length || Object.keys(D.omitted || {}).length) sec.insertBefore(bar, box);
    box.querySelectorAll(".finding").forEach(function (card) {
      var row = Number(card.getAttribute("data-row"));
      var slot = card.querySelector(".goto-slot");
      if (row >= 0 && slot) slot.appendChild(h("button", { class: "btn goto", onclick: function () { jumpTo(row); } }, "Show in conversation →"));
    });
    applyFilters();
  }
  function cardMatches(el) {
    var d = el.dataset;
    return (F.sev === "all" || d.sev === F.sev) && (!F.rule || d.code === F.rule) && (!F.conn || d.conn === F.conn) &&
      (!F.robot || d.robot === F.robot) && (!F.resp || d.resp === F.resp);
  }
  function applyFilters() {
    var box = document.getElementById("finding-groups"), total = 0, any = false;
    if (!box) return;
    box.querySelectorAll("details.rule").forEach(function (det) {
      var list = det.querySelector(".flist"), cards = list.querySelectorAll(".finding"), visible = [];
      cards.forEach(function (card) { card.hidden = true; if (cardMatches(card)) visible.push(card); });
      visible.forEach(function (card) { total += (D.findings[Number(card.getAttribute("data-i"))] || {}).count || 1; });
      var old = list.querySelector(".more"); if (old) old.remove();
      var page = 0;
      function more() {
        var o = list.querySelector(".more"); if (o) o.remove();
        var end = Math.min(visible.length, (page + 1) * PAGE);
        for (var i = page * PAGE; i < end; i++) visible[i].hidden = false;
        page++;
        if (end < visible.length) list.appendChild(h("button", { class: "btn more", onclick: more }, "Show " + Math.min(PAGE, visible.length - end) + " more (" + nf(visible.length - end) + " left)"));
      }
      more();
      var code = det.getAttribute("data-code"), sev = (D.rules[code] || {}).severity;
      var omittedHere = (D.omitted || {})[code] && !F.conn && !F.robot && (F.sev === "all" || sev === F.sev) && (!F.rule || F.rule === code) &&
        (!F.resp || (D.rules[code] || {}).responsibility === F.resp);
      det.hidden = !visible.length && !omittedHere;
      if (!det.hidden) any = true;
    });
    var empty = document.getElementById("findings-empty");
    if (!any && D.findings.length && !empty) box.appendChild(h("p", { class: "empty", id: "findings-empty" }, "No finding matches these filters."));
    if (any && empty) empty.remove();
    var shown = document.getElementById("findings-shown");
    if (shown) shown.textContent = nf(total) + " shown";
  }
  function enhanceLinks() {
    document.querySelectorAll("a.row-link[data-row]").forEach(function (a) {
      var row = Number(a.getAttribute("data-row"));
      a.addEventListener("click", function (ev) { ev.preventDefault(); jumpTo(row); });
    });
  }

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
      h("span", null, h("i", { style: "background:var(--err)" }), "finding (one lane per rule)"),
      h("span", null, h("i", { style: "background:linear-gradient(90deg, rgba(168,50,42,.3), rgba(168,50,42,1))" }), "many findings: darker is denser"));
    T.v0 = 0; T.v1 = Math.max(1, D.duration_ns);
    var sec = h("section", { class: "panel", id: "timeline" }, h("h2", null, "Timeline", h("small", { text: "modes, connections, moves per robot and findings over the capture" })), bar, T.box, legend);
    setTimeout(drawTimeline, 0);
    window.addEventListener("resize", function () { drawTimeline(); });
    return sec;
  }
  var laneCache = null;
  function findingLanes() {
    // Each listed finding's occurrences: exact times and rows (f.occ.t, delta-coded), counts per bin for a
    // group too large to embed one by one (f.occ.bins), or, for saved findings, its first and last
    if (laneCache) return laneCache;
    var by = {}, order = [], rank = { error: 0, warning: 1, info: 2 };
    D.findings.forEach(function (f) {
      var it = { f: f };
      if (f.occ && f.occ.t) {
        var acc = 0; it.t = f.occ.t.map(function (d) { acc += d; return acc; }); it.r = f.occ.r;
      } else if (f.occ && f.occ.bins) { it.bins = f.occ.bins; it.bin_ns = f.occ.bin_ns; }
      else if (f.t != null) {
        it.t = [f.t]; it.r = [f.row];
        if (f.count > 1 && f.last_t != null && f.last_t !== f.t) { it.t.push(f.last_t); it.r.push(-1); }
      } else return;
      var ln = by[f.code];
      if (!ln) { ln = by[f.code] = { code: f.code, sev: f.severity, n: 0, items: [] }; order.push(ln); }
      ln.items.push(it); ln.n += f.count || 1;
      if (rank[f.severity] < rank[ln.sev]) ln.sev = f.severity;
    });
    order.sort(function (a, b) { return (rank[a.sev] - rank[b.sev]) || (b.n - a.n) || (a.code < b.code ? -1 : 1); });
    var MAXL = 8, lanes = order.slice(0, MAXL);
    if (order.length > MAXL) {
      var rest = { code: "", sev: "info", n: 0, items: [] };
      order.slice(MAXL).forEach(function (x) { rest.items = rest.items.concat(x.items); rest.n += x.n; });
      lanes = lanes.slice(0, MAXL - 1).concat([order[MAXL - 1]]).concat([rest]);
      rest.label = "other findings";
    }
    lanes.forEach(function (x) { if (!x.label) x.label = x.code + " " + ((D.rules[x.code] || {}).symbol || ""); });
    if (!lanes.length) lanes = [{ code: "", label: "findings", items: [], n: 0 }];
    laneCache = lanes;
    return lanes;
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
    var fl = findingLanes();
    var lfs = fl.map(function (x) { return lane(x.label, 14); });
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
    lanes.forEach(function (l) { labels.appendChild(s("text", { x: 8, y: l.y + l.h / 2 + 4, text: l.name.length > 17 ? l.name.slice(0, 16) + "…" : l.name }, title(l.name))); });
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
    // findings: one lane per rule, every occurrence of a group; where occurrences crowd into one 3 px column
    // they become a density band (darker: more), and a lone one is a diamond that jumps to its line
    var colour = { error: "#a8322a", warning: "#b98a1c", info: "#2f5d8a" }, COL = 3;
    fl.forEach(function (ln, li) {
      var l = lfs[li], buckets = {}, maxN = 1;
      function put(t, n, row, f) {
        if (t < T.v0 || t > T.v1) return;
        var k = Math.floor((X(t) - x0) / COL), b = buckets[k];
        if (!b) b = buckets[k] = { n: 0, a: t, z: t, row: row, f: f, sev: f.severity };
        b.n += n; if (t < b.a) b.a = t; if (t > b.z) b.z = t;
        if (b.row < 0 && row >= 0) b.row = row;
        if (f.severity === "error") b.sev = "error";
        if (b.n > maxN) maxN = b.n;
      }
      ln.items.forEach(function (it) {
        var f = it.f;
        if (it.t) for (var i = 0; i < it.t.length; i++) put(it.t[i], 1, it.r[i], f);
        if (it.bins) for (var j = 0; j < it.bins.length; j++) if (it.bins[j]) {
          var a = j * it.bin_ns, z = a + it.bin_ns;
          if (z < T.v0 || a > T.v1) continue;
          // a bin wider than a column is spread over the columns it covers
          var xa = Math.max(x0, X(a)), xz = Math.min(x1, X(z)), cols = Math.max(1, Math.ceil((xz - xa) / COL));
          for (var q = 0; q < cols; q++) put(Math.max(a, T.v0) + (q + 0.5) * (Math.min(z, T.v1) - Math.max(a, T.v0)) / cols, it.bins[j] / cols, -1, f);
        }
      });
      // diamonds are 10 px wide: when the lane's visible occurrences would overlap, draw it all as a band
      var keys = Object.keys(buckets), band = keys.length * 10 > (x1 - x0);
      keys.forEach(function (k) {
        var b = buckets[k], x = x0 + Number(k) * COL, fill = colour[b.sev] || "#888", el;
        var what = ln.label + ": ";
        if (b.n <= 1 && !band) {
          el = s("path", { d: "M" + (x + 1.5) + " " + (l.y + 1) + " l5 6 l-5 6 l-5 -6 z", fill: fill, class: "tl-finding" },
            title(what + (b.f.message || b.f.rule || "") + "\nat " + fmtRel(b.a) + " (" + absTime(b.a) + ")"));
        } else {
          var op = 0.3 + 0.7 * Math.log(1 + b.n) / Math.log(1 + maxN);
          el = s("rect", { x: x, y: l.y + 1, width: COL, height: l.h - 2, fill: fill, "fill-opacity": op.toFixed(2), class: "tl-finding tl-band" },
            title(what + plural(Math.round(b.n), "occurrence") + ", " + fmtRel(b.a) + (b.z > b.a ? " – " + fmtRel(b.z) : "") + "\n" + (b.f.message || "")));
        }
        if (b.row >= 0) el.addEventListener("click", function () { if (!T.moved) jumpTo(b.row); });
        g.appendChild(el);
      });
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
    sec.appendChild(h("p", { class: "note", text: "Cell model: " + K.cell + (D.cell ? " " + D.cell.digest + (D.cell.attached ? " (stored in the capture)" : "") : "") +
      " · joints in deg (mm for prismatic joints), clearance in mm, times from the start of the capture" }));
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
      grid.appendChild(h("div", { class: "km-chart" + (over ? " over" : "") }, h("h4", null, j.name + " ", h("small", { text: "limits " + limit(j.lower) + " … " + limit(j.upper) + " " + (j.unit || "deg") + (over ? " · outside limits" : "") })),
        chart(t, j.values, [j.lower, j.upper], "limit", j.unit || "deg", j.name)));
    });
    view.appendChild(grid);
    if (m.clearance) {
      view.appendChild(h("div", { class: "km-section", text: "Minimum clearance" + (m.margin != null ? " (margin " + m.margin + " mm)" : "") }));
      var below = m.margin != null && m.clearance.some(function (v) { return v < m.margin; });
      view.appendChild(h("div", { class: "km-charts" }, h("div", { class: "km-chart" + (below ? " over" : "") },
        h("h4", null, "clearance ", h("small", { text: "min " + Math.min.apply(null, m.clearance).toFixed(1) + " mm" + (below ? " · below margin" : "") })),
        chart(t, m.clearance, m.margin != null ? [m.margin, null] : [null, null], "margin", "mm", "clearance"))));
    }
    if (m.collisions && m.collisions.length) {
      view.appendChild(h("div", { class: "km-section", text: "Collisions" }));
      var cg = h("div", { class: "km-charts" });
      m.collisions.forEach(function (c) {
        var what = (c.view === "XY" ? "top view XY" : "side view XZ") + " · " + (c.obstacle ? "hits " + c.obstacle : "self collision or unnamed obstacle");
        cg.appendChild(h("div", { class: "km-chart", "data-view": c.view }, h("h4", null, c.label + " ", h("small", { text: fmtRel(c.t) + " · " + what })), snapshot(c)));
      });
      view.appendChild(cg);
    }
  }
  // Hand-made SVG charts (why not a chart library: docs/report.md): axes with units, the limit bands, and a
  // tooltip that follows the pointer with the time and the value of the nearest sample.
  function ticks(lo, hi, n) {
    var step = niceStep((hi - lo) / n), out = [];
    if (!(step > 0)) return [lo];
    for (var v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
  function fmtNum(v) {
    var a = Math.abs(v), t = a >= 100 ? v.toFixed(0) : a >= 10 ? v.toFixed(1) : v.toFixed(2);
    return t.indexOf(".") >= 0 ? t.replace(/\.?0+$/, "") : t;
  }
  function chart(t, vals, lim, limName, unit, name) {
    var W = 320, H = 150, PL = 46, PR = 8, PT = 14, PB = 30;
    var known = lim.filter(function (x) { return x != null; });
    var lo = Math.min.apply(null, vals.concat(known)), hi = Math.max.apply(null, vals.concat(known));
    if (hi === lo) { hi += 1; lo -= 1; }
    var pad = (hi - lo) * 0.08; lo -= pad; hi += pad;
    var ta = t[0], tb = t[t.length - 1] === ta ? ta + 1 : t[t.length - 1];
    function X(x) { return PL + (x - ta) / (tb - ta) * (W - PL - PR); }
    function Y(v) { return PT + (hi - v) / (hi - lo) * (H - PT - PB); }
    var svg = s("svg", { width: "100%", viewBox: "0 0 " + W + " " + H, class: "chart", role: "img",
      "aria-label": name + " in " + unit + " over time" });
    var yb = H - PB;
    if (lim[1] != null) svg.appendChild(s("rect", { x: PL, y: PT, width: W - PL - PR, height: Math.max(0, Y(lim[1]) - PT), fill: "#fbeceb" }));
    if (lim[0] != null) svg.appendChild(s("rect", { x: PL, y: Y(lim[0]), width: W - PL - PR, height: Math.max(0, yb - Y(lim[0])), fill: "#fbeceb" }));
    var ax = s("g", { "font-size": 9.5, fill: "#5f6670" });
    ticks(lo, hi, 3).forEach(function (v) {
      ax.appendChild(s("line", { x1: PL, x2: W - PR, y1: Y(v), y2: Y(v), stroke: "#ecece8" }));
      ax.appendChild(s("text", { x: PL - 4, y: Y(v) + 3, "text-anchor": "end", text: fmtNum(v) }));
    });
    [ta, (ta + tb) / 2, tb].forEach(function (x, i) {
      ax.appendChild(s("line", { x1: X(x), x2: X(x), y1: yb, y2: yb + 3, stroke: "#8a919a" }));
      ax.appendChild(s("text", { x: X(x), y: yb + 13, "text-anchor": i === 0 ? "start" : i === 2 ? "end" : "middle", text: fmtRel(x) }));
    });
    ax.appendChild(s("text", { x: 2, y: 10, "font-weight": 600, text: unit }));
    ax.appendChild(s("text", { x: W - PR, y: H - 3, "text-anchor": "end", text: "time since capture start" }));
    ax.appendChild(s("line", { x1: PL, x2: W - PR, y1: yb, y2: yb, stroke: "#8a919a" }));
    ax.appendChild(s("line", { x1: PL, x2: PL, y1: PT, y2: yb, stroke: "#8a919a" }));
    svg.appendChild(ax);
    lim.forEach(function (v) { if (v != null) svg.appendChild(s("line", { x1: PL, x2: W - PR, y1: Y(v), y2: Y(v), stroke: "#a8322a", "stroke-dasharray": "4 3" }, title(limName + " " + fmtNum(v) + " " + unit))); });
    var d = vals.map(function (v, i) { return (i ? "L" : "M") + X(t[i]).toFixed(1) + " " + Y(v).toFixed(1); }).join("");
    svg.appendChild(s("path", { d: d, fill: "none", stroke: "#2f5d8a", "stroke-width": 1.6 },
      title(name + ": " + fmtNum(Math.min.apply(null, vals)) + " … " + fmtNum(Math.max.apply(null, vals)) + " " + unit)));
    var tip = s("g", { class: "tip", visibility: "hidden" });
    var vl = s("line", { y1: PT, y2: yb, stroke: "#1f2328", "stroke-dasharray": "2 2" }), dot = s("circle", { r: 3, fill: "#2f5d8a" });
    var bg = s("rect", { height: 14, rx: 3, fill: "#fff", stroke: "#d0d0ca" }), txt = s("text", { "font-size": 10 });
    tip.appendChild(vl); tip.appendChild(dot); tip.appendChild(bg); tip.appendChild(txt);
    svg.appendChild(tip);
    svg.addEventListener("mousemove", function (ev) {
      var r = svg.getBoundingClientRect(), x = (ev.clientX - r.left) / r.width * W, tt = ta + (x - PL) / (W - PL - PR) * (tb - ta);
      var lo2 = 0, hi2 = t.length - 1;
      while (hi2 - lo2 > 1) { var m = (lo2 + hi2) >> 1; if (t[m] < tt) lo2 = m; else hi2 = m; }
      var i = Math.abs(t[lo2] - tt) <= Math.abs(t[hi2] - tt) ? lo2 : hi2, px = X(t[i]), py = Y(vals[i]);
      var label = fmtRel(t[i]) + "  " + fmtNum(vals[i]) + " " + unit;
      vl.setAttribute("x1", px); vl.setAttribute("x2", px); dot.setAttribute("cx", px); dot.setAttribute("cy", py);
      txt.textContent = label;
      var w = label.length * 5.6 + 8, bx = Math.min(W - PR - w, Math.max(PL, px + 6));
      bg.setAttribute("x", bx); bg.setAttribute("y", PT); bg.setAttribute("width", w);
      txt.setAttribute("x", bx + 4); txt.setAttribute("y", PT + 10);
      tip.setAttribute("visibility", "visible");
    });
    svg.addEventListener("mouseleave", function () { tip.setAttribute("visibility", "hidden"); });
    return svg;
  }
  function snapshot(c) {
    var xs = [], ys = [];
    c.segments.forEach(function (g) { xs.push(g[0], g[2]); ys.push(g[1], g[3]); });
    c.boxes.forEach(function (b) { xs.push(b[0], b[0] + b[2]); ys.push(b[1], b[1] + b[3]); });
    if (!xs.length) return h("p", { class: "note", text: "no geometry" });
    var minx = Math.min.apply(null, xs), maxx = Math.max.apply(null, xs), miny = Math.min.apply(null, ys), maxy = Math.max.apply(null, ys);
    var w = Math.max(1, maxx - minx), hh = Math.max(1, maxy - miny), m = Math.max(w, hh) * 0.1;
    maxy += Math.max(w, hh) / 28 * 1.2; hh = Math.max(1, maxy - miny);
    var axes = c.view === "XY" ? ["x", "y"] : ["x", "z"];
    // y up: flip with a transform so the picture reads like a side (XZ) or top (XY) view; text is drawn unflipped
    var svg = s("svg", { width: "100%", viewBox: (minx - m) + " " + (-(maxy + m)) + " " + (w + 2 * m) + " " + (hh + 2 * m), class: "snap",
      role: "img", "aria-label": (c.view === "XY" ? "top view" : "side view") + " at the collision" });
    var g = s("g", { transform: "scale(1,-1)" }), labels = s("g");
    var sw = Math.max(w, hh) / 120, fs = Math.max(w, hh) / 28;
    var names = c.names || [];
    c.boxes.forEach(function (b, i) {
      var hit = c.obstacle && names[i] === c.obstacle;
      g.appendChild(s("rect", { x: b[0], y: b[1], width: b[2], height: b[3], fill: hit ? "#eab3ab" : "#f3d3cf", stroke: "#a8322a", "stroke-width": hit ? sw * 2.5 : sw },
        title((names[i] || "obstacle") + (hit ? " (hit)" : "") + ": " + fmtNum(b[2]) + " × " + fmtNum(b[3]) + " mm")));
      // the name just above the box, so the contact dot inside it never hides it
      if (names[i]) labels.appendChild(s("text", { x: b[0], y: -(b[1] + b[3]) - fs * 0.35, "font-size": fs, fill: "#7a2a22", "font-weight": hit ? 700 : 400, text: names[i] }));
    });
    c.segments.forEach(function (q) { g.appendChild(s("line", { x1: q[0], y1: q[1], x2: q[2], y2: q[3], stroke: "#2f5d8a", "stroke-width": sw * 4, "stroke-linecap": "round" })); });
    if (c.contact) g.appendChild(s("circle", { cx: c.contact[0], cy: c.contact[1], r: sw * 5, fill: "#a8322a" }, title("contact near " + fmtNum(c.contact[0]) + ", " + fmtNum(c.contact[1]) + " mm")));
    svg.appendChild(g);
    labels.appendChild(s("text", { x: minx - m + sw * 2, y: -(miny - m) - sw * 2, "font-size": fs, fill: "#5f6670",
      text: axes[0] + " → / " + axes[1] + " ↑ (mm) · " + fmtNum(w) + " × " + fmtNum(hh) + " mm shown" }));
    svg.appendChild(labels);
    return svg;
  }

  // ------------------------------------------------------------------ page
  function start() {
    // The static page (verdict, findings, latency) stays; the script adds filters and links to it and draws the
    // panels that need it in place of their placeholders.
    enhanceFindings();
    enhanceLinks();
    function swap(id, el) { var old = document.getElementById(id); if (old) old.replaceWith(el); }
    swap("timeline", timelinePanel());
    swap("conversation", conversationPanel());
    swap("kinematics", kinematicsPanel());
    if (D.diff) {
      var lat = document.getElementById("latency");
      if (lat) lat.after(diffPanel());
      var tabs = document.getElementById("tabs"), ref = tabs && tabs.querySelector('a[href="#timeline"]');
      if (ref) tabs.insertBefore(h("a", { href: "#replay-diff" }, "Replay diff"), ref);
    }
    decodeLines().then(function () { refilter(); }, function (err) {
      C.status.textContent = "";
      C.view.textContent = "";
      C.view.appendChild(h("p", { class: "empty", text: "Lines not available: " + err.message }));
    });
  }
  start();
})();
