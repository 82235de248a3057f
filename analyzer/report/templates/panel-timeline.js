// Timeline: modes, connections, moves per robot and findings over the capture, zoomed and panned by hand.
var MODE_COL = { CONFIG: "var(--m-config)", OPERATION: "var(--m-operation)", FAULT: "var(--m-fault)",
  CALIBRATION: "var(--m-calibration)", UNKNOWN: "var(--m-unknown)" };
var T = { v0: 0, v1: 1, svg: null, box: null };
function timelinePanel() {
  T.box = h("div", { class: "tl-box", id: "timeline-box" });
  var bar = h("div", { class: "tl-bar" },
    h("button", { class: "btn", onclick: function () { zoom(0.5, 0.5); } }, "Zoom in"),
    h("button", { class: "btn", onclick: function () { zoom(2, 0.5); } }, "Zoom out"),
    h("button", { class: "btn", onclick: function () { T.v0 = 0; T.v1 = Math.max(1, D.duration_ns); drawTimeline(); } }, "Whole capture"),
    h("span", { class: "hint", text: "wheel: zoom at the pointer · drag: pan · click a bar or marker: show its line" }));
  var legend = h("div", { class: "tl-legend" },
    ["CONFIG", "OPERATION", "FAULT", "UNKNOWN"].map(function (m) { return h("span", null, h("i", { style: "background:" + MODE_COL[m] }), m === "UNKNOWN" ? "mode not known" : m); }),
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

panel("timeline", timelinePanel);
