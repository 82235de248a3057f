// Kinematics (a report with a cell model): joint positions vs limits, clearance vs margin, collisions.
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


panel("kinematics", kinematicsPanel);
