"""What the HTML report shows, as plain typed data: the renderer's only input.

How this works: `ReportData` is built once from a capture (`build_report_data`) and handed to
`analyzer.report.render.render_report`, which never reads a file or parses a line itself. Findings are the dicts
of the `check --format json` contract. The lines table is columnar (one list per column) so a 1,000,000-line
capture costs a few lists, not a million objects.

`build_report_data` runs the checker once (`analyzer.checks.run.check_capture`), which yields the findings, the
`Session` tables and the mode the RP3xx tracker followed; `from_session` turns those into the report's: each
reply gets the row of its request (from the checker's links), moves (`MOVE_TOPICS` of the protocol core) become
bars from Response to DelayedResponse, and the tracker's mode changes become the mode band. Nothing here decides
what is wrong or which mode the controller is in: that is the checker's job.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd

from analyzer.protocol.messages import MOVE_TOPICS
from analyzer.report.motion_data import Kinematics

if TYPE_CHECKING:
    from analyzer.capture.session import Session

# kind of each line, as embedded in the report (the index of KIND and KIND_LONG in templates/panel-conversation.js)
KIND_REQUEST, KIND_RESPONSE, KIND_FEEDBACK, KIND_DELAYED, KIND_OTHER = 0, 1, 2, 3, 4


@dataclass(slots=True)
class Lines:
    """Every line of the capture in capture order; row r is (connection[r], direction[r], index[r], ...).

    `direction` is "client" or "controller"; `related` is the row of the request a reply belongs to (-1: none or
    not a reply); `kind` is one of the KIND_* values; `seq` the reply's seq (-1: none).
    """

    connection: list[int] = field(default_factory=list)
    direction: list[str] = field(default_factory=list)
    index: list[int] = field(default_factory=list)
    time_ns: list[int] = field(default_factory=list)
    text: list[str] = field(default_factory=list)
    related: list[int] = field(default_factory=list)
    kind: list[int] = field(default_factory=list)
    seq: list[int] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.text)

    def append(self, connection: int, direction: str, index: int, time_ns: int, text: str,
               related: int = -1, kind: int = KIND_OTHER, seq: int = -1) -> int:
        self.connection.append(connection)
        self.direction.append(direction)
        self.index.append(index)
        self.time_ns.append(time_ns)
        self.text.append(text)
        self.related.append(related)
        self.kind.append(kind)
        self.seq.append(seq)
        return len(self.text) - 1


@dataclass(frozen=True, slots=True)
class Connection:
    id: int
    client: str
    upstream: str
    opened_ns: int | None
    closed_ns: int | None
    closed_by: str | None = None
    reason: str | None = None


@dataclass(frozen=True, slots=True)
class Move:
    """A motion command as a bar: from its Response (accepted) to its DelayedResponse (done); end None: never."""

    robot: str
    seq: int | None
    topic: str
    connection: int
    start_ns: int
    end_ns: int | None
    code: int | None  # the DelayedResponse's code (or the Response's if refused); None: no DelayedResponse
    request_row: int = -1
    id: str | None = None


@dataclass(frozen=True, slots=True)
class ModeInterval:
    start_ns: int
    end_ns: int
    mode: str  # CONFIG / OPERATION / FAULT / CALIBRATION / UNKNOWN


@dataclass(slots=True)
class ReportData:
    """Everything the report shows. `findings` follow the JSON contract (plus optional `robot`)."""

    capture: str  # the name shown (file name, or directory/glob as given)
    capture_arg: str  # what to pass back to `check` in the reproduce command
    meta: Mapping[str, str]
    findings: list[dict[str, Any]]
    lines: Lines
    connections: list[Connection]
    moves: list[Move] = field(default_factory=list)
    modes: list[ModeInterval] = field(default_factory=list)
    kinematics: Kinematics | None = None
    rules: Mapping[str, Mapping[str, str]] = field(default_factory=dict)  # code -> symbol/severity/rationale
    problems: list[str] = field(default_factory=list)  # capture damage, checker unavailable, ...
    gaps: list[dict[str, Any]] = field(default_factory=list)
    cell_note: str = "no cell model given (use --cell)"
    cell_arg: str | None = None  # the --cell the kinematic findings need in their reproduce command
    diff: dict[str, Any] | None = None  # "Replay diff" section: `diffsection.diff_section()` of OLD -> this capture
    latency: list[dict[str, Any]] = field(default_factory=list)  # per topic and reply kind (`latency_table`)
    slowest: list[dict[str, Any]] = field(default_factory=list)  # the slowest requests (`latency_table`)
    responsibilities: Mapping[str, Mapping[str, str]] = field(default_factory=dict)  # catalog: name -> label, text
    cell: dict[str, Any] | None = None  # the cell model used: name, digest, attached, ref (as --cell from the
    #                                     capture's directory; None when attached)


# ------------------------------------------------------------------------------------------------ building


def rules_table() -> dict[str, dict[str, str]]:
    from analyzer.protocol.loader import load_spec

    out: dict[str, dict[str, str]] = {}
    for r in load_spec().catalog.rules:
        out[r.code] = {"symbol": r.symbol, "severity": r.severity.label, "rationale": r.rationale,
                       "section": r.section, "responsibility": r.responsibility}
    return out


def responsibilities_table() -> dict[str, dict[str, str]]:
    from analyzer.protocol.loader import load_spec

    return {k: {"label": v.label, "text": v.text} for k, v in load_spec().catalog.responsibilities.items()}


_ROBOT = re.compile(r"robot_name\s*:\s*'?([^,}'\s]+)")
_KIND_BY_NAME = {"request": KIND_REQUEST, "Response": KIND_RESPONSE, "Feedback": KIND_FEEDBACK,
                 "DelayedResponse": KIND_DELAYED}


def _opt_int(v: object) -> int | None:
    return None if v is None or v is pd.NA or (isinstance(v, float) and v != v) else int(v)  # type: ignore[call-overload]


def build_report_data(
    capture: str,
    findings: Iterable[Mapping[str, Any]] | None = None,
    *,
    kinematics: Kinematics | None = None,
    cell_note: str | None = None,
    problems: Iterable[str] = (),
    config: Any = None,
    cell: Any = None,
    cell_arg: str | None = None,
    spec: Any = None,
    cell_info: Mapping[str, Any] | None = None,
    progress: Any = None,  # analyzer.capture.summary.Progress: the CLI's progress bar
) -> ReportData:
    """Check a capture (file, directory or glob) and assemble the report's data: one pass of the checker gives
    the Session tables and the findings. `findings` (the JSON contract's dicts) replace the checker's own.
    `cell_info`: how the cell model is named (`name`, `digest`, `attached`, `path` of the --cell file)."""
    from analyzer.capture import resolve_capture_paths
    from analyzer.checks.run import check_capture
    from analyzer.protocol.loader import load_spec

    paths = resolve_capture_paths(capture)
    spec = spec or load_spec()
    result = check_capture(paths, spec, config, capture=capture, cell=cell, every=findings is None,
                           progress=progress, modes=True)
    info = dict(cell_info or {})
    if cell is not None and kinematics is None and result.replay is not None:
        from analyzer.report.kinematics import to_report

        kinematics = to_report(result.replay, cell, info.get("name") or cell_arg)
    found = report_findings(result) if findings is None else [dict(f) for f in findings]
    assert result.session is not None
    data = from_session(result.session, capture, found, kinematics=kinematics, cell_note=cell_note,
                        problems=problems, n_paths=len(paths), modes=result.modes or ())
    data.cell_arg = cell_arg
    if cell is not None or info:
        data.cell = cell_reference(capture, info, cell_arg)
        data.cell_arg = data.cell.get("ref")
    return data


def report_findings(result: Any) -> list[dict[str, Any]]:
    """A check result's groups as the report takes them: the JSON contract (with `responsibility`) plus
    `every` occurrence (connection, line, time_ns) when the check kept them (`check_capture(every=True)`)."""
    from analyzer.checks.output import finding_json

    found = []
    for g in result.groups.sorted():
        f = finding_json(g, result.spec)
        if g.every is not None and g.count > 1:
            f["every"] = [(o.connection, o.line, o.time_ns) for o in g.every]
        found.append(f)
    return found


def cell_reference(capture: str, info: Mapping[str, Any], cell_arg: str | None) -> dict[str, Any]:
    """How the report names the cell model: by file name and hash, and as the `--cell` a reproduce command run
    in the capture's own directory needs (none when the capture carries the cell)."""
    import os

    name = str(info.get("name") or (Path(cell_arg).name if cell_arg else "cell.yaml"))
    attached = bool(info.get("attached"))
    ref: str | None = None
    if not attached:
        given = info.get("path") or cell_arg
        ref = name
        if given:
            home = Path(capture).resolve().parent if not any(c in capture for c in "*?[") else None
            p = Path(str(given)).resolve()
            if home is not None and home in p.parents:
                ref = Path(os.path.relpath(p, home)).as_posix()
    return {"name": name, "digest": str(info.get("digest") or ""), "attached": attached, "ref": ref}


def from_session(
    session: Session,
    capture: str,
    findings: list[dict[str, Any]],
    *,
    kinematics: Kinematics | None = None,
    cell_note: str | None = None,
    problems: Iterable[str] = (),
    n_paths: int = 1,
    modes: Sequence[tuple[int, str | None]] = (),
) -> ReportData:
    """The adapter from the checker's Session tables (lines, links, connections) to ReportData. `modes`: the
    mode changes the checker's RP3xx tracker followed (`CheckResult.modes`; None: not known)."""
    lf = session.lines
    n = len(lf)
    conn = lf["connection"].astype("int64").to_numpy().tolist()
    direc = lf["direction"].astype(object).to_numpy().tolist()
    index = lf["index"].astype("int64").to_numpy().tolist()
    times = lf["time_ns"].astype("int64").to_numpy().tolist()
    texts = lf["text"].astype(object).to_numpy().tolist()
    kind = [_KIND_BY_NAME.get(k, KIND_OTHER) for k in lf["kind"].astype(object).to_numpy().tolist()]
    seq = lf["seq"].fillna(-1).astype("int64").to_numpy().tolist()
    related = [-1] * n
    row_of: dict[tuple[int, int], int] = {}  # (connection, index) -> row, one dict per direction
    ctl_row: dict[tuple[int, int], int] = {}
    for r in range(n):
        (row_of if direc[r] == "client" else ctl_row)[(conn[r], index[r])] = r
    lines = Lines(conn, direc, index, times, texts, related, kind, seq)

    moves: list[Move] = []
    lk = session.links
    if len(lk):
        cols = {c: lk[c].astype(object).where(lk[c].notna(), None).to_numpy().tolist() for c in (
            "connection", "request_line", "topic", "id", "response_line", "response_ns", "response_code", "seq",
            "delayed_line", "delayed_code", "feedback_lines")}
        for i in range(len(lk)):
            c = int(cols["connection"][i])
            req = row_of.get((c, int(cols["request_line"][i])), -1)
            replies = [cols["response_line"][i], cols["delayed_line"][i], *(() if cols["feedback_lines"][i] is None else cols["feedback_lines"][i])]
            rows = [ctl_row.get((c, int(x)), -1) for x in replies if x is not None]
            for rr in rows:
                if rr >= 0:
                    related[rr] = req
            topic = str(cols["topic"][i] or "")
            resp_ns = cols["response_ns"][i]
            if resp_ns is None or topic not in MOVE_TOPICS:  # the canonical command name (else as written)
                continue
            rm = _ROBOT.search(texts[req]) if req >= 0 else None
            s = cols["seq"][i]
            if s is None:
                end: int | None = int(resp_ns)
                code = cols["response_code"][i]
                mcode = int(code) if code is not None else None
            else:
                dl = cols["delayed_line"][i]
                drow = ctl_row.get((c, int(dl)), -1) if dl is not None else -1
                end = times[drow] if drow >= 0 else None
                dc = cols["delayed_code"][i]
                mcode = int(dc) if dc is not None else None
            ident = cols["id"][i]
            moves.append(Move(rm.group(1) if rm else "?", None if s is None else int(s), topic, c, int(resp_ns),
                              end, mcode, req, None if ident is None else str(ident)))
    moves.sort(key=lambda m: m.start_ns)

    connections = []
    for rec in session.connections.to_dict("records"):
        connections.append(Connection(int(rec["connection"]), str(rec["client"]), str(rec["upstream"]),
                                      _opt_int(rec["opened_ns"]), _opt_int(rec["closed_ns"]),
                                      rec["closed_by"] or None, rec["reason"] or rec["errors"] or None))
    start = min([*times[:1], *(c.opened_ns for c in connections if c.opened_ns)], default=0)
    stop = max([*times[-1:], *(c.closed_ns for c in connections if c.closed_ns)], default=0)
    data = ReportData(
        capture=Path(capture).name if n_paths == 1 else capture,
        capture_arg=capture,
        meta=dict(session.metadata[0]) if session.metadata else {},
        findings=findings,
        lines=lines,
        connections=connections,
        moves=moves,
        modes=mode_intervals([(t, m or "UNKNOWN") for t, m in modes], start, stop),
        kinematics=kinematics,
        rules=rules_table(),
        problems=[*session.report.problems, *problems],
        responsibilities=responsibilities_table(),
    )
    if cell_note is not None:
        data.cell_note = cell_note
    for f in findings:  # saved findings from before the field existed: the catalog says
        if not f.get("responsibility"):
            f["responsibility"] = data.rules.get(str(f.get("code")), {}).get("responsibility")
    attach_rows(data, row_of, ctl_row)
    data.latency, data.slowest = latency_table(session, row_of)
    return data


def latency_table(session: Session, client_rows: Mapping[tuple[int, int], int], slowest: int = 5
                  ) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Per topic and reply kind: count, p50 / p95 / max latency (ms) and the slowest request's row; and the
    `slowest` requests overall per kind. From `Session.replies()`: the checker's own pairing."""
    rep = session.replies()
    if not len(rep):
        return [], []
    rep = rep.assign(row=[client_rows.get((int(c), int(i)), -1)
                          for c, i in zip(rep["connection"], rep["request_line"], strict=True)],
                     topic=rep["topic"].fillna("?"))
    rows: list[dict[str, Any]] = []
    for (topic, kind), g in rep.groupby(["topic", "kind"], sort=True, observed=True):
        ms = g["latency_ms"]
        worst = g.iloc[int(ms.to_numpy().argmax())]
        rows.append({"topic": str(topic), "kind": str(kind), "count": len(g), "p50": float(ms.quantile(0.5)),
                     "p95": float(ms.quantile(0.95)), "max": float(ms.max()), "row": int(worst["row"]),
                     "failed": int((g["code"].fillna(0) != 0).sum())})
    rank = {"Response": 0, "DelayedResponse": 1}
    rows.sort(key=lambda r: (rank.get(r["kind"], 2), -r["p95"], r["topic"]))
    top: list[dict[str, Any]] = []
    for kind in ("Response", "DelayedResponse"):
        mine = rep[rep["kind"] == kind].nlargest(slowest, "latency_ms")
        for rec in mine.to_dict("records"):
            top.append({"topic": str(rec["topic"]), "kind": kind, "ms": float(rec["latency_ms"]),
                        "connection": int(rec["connection"]), "line": int(rec["request_line"]),
                        "row": int(rec["row"]), "time_ns": int(rec["request_time"].value),
                        "code": _opt_int(rec["code"])})
    return rows, top


def mode_intervals(points: Sequence[tuple[int, str]], start: int, stop: int) -> list[ModeInterval]:
    """Mode change points (time, mode) -> contiguous intervals; before the first evidence the mode is UNKNOWN."""
    out: list[ModeInterval] = []
    cur, since = "UNKNOWN", start
    for t, m in sorted(points):
        if m == cur:
            continue
        if t > since:
            out.append(ModeInterval(since, t, cur))
        elif out and cur == "UNKNOWN":
            pass
        cur, since = m, t
    if stop >= since:
        out.append(ModeInterval(since, stop, cur))
    return [iv for iv in out if not (iv.mode == "UNKNOWN" and iv.end_ns <= iv.start_ns)]


def attach_rows(data: ReportData, client_rows: Mapping[tuple[int, int], int],
                controller_rows: Mapping[tuple[int, int], int]) -> None:
    """Give each finding a `row` (its line in the table, -1: none) and a `robot` where its request names one."""
    L = data.lines
    for f in data.findings:
        c, d, i = f.get("connection"), f.get("direction"), f.get("line")
        rows = client_rows if d == "client" else controller_rows
        r = rows.get((c, i), -1) if isinstance(c, int) and isinstance(i, int) and d else -1
        f["row"] = r
        every = f.pop("every", None)
        if every:  # each occurrence of a group: (time, row) for the timeline
            f["occ"] = [(t, rows.get((oc, ol), -1) if isinstance(oc, int) and isinstance(ol, int) and d else -1)
                        for oc, ol, t in every if isinstance(t, int)]
        if f.get("robot") or r < 0:
            continue
        req = r if L.kind[r] == KIND_REQUEST else L.related[r]
        m = _ROBOT.search(L.text[req]) if req >= 0 else None
        if m:
            f["robot"] = m.group(1)
