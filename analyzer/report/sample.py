"""Scripted captures for the report's tests and benchmark: a small realistic session, a hostile one, a big one.

A script is a list of (connection, direction, text) steps; each step is stamped `step_ns` after the previous one.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

from analyzer.capture import (
    CaptureWriter,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
)
from analyzer.protocol.framer import Line, Terminator

T0 = 1_718_000_000_000_000_000  # 2024-06-10T06:13:20Z
CONTROLLER = "192.168.10.2:9000"

Step = tuple[int, str, str]  # connection, "client" | "controller", text

SESSION: list[Step] = [
    (1, "client", "{topic: GetMode, id: 1}"),
    (1, "controller", "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"),
    (1, "client", "{topic: LoadProject, id: 2, data: {project_name: cell_a}}"),
    (1, "controller", "{topic: LoadProject, type: Response, id: 2, data: {seq: 1}}"),
    (1, "controller", "{topic: LoadProject, type: DelayedResponse, id: 2, data: {seq: 1}}"),
    (1, "client", "{topic: EnterOperationMode, id: 3}"),
    (1, "controller", "{topic: EnterOperationMode, type: Response, id: 3, data: {seq: 2}}"),
    (1, "controller", "{topic: EnterOperationMode, type: DelayedResponse, id: 3, data: {seq: 2}}"),
    (1, "client", "{topic: Move, id: 4, data: {robot_name: robot1, target: home, move_type: roadmap, speed: 0.5}}"),
    (1, "controller", "{topic: Move, type: Response, id: 4, data: {seq: 3}}"),
    (2, "client", "{topic: SetResponseType, data: {response_type: CSV}}"),
    (2, "controller", "SetResponseType,0"),
    (1, "controller", "{topic: Move, type: Feedback, id: 4, data: {seq: 3}}"),
    (1, "controller", "{topic: Move, type: DelayedResponse, id: 4, data: {seq: 3}}"),
    (1, "client", "{topic: Move, id: 5, data: {robot_name: robot1, target: pick, collision_check: maybe}}"),
    (1, "controller", "{topic: Move, type: Response, id: 5, error: {code: 1002, msg: INVALID_ARGUMENT}}"),
    (2, "client", "{topic: Move, data: {robot_name: robot2, config: [0, 10, 20, 0, 90, 0], speed: 0.3}}"),
    (2, "controller", "Move,0,4"),
    (1, "client", "{topic: Move, id: 6, data: {robot_name: robot1, target: pick, speed: 0.8}}"),
    (1, "controller", "{topic: Move, type: Response, id: 6, data: {seq: 5}}"),
    (2, "controller", "MoveResult,0,4"),
    (1, "controller", "{topic: Move, type: DelayedResponse, id: 6, error: {code: 3002, msg: PLANNING_FAILED}, data: {seq: 5}}"),
    (1, "client", "{topic: GetMode, id: 7}\n"),
    (1, "controller", "{topic: GetMode, type: Response, id: 7, data: {mode: OPERATION}}"),
    (1, "client", "{topic: Move, id: 8, data: {robot_name: robot2, target: place}}"),
    (1, "controller", "{topic: Move, type: Response, id: 8, data: {seq: 6}}"),
]


def session_findings() -> list[dict[str, object]]:
    """Findings a checker would give for SESSION (hand-written until the checker lands)."""
    def at(n: int) -> int:
        return T0 + 1_000_000 + n * 50_000_000

    return [
        {"rule": "invalid-boolean", "code": "RP113", "severity": "error", "connection": 1, "line": 5,
         "direction": "client", "time_ns": at(15), "topic": "Move", "id": "5",
         "message": "collision_check: 'maybe' is not a boolean (accepted: true/false, yes/no, on/off, 1/0)",
         "evidence": "{topic: Move, id: 5, data: {robot_name: robot1, target: pick, collision_check: maybe}}",
         "confidence": "documented"},
        {"rule": "missing-delayed-response", "code": "RP205", "severity": "error", "connection": 1, "line": 13,
         "direction": "controller", "time_ns": at(26), "topic": "Move", "id": "8",
         "message": "Response announced seq 6; no DelayedResponse with seq 6 followed before the capture ended",
         "evidence": "{topic: Move, type: Response, id: 8, data: {seq: 6}}", "confidence": "documented"},
        {"rule": "missing-crlf", "code": "RP101", "severity": "warning", "connection": 1, "line": 7,
         "direction": "client", "time_ns": at(23), "topic": "GetMode", "id": "7",
         "message": "line ends in LF only; the controller frames requests on CR LF", "evidence": "",
         "confidence": "documented"},
        {"rule": "request-failed", "code": "RP212", "severity": "info", "connection": 1, "line": 11,
         "direction": "controller", "time_ns": at(22), "topic": "Move", "id": "6",
         "message": "Move (seq 5) failed with 3002 PLANNING_FAILED", "evidence": "", "confidence": "inferred"},
        {"rule": "request-failed", "code": "RP212", "severity": "info", "connection": 1, "line": 9,
         "direction": "controller", "time_ns": at(16), "topic": "Move", "id": "5",
         "message": "Move refused with 1002 INVALID_ARGUMENT", "evidence": "", "confidence": "inferred"},
    ]


XSS = '</script><script>alert("xss1")</script>'
XSS_ATTR = '"><img src=x onerror=alert("xss2")>'
XSS_SESSION: list[Step] = [
    (1, "client", "{topic: Move, id: '" + XSS_ATTR + "', data: {robot_name: '<b>bold</b>', target: x}}"),
    (1, "controller", "{topic: Move, type: Response, id: '" + XSS_ATTR + "', data: {seq: 1}}"),
    (1, "client", XSS),
    (1, "controller", "<!-- " + XSS + " -->"),
    (1, "client", "<svg onload=alert('xss3')>"),
    (1, "controller", "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 1}}"),
]


def xss_findings() -> list[dict[str, object]]:
    return [
        {"rule": "not-inline-yaml", "code": "RP103", "severity": "error", "connection": 1, "line": 2,
         "direction": "client", "time_ns": T0 + 3 * 50_000_000, "topic": XSS, "id": XSS_ATTR,
         "message": "not a mapping: " + XSS, "evidence": XSS + XSS_ATTR, "confidence": "documented",
         "robot": XSS_ATTR},
        {"rule": "malformed-response", "code": "RP210", "severity": "error", "connection": 1, "line": 2,
         "direction": "controller", "time_ns": T0 + 4 * 50_000_000, "topic": "", "id": "",
         "message": "<!-- " + XSS_ATTR, "evidence": "<!--", "confidence": "documented"},
    ]


def write_script(path: Path | str, script: Sequence[Step], *, step_ns: int = 50_000_000,
                 clients: dict[int, str] | None = None, metadata: dict[str, str] | None = None,
                 close: bool = True) -> Path:
    """Write a capture of `script`: connection opens, then the lines, then the closes."""
    path = Path(path)
    meta = {"listen": "0.0.0.0:9000", "upstream": CONTROLLER, **(metadata or {})}
    w = CaptureWriter(path, meta, queue_size=4_000_000, queue_bytes=2 * 1024**3)
    conns = sorted({c for c, _, _ in script})
    clients = clients or {}
    index: dict[tuple[int, str], int] = {}
    t = T0
    for c in conns:
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.OPEN, clients.get(c, f"10.0.0.{20 + c}:5{c:04d}"),
                                 CONTROLLER))
    t += 1_000_000
    for c, d, text in script:
        t += step_ns
        k = (c, d)
        index[k] = index.get(k, 0) + 1
        term = Terminator.LF if text.endswith("\n") else Terminator.CRLF
        data = text.rstrip("\n").encode("latin-1")
        w.submit(LineRecord(c, Direction(d), t, Line(index[k], data, term, oversize=len(data) >= 2048)))
    if close:
        for c in conns:
            t += step_ns
            w.submit(ConnectionEvent(c, t, ConnectionEventKind.CLOSE, clients.get(c, f"10.0.0.{20 + c}:5{c:04d}"),
                                     CONTROLLER, ClosedBy.CLIENT, "eof"))
    w.close()
    if w.error:
        raise RuntimeError(w.error)
    return path


def big_script(n_lines: int, connections: int = 4) -> Iterable[Step]:
    """About n_lines lines of a busy production session: moves on two robots per connection, queries, faults."""
    seq = 0
    made = 0
    rid = 0
    while made < n_lines:
        c = 1 + (rid % connections)
        rid += 1
        robot = f"robot{1 + (rid // connections) % 2}_{c}"
        seq += 1
        if rid % 7 == 0:
            yield c, "client", f"{{topic: GetJointConfiguration, id: {rid}, data: {{robot_name: {robot}}}}}"
            yield c, "controller", (f"{{topic: GetJointConfiguration, type: Response, id: {rid}, "
                                    f"data: {{config: [0.1, -20.5, 35.25, 0, 90.0, {rid % 360}]}}}}")
            made += 2
            continue
        yield c, "client", (f"{{topic: Move, id: {rid}, data: {{robot_name: {robot}, target: t{rid % 40}, "
                            f"move_type: roadmap, speed: 0.{1 + rid % 9}}}}}")
        yield c, "controller", f"{{topic: Move, type: Response, id: {rid}, data: {{seq: {seq}}}}}"
        yield c, "controller", f"{{topic: Move, type: Feedback, id: {rid}, data: {{seq: {seq}}}}}"
        code = "" if rid % 97 else ", error: {code: 3002, msg: PLANNING_FAILED}"
        yield c, "controller", f"{{topic: Move, type: DelayedResponse, id: {rid}{code}, data: {{seq: {seq}}}}}"
        made += 4
