// Replay diff (a report with --baseline). D.diff: DiffResult.to_json() of OLD -> this capture (docs/replay.md), each difference with old_line (OLD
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


panel("replay-diff", diffPanel);
