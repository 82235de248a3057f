/* rapidplan-analyzer report: the shared part of the page's one script. Everything from the capture is inserted
   as text nodes (textContent / createTextNode), never as markup, so a capture cannot inject elements or scripts
   into its own report.

   The script is this file, then one panel-<id>.js per tab of the one list of tabs (TABS in
   analyzer/report/static.py), inside one closure (templates/report.html); start() runs last. Each panel file
   registers itself with panel(id, draw); the static page holds a section with that id for every tab (the
   script-free panel or a placeholder), and draw(section) returns what goes in its place, or nothing when it only
   added to it. Panels reach each other through a few functions: jumpTo(row) (the conversation) is the one the
   others use. */

var D = JSON.parse(document.getElementById("rp-data").textContent);
var SVGNS = "http://www.w3.org/2000/svg";
var L = null;            // lines table once decoded: {c, d, i, t, x, r, k, s}
var children = null;     // request row -> reply rows (built on first use)
var findingsByRow = null;
var linesWaiters = [];    // called once the lines are decoded (whenLines)
var linesFailed = [];     // ... or with the error when they cannot be
var linesError = null;
var PANELS = {};          // tab id -> draw(section), see panel()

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
function nf(n) { return Number(n).toLocaleString("en-US"); }
function uniq(a) { var seen = {}, out = []; a.forEach(function (x) { if (x && !seen[x]) { seen[x] = 1; out.push(x); } }); return out; }
function debounce(fn, ms) { var t; return function () { clearTimeout(t); t = setTimeout(fn, ms); }; }
function niceStep(raw) {
  var p = Math.pow(10, Math.floor(Math.log10(Math.max(raw, 1))));
  var r = raw / p;
  return p * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
}
function panel(id, draw) { PANELS[id] = draw; }
function whenLines(fn, failed) {
  if (L) fn();
  else if (linesError) { if (failed) failed(linesError); }
  else { linesWaiters.push(fn); if (failed) linesFailed.push(failed); }
}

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

// ------------------------------------------------------------------ page
function start() {
  // D.tabs: the tabs of this report, in page order. The static page (verdict, findings, latency) stays; each
  // tab's panel adds to its section or draws itself in place of the placeholder.
  D.tabs.forEach(function (id) {
    var draw = PANELS[id], sec = document.getElementById(id);
    if (!draw || !sec) { console.error("report: tab " + id + " has no " + (draw ? "section" : "panel script")); return; }
    var el = draw(sec);
    if (el && el !== sec) sec.replaceWith(el);
  });
  decodeLines().catch(function (err) {
    linesError = err;
    var w = linesFailed; linesFailed = []; linesWaiters = [];
    w.forEach(function (fn) { fn(err); });
  });
}
