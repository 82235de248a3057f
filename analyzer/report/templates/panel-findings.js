// Findings: the cards are in the page already (analyzer/report/static.py), readable without scripts; here they
// get filters, paging and links into the conversation.
var SEVS = ["error", "warning", "info"];
function counts() {
  var c = { error: 0, warning: 0, info: 0 };
  D.findings.forEach(function (f) { c[f.severity] = (c[f.severity] || 0) + (f.count || 1); });
  Object.keys(D.omitted || {}).forEach(function (code) {
    var sev = (D.rules[code] || {}).severity || "info"; c[sev] += D.omitted[code];
  });
  return c;
}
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

panel("findings", function () { enhanceFindings(); });
