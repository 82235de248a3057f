// Latency: the tables are in the page already (analyzer/report/static.py); their rows link into the conversation.
panel("latency", function (sec) {
  sec.querySelectorAll("a.row-link[data-row]").forEach(function (a) {
    var row = Number(a.getAttribute("data-row"));
    a.addEventListener("click", function (ev) { ev.preventDefault(); jumpTo(row); });
  });
});
