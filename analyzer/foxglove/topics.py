"""The conversation channels shared by the export and the live server: lines, findings, mode, robot state.

Topics (docs/foxglove.md says what each is for):

- `/rapidplan/log` (foxglove.Log): every line of every connection and direction, in capture order, plus the
  connection events and recording gaps. `name` says where a line belongs ("#1 client", "#1 controller", so the
  Log panel's name filter picks one connection or direction); `file`/`line` are that place and the 1-based line
  index, as the findings quote them.
- `/rapidplan/findings` (foxglove.Log): one message per finding at its time, WARNING/ERROR (INFO for the
  informational rules), with code, symbol and the line it points at.
- `/rapidplan/mode` (JSON `rapidplan.Mode`): the controller mode the RP3xx tracker follows, on each change.
- `/rapidplan/robots/<robot>` (JSON `rapidplan.RobotState`): active / connected / control / preset per robot.

Log messages carry the capture's own time; `log_time` is the same time, kept from going back per channel (a
capture's records are in arrival order, which two connections can interleave a few microseconds out of order).
"""

from __future__ import annotations

from typing import Any

import foxglove
from foxglove.channels import LogChannel
from foxglove.messages import Log, LogLevel, Timestamp
from orjson import dumps

from analyzer.checks.finding import Finding
from analyzer.checks.modes import TrackedState, robot_rows
from analyzer.protocol.messages import Mode
from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind, Direction, GapRecord, LineRecord
from analyzer.protocol.spec import Severity

TOPIC_LOG = "/rapidplan/log"
TOPIC_FINDINGS = "/rapidplan/findings"
TOPIC_MODE = "/rapidplan/mode"
TOPIC_ROBOTS = "/rapidplan/robots/"  # + robot name

_NAME = {Direction.CLIENT: "client", Direction.CONTROLLER: "controller"}
_LEVEL = {Severity.ERROR: LogLevel.Error, Severity.WARNING: LogLevel.Warning, Severity.INFO: LogLevel.Info}
# Plot draws numbers: the mode's position in the protocol's own Mode enum, -1 while it is unknown.
MODE_VALUES = {m.value: i for i, m in enumerate(Mode)}
UNKNOWN = "UNKNOWN"

MODE_SCHEMA: dict[str, Any] = {
    "title": "rapidplan.Mode",
    "description": "The controller mode as the RP3xx rules follow it (GetMode replies and completed transitions)."
    " UNKNOWN until the capture shows it, and while a mode change waits for its DelayedResponse.",
    "type": "object",
    "properties": {
        "mode": {"type": "string", "enum": [*MODE_VALUES, UNKNOWN]},
        "value": {"type": "integer", "description": "index of the mode (" + ", ".join(
            f"{m}={i}" for m, i in MODE_VALUES.items()) + "), -1 unknown: for the Plot panel"},
    },
    "required": ["mode", "value"],
    "additionalProperties": False,
}

ROBOT_SCHEMA: dict[str, Any] = {
    "title": "rapidplan.RobotState",
    "description": "One robot's state words as the RP3xx rules follow them. known=false: no LoadProject seen"
    " yet, so the words are the tracker's optimistic defaults, not facts.",
    "type": "object",
    "properties": {
        "robot": {"type": "string"},
        "active": {"type": "boolean"},
        "connected": {"type": "boolean"},
        "control": {"type": "boolean"},
        "preset": {"type": ["string", "null"]},
        "known": {"type": "boolean"},
    },
    "required": ["robot", "active", "connected", "control", "preset", "known"],
    "additionalProperties": False,
}


def timestamp(time_ns: int) -> Timestamp:
    return Timestamp(time_ns // 1_000_000_000, time_ns % 1_000_000_000)


def where(connection: int | None, direction: str | None) -> str:
    """The `name`/`file` of a line's place: "#1 client"."""
    if connection is None:
        return "capture"
    return f"#{connection} {direction}" if direction else f"#{connection}"


_WHERE: dict[tuple[int, Direction], str] = {}


def line_log(r: LineRecord) -> Log:
    line = r.line
    text = line.data.decode("latin-1")
    if not line.complete:
        text += " …"
    w = _WHERE.get((r.connection, r.direction))
    if w is None:
        w = _WHERE[(r.connection, r.direction)] = f"#{r.connection} {_NAME[r.direction]}"
        if len(_WHERE) > 100_000:
            _WHERE.clear()
    t = r.time_ns
    return Log(timestamp=Timestamp(t // 1_000_000_000, t % 1_000_000_000), level=LogLevel.Info, message=text,
               name=w, file=w, line=line.index)


def event_log(e: ConnectionEvent) -> Log:
    ok = e.kind in (ConnectionEventKind.OPEN, ConnectionEventKind.CLOSE)
    text = f"connection {e.kind.value} client={e.client} upstream={e.upstream}"
    if e.closed_by:
        text += f" closed_by={e.closed_by.value}"
    if e.reason:
        text += f" reason={e.reason}"
    w = f"#{e.connection}"
    return Log(timestamp=timestamp(e.time_ns), level=LogLevel.Info if ok else LogLevel.Warning, message=text,
               name=w, file=w)


def gap_log(g: GapRecord) -> Log:
    w = where(g.connection, g.direction.value if g.direction else None)
    return Log(timestamp=timestamp(g.time_ns), level=LogLevel.Error, name=w, file=w,
               message=f"GAP: {g.lines_lost} lines / {g.bytes_lost} bytes not recorded ({g.reason})")


def finding_log(f: Finding, time_ns: int) -> Log:
    w = where(f.connection, f.direction)
    at = f" [{w} line {f.line}]" if f.line is not None else ""
    evidence = f" {f.evidence}" if f.evidence else ""
    return Log(timestamp=timestamp(time_ns), level=_LEVEL[f.severity], name=f"{f.code} {f.rule}", file=w,
               line=f.line or 0, message=f"{f.code} {f.rule} [{f.severity.label}]{at}: {f.message}{evidence}")


def mode_message(mode: str | None) -> dict[str, Any]:
    m = mode or UNKNOWN
    return {"mode": m, "value": MODE_VALUES.get(m, -1)}


class Conversation:
    """The conversation channels on one foxglove.Context, with per-channel time kept from going back."""

    def __init__(self, context: foxglove.Context) -> None:
        self.context = context
        self.log = LogChannel(TOPIC_LOG, context=context)
        self.findings = LogChannel(TOPIC_FINDINGS, context=context)
        self.mode = foxglove.Channel(TOPIC_MODE, schema=MODE_SCHEMA, message_encoding="json", context=context)
        self.robots: dict[str, foxglove.Channel] = {}
        self._last: dict[int, int] = {}
        self._mode: object = None
        self._last_log = 0
        self._state: TrackedState | None = None
        self._robot_msgs: dict[str, dict[str, Any]] = {}
        self.messages = 0

    def _time(self, key: int, t: int) -> int:
        last = self._last.get(key, 0)
        if t < last:
            return last
        self._last[key] = t
        return t

    def record(self, r: LineRecord | ConnectionEvent | GapRecord) -> None:
        t = type(r)
        if t is LineRecord:
            msg = line_log(r)  # type: ignore[arg-type]
        elif t is ConnectionEvent:
            msg = event_log(r)  # type: ignore[arg-type]
        else:
            msg = gap_log(r)  # type: ignore[arg-type]
        when = r.time_ns
        if when < self._last_log:
            when = self._last_log
        self._last_log = when
        self.log.log(msg, log_time=when)
        self.messages += 1

    def finding(self, f: Finding, time_ns: int) -> None:
        self.findings.log(finding_log(f, time_ns), log_time=self._time(2, time_ns))
        self.messages += 1

    def state(self, state: TrackedState | None, time_ns: int) -> None:
        """Publish the mode and each robot's state where they changed."""
        if state is None or state is self._state:
            return
        self._state = state
        if state.mode != self._mode:
            self._mode = state.mode
            self.mode.log(dumps(mode_message(state.mode)), log_time=self._time(3, time_ns))
            self.messages += 1
        if state.robots:
            self.robot_rows(robot_rows(state), time_ns)

    def robot_rows(self, rows: dict[str, dict[str, Any]], time_ns: int, again: bool = False) -> None:
        """Publish each robot's row where it changed (checks.modes.robot_rows); `again`: every row."""
        for name, msg in rows.items():
            if self._robot_msgs.get(name) == msg and not again:
                continue
            self._robot_msgs[name] = msg
            ch = self.robots.get(name)
            if ch is None:
                ch = self.robots[name] = foxglove.Channel(TOPIC_ROBOTS + name, schema=ROBOT_SCHEMA,
                                                          message_encoding="json", context=self.context)
            ch.log(dumps(msg), log_time=self._time(id(ch), time_ns))
            self.messages += 1
