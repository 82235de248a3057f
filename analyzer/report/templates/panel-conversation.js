// Conversation: every line of the capture, client on the left and controller on the right, drawn only where
// it is scrolled to; jumpTo(row) is how the other panels show a line.
var KIND = ["req", "resp", "fb", "done", ""];
var KIND_LONG = ["request", "Response", "Feedback", "DelayedResponse", "unparsed line"];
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
  whenLines(refilter, function (err) {
    C.status.textContent = "";
    C.view.textContent = "";
    C.view.appendChild(h("p", { class: "empty", text: "Lines not available: " + err.message }));
  });
  return h("section", { class: "panel", id: "conversation" },
    h("h2", null, "Conversation", h("small", { text: "client requests on the left, controller replies on the right, in capture order" })),
    h("div", { class: "cv-bar" }, h("label", null, "Connection ", connSel), h("label", null, "Search ", q), C.status),
    h("div", { class: "cv-head" }, h("span", { text: "time" }), h("span", { text: "conn" }), h("span", { text: "#" }), h("span", { text: "client → controller" }), h("span", { text: "#" }), h("span", { text: "controller → client" })),
    C.view, C.detail);
}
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

panel("conversation", conversationPanel);
