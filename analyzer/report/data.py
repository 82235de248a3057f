"""What the HTML report shows, as plain typed data: the renderer's only input.

How this works: `ReportData` is built once from a capture (`build_report_data`) and handed to
`analyzer.report.render.render_report`, which never reads a file or parses a line itself. Findings are the dicts
of the `check --format json` contract. The lines table is columnar (one list per column) so a 1,000,000-line
capture costs a few lists, not a million objects.

Until the checker's `Session` lands, `build_report_data` does its own small pass over the capture: it pairs
requests with their replies (FIFO per connection for the immediate Response, `seq` for Feedback and
DelayedResponse), derives move bars and mode intervals from them, and notes each line's related request. This
pass only *links* lines for display; it never decides what is wrong (that is the checker's job: findings come in).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from analyzer.protocol.messages import ParseError, ReplyKind, Request
from analyzer.protocol.parse import decode, parse_reply, parse_request

# kind of each line, as embedded in the report (keep in sync with KIND_LABELS in report.js)
KIND_REQUEST, KIND_RESPONSE, KIND_FEEDBACK, KIND_DELAYED, KIND_OTHER = 0, 1, 2, 3, 4
_KIND = {ReplyKind.RESPONSE: KIND_RESPONSE, ReplyKind.FEEDBACK: KIND_FEEDBACK, ReplyKind.DELAYED: KIND_DELAYED}
MOVE_TOPICS = frozenset({"move", "combinedmove", "jog", "movepreset"})
_MODE_AFTER = {"enteroperationmode": "OPERATION", "enterconfigurationmode": "CONFIG"}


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


@dataclass(frozen=True, slots=True)
class JointSeries:
    name: str
    lower: float
    upper: float
    values: Sequence[float]  # one per MoveKinematics.times_ns entry


@dataclass(frozen=True, slots=True)
class CollisionSnapshot:
    """The robot and what it hits at one instant, already projected to 2D (millimetres in the view plane).

    `segments` are robot links (x1, y1, x2, y2); `boxes` obstacles (x, y, width, height); `contact` the point of
    contact or closest approach, if known.
    """

    time_ns: int
    label: str
    segments: Sequence[tuple[float, float, float, float]]
    boxes: Sequence[tuple[float, float, float, float]]
    contact: tuple[float, float] | None = None
    view: str = "XZ"


@dataclass(frozen=True, slots=True)
class MoveKinematics:
    robot: str
    seq: int | None
    connection: int
    times_ns: Sequence[int]
    joints: Sequence[JointSeries]
    clearance: Sequence[float] | None = None  # minimum distance (mm) per time
    margin: float | None = None
    collisions: Sequence[CollisionSnapshot] = ()
    label: str = ""


@dataclass(frozen=True, slots=True)
class Kinematics:
    cell: str
    moves: Sequence[MoveKinematics]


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
    checked: bool = True  # False: findings were not computed (no checker), so no verdict can be given
    cell_note: str = "no cell model given (use --cell)"


# ------------------------------------------------------------------------------------------------ building


def rules_table() -> dict[str, dict[str, str]]:
    from analyzer.protocol.spec import load_spec

    out: dict[str, dict[str, str]] = {}
    for r in load_spec().catalog.rules:
        out[r.code] = {"symbol": r.symbol, "severity": r.severity.label, "rationale": r.rationale,
                       "section": r.section}
    return out


def _str(v: object) -> str | None:
    return v if isinstance(v, str) else None


def _robot_of(req: Request) -> str | None:
    args = req.args
    name = _str(args.get("robot_name"))
    if name:
        return name
    names = args.get("robot_names")
    if isinstance(names, list) and names:
        return ",".join(n for n in names if isinstance(n, str))
    return None


@dataclass(slots=True)
class _Pending:
    row: int
    topic: str
    robot: str | None
    id: str | None


@dataclass(slots=True)
class _Delayed:
    req: _Pending
    start_ns: int
    connection: int


def build_report_data(
    capture: str,
    findings: Iterable[Mapping[str, Any]] = (),
    *,
    checked: bool = True,
    kinematics: Kinematics | None = None,
    cell_note: str | None = None,
    problems: Iterable[str] = (),
) -> ReportData:
    """Read a capture (file, directory or glob) and assemble the report's data around the given findings."""
    from analyzer.capture import (
        ConnectionEvent,
        ConnectionEventKind,
        GapRecord,
        LineRecord,
        ReadReport,
        read_metadata,
        read_records,
        resolve_capture_paths,
    )

    paths = resolve_capture_paths(capture)
    metas = read_metadata(paths)
    meta = dict(metas[0]) if metas else {}
    report = ReadReport()
    lines = Lines()
    conns: dict[int, dict[str, Any]] = {}
    gaps: list[dict[str, Any]] = []
    outstanding: dict[int, deque[_Pending]] = {}
    by_seq: dict[int, _Delayed] = {}
    moves: list[Move] = []
    mode_points: list[tuple[int, str]] = []
    pieces: dict[tuple[int, str, int], int] = {}  # an oversize line's pieces become one row

    for rec in read_records(paths, report):
        if isinstance(rec, LineRecord):
            ln = rec.line
            d = rec.direction.value
            if not ln.complete or ln.offset:
                key = (rec.connection, d, ln.index)
                row = pieces.get(key)
                if row is not None:
                    if len(lines.text[row]) < 4096:
                        lines.text[row] += ln.data.decode("latin-1")[:4096]
                    if ln.complete:
                        del pieces[key]
                    continue
                row = lines.append(rec.connection, d, ln.index, rec.time_ns, ln.data.decode("latin-1")[:4096])
                if not ln.complete:
                    pieces[key] = row
                continue
            text = ln.data.decode("latin-1")
            if d == "client":
                row = lines.append(rec.connection, d, ln.index, rec.time_ns, text)
                parsed = parse_request(decode(ln.data)) if len(ln.data) < 2048 else None
                if isinstance(parsed, Request):
                    lines.kind[row] = KIND_REQUEST
                    topic = parsed.topic_str or ""
                    pid = parsed.id
                    outstanding.setdefault(rec.connection, deque()).append(
                        _Pending(row, topic, _robot_of(parsed), pid if isinstance(pid, str) else None))
                continue
            row = lines.append(rec.connection, d, ln.index, rec.time_ns, text)
            reply = parse_reply(decode(ln.data))
            if isinstance(reply, ParseError):
                continue
            lines.kind[row] = _KIND[reply.kind]
            seq = reply.seq
            if seq is None and reply.fields and reply.fields[0].isdigit():  # CSV without a spec: first field
                seq = int(reply.fields[0])
            lines.seq[row] = -1 if seq is None else seq
            if reply.kind is ReplyKind.RESPONSE:
                q = outstanding.get(rec.connection)
                if not q:
                    continue
                req = q.popleft()
                lines.related[row] = req.row
                low = req.topic.lower()
                if low == "getmode" and reply.code == 0:
                    m = _str(reply.data.get("mode")) or (reply.fields[0] if reply.fields else None)
                    if m:
                        mode_points.append((rec.time_ns, m.upper()))
                if seq is not None and reply.code == 0:
                    by_seq[seq] = _Delayed(req, rec.time_ns, rec.connection)
                else:
                    if low in _MODE_AFTER and reply.code == 0:
                        mode_points.append((rec.time_ns, _MODE_AFTER[low]))
                    if low in MOVE_TOPICS:
                        moves.append(Move(req.robot or "?", seq, req.topic, rec.connection, rec.time_ns,
                                          rec.time_ns, reply.code, req.row, req.id))
            else:
                pend = by_seq.get(seq) if seq is not None else None
                if pend is None:
                    continue
                lines.related[row] = pend.req.row
                if reply.kind is ReplyKind.DELAYED:
                    del by_seq[seq]  # type: ignore[arg-type]
                    low = pend.req.topic.lower()
                    if low in _MODE_AFTER and reply.code == 0:
                        mode_points.append((rec.time_ns, _MODE_AFTER[low]))
                    if low in MOVE_TOPICS:
                        moves.append(Move(pend.req.robot or "?", seq, pend.req.topic, pend.connection,
                                          pend.start_ns, rec.time_ns, reply.code, pend.req.row, pend.req.id))
        elif isinstance(rec, ConnectionEvent):
            c = conns.setdefault(rec.connection, {"client": rec.client, "upstream": rec.upstream,
                                                  "opened": None, "closed": None, "by": None, "reason": None})
            if rec.kind is ConnectionEventKind.OPEN:
                c["opened"] = rec.time_ns
            elif rec.kind is ConnectionEventKind.CLOSE:
                c["closed"] = rec.time_ns
                c["by"] = rec.closed_by.value if rec.closed_by else None
                c["reason"] = rec.reason
            elif rec.kind in (ConnectionEventKind.REFUSED, ConnectionEventKind.REJECTED):
                c["opened"] = c["opened"] or rec.time_ns
                c["closed"] = rec.time_ns
                c["reason"] = rec.kind.value
            elif c["reason"] is None:
                c["reason"] = rec.reason
        elif isinstance(rec, GapRecord):
            gaps.append({"connection": rec.connection, "direction": rec.direction.value if rec.direction else None,
                         "time_ns": rec.time_ns, "lines_lost": rec.lines_lost, "bytes_lost": rec.bytes_lost,
                         "reason": rec.reason})

    # moves announced but never finished: open bars to the end of the capture
    end = lines.time_ns[-1] if lines.time_ns else 0
    for seq, pend in by_seq.items():
        if pend.req.topic.lower() in MOVE_TOPICS:
            moves.append(Move(pend.req.robot or "?", seq, pend.req.topic, pend.connection, pend.start_ns, None,
                              None, pend.req.row, pend.req.id))
    moves.sort(key=lambda m: m.start_ns)

    connections = [Connection(k, v["client"], v["upstream"], v["opened"], v["closed"], v["by"], v["reason"])
                   for k, v in sorted(conns.items())]
    start = min([*lines.time_ns[:1], *(c.opened_ns for c in connections if c.opened_ns)], default=0)
    stop = max([end, *(c.closed_ns for c in connections if c.closed_ns)], default=0)
    data = ReportData(
        capture=Path(capture).name if len(paths) == 1 else capture,
        capture_arg=capture,
        meta=meta,
        findings=[dict(f) for f in findings],
        lines=lines,
        connections=connections,
        moves=moves,
        modes=mode_intervals(mode_points, start, stop),
        kinematics=kinematics,
        rules=rules_table(),
        problems=[*report.problems, *problems],
        gaps=gaps,
        checked=checked,
    )
    if cell_note is not None:
        data.cell_note = cell_note
    attach_robots(data)
    return data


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


def attach_robots(data: ReportData) -> None:
    """Give each finding a `row` (its line in the table, -1 if not found) and a `robot` where a request names one."""
    want: dict[tuple[int, str, int], list[dict[str, Any]]] = {}
    for f in data.findings:
        f.setdefault("row", -1)
        c, d, i = f.get("connection"), f.get("direction"), f.get("line")
        if isinstance(c, int) and isinstance(d, str) and isinstance(i, int):
            want.setdefault((c, d, i), []).append(f)
    if not want:
        return
    L = data.lines
    for r in range(len(L)):
        key = (L.connection[r], L.direction[r], L.index[r])
        fs = want.get(key)
        if fs is None:
            continue
        for f in fs:
            f["row"] = r
    robot_by_row: dict[int, str] = {m.request_row: m.robot for m in data.moves if m.request_row >= 0}
    for f in data.findings:
        if f.get("robot"):
            continue
        r = f["row"]
        if r < 0:
            continue
        req = r if L.kind[r] == KIND_REQUEST else L.related[r]
        robot = robot_by_row.get(req) if req >= 0 else None
        if robot is None and req >= 0:
            parsed = parse_request(decode(L.text[req].encode("latin-1")))
            if isinstance(parsed, Request):
                robot = _robot_of(parsed)
        if robot:
            f["robot"] = robot
