"""The simulated RapidPlan 2.4 controller, sans-IO: request bytes in, timed reply bytes out.

How this works: the server calls `open(conn, peer, now)`, `receive(conn, data, now)`, `close(conn, now)` and
`poll(now)`; each returns the `Outgoing` events (`Send`, `Close`, `Stop`) whose time has come, and
`next_deadline()` says when to poll next. Nothing here reads a clock or touches a socket: `now` is seconds on any
monotonic clock the caller chooses (tests pass a fake one).

A client line goes through the shared protocol core: `LineFramer` (bounded lines), `check_line` (formation rules,
coerced arguments), then `analyzer.protocol.modes.refusal` (mode and state gating, the one transition table), then
the command's handler. Every refusal answers with the code `error_policy` names for its situation. All
replies are scheduled on one timer heap, so a DelayedResponse, a Feedback and a late Response (fault `slow`) are
just entries with a due time; replies to one connection never overtake each other.

Controller-wide state: `api` (modes.ApiState), the persisted per-project store (targets, connections, presets,
object states: "on disk", in memory), the non-persistent session settings (speed limits, interrupt behaviour,
alternate locations, scene modelling; reset by LoadProject/UnloadProject), the robots' joint positions and move
queues, and the global seq counter. Per connection: framer, reply format and units.

The rooms: `base.py` (state, timer heap, reply plumbing), `scene.py` (frame tree, boxes, objects), `motion.py`
(moves, targets, positions) and this module (the request pipeline, project, modes and robot settings); each class
extends the one before, so the handlers (`_h_<Command>`) of all of them are found by name.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from analyzer.cell.units import Units
from analyzer.protocol import modes
from analyzer.protocol.framer import Line, LineFramer
from analyzer.protocol.messages import ReplyFormat, ReplyKind, Request
from analyzer.protocol.spec import CommandSpec
from analyzer.protocol.validate import CheckedRequest, check_line
from analyzer.sim.base import (
    DEFAULT_PRESETS,
    SEQ_WORK_S,
    Accepted,
    Close,
    Conn,
    Ctx,
    Outgoing,
    Refused,
    Send,
    Session,
    Stop,
)
from analyzer.sim.faults import Fault
from analyzer.sim.motion import Motion

log = logging.getLogger("analyzer.sim")

# Formation violation (catalog symbol) -> error_policy situation of the reply.
VIOLATION_SITUATION: Mapping[str, str] = {
    "not-inline-yaml": "not_inline_yaml",
    "missing-topic": "not_inline_yaml",
    "unknown-topic": "unknown_topic",
    "invalid-request-type": "invalid_request_type",
    "invalid-id": "invalid_argument",
    "missing-required-argument": "missing_argument",
    "invalid-argument-value": "invalid_argument",
    "argument-out-of-range": "out_of_range",
    "invalid-string-characters": "invalid_argument",
    "invalid-boolean": "invalid_argument",
    "non-ascii": "invalid_argument",
    "unsupported-move-combination": "unsupported_combination",
}

UNKNOWN_TOPIC = "Unknown"


class ControllerState(Motion):
    """The whole controller; see the module docstring."""

    # --------------------------------------------------------------------------------------- public API

    def open(self, conn_id: int, peer: str | tuple[Any, ...], now: float) -> list[Outgoing]:
        ip = peer if isinstance(peer, str) else str(peer[0])
        fmt, units = self.ip_defaults.get(ip, (None, None))
        default_fmt = ReplyFormat(str(self._conv("default_response_type", "yaml")))
        du = self._conv("default_units", {"length": "mm", "angle": "deg"})
        base_units = Units(str(du.get("length", "mm")), str(du.get("angle", "deg")))
        self.conns[conn_id] = Conn(
            conn_id, ip, LineFramer(self.spec.formation.max_request_bytes.value),
            fmt or default_fmt, replace(units) if units else base_units, now,
        )
        return self.poll(now)

    def close(self, conn_id: int, now: float) -> list[Outgoing]:
        """The peer closed (or the server gave up on) the connection."""
        c = self.conns.pop(conn_id, None)
        if c is not None:
            c.open = False
            if not any(o.ip == c.ip for o in self.conns.values()):
                self.ip_defaults.pop(c.ip, None)  # set_ip_default lasts while the IP keeps a connection open
        return self.poll(now)

    def receive(self, conn_id: int, data: bytes, now: float) -> list[Outgoing]:
        self._run_timers(now)
        c = self.conns.get(conn_id)
        if c is None or not c.open:
            return self.poll(now)
        limit = self.spec.formation.max_request_bytes.value
        for line in c.framer.feed(data):
            if not c.open:
                break
            if line.oversize:
                self._drop_oversize(c, now)
                break
            self._line(c, line, now)
        if c.open and c.framer.buffered >= limit:
            self._drop_oversize(c, now)  # no need to wait for the terminator of a line already too long
        return self.poll(now)

    def inject_fault(self, now: float) -> None:
        """A controller fault (e-stop, drive error): FAULT mode, moves cancelled, control lost."""
        self._run_timers(now)
        self._cancel_all(now)
        self.api = modes.enter_fault(self.api)

    def joints(self, robot: str, now: float) -> list[float]:
        return self._run(robot).position(now)

    # --------------------------------------------------------------------------------------- requests

    def _drop_oversize(self, c: Conn, now: float) -> None:
        log.info("conn %d: request of %d+ bytes dropped, connection closed (request-too-long)", c.id,
                 self.spec.formation.max_request_bytes.value)
        self._emit(max(now, c.last_due), Close(c.id, "request-too-long"))
        c.open = False

    def _line(self, c: Conn, line: Line, now: float) -> None:
        checked = check_line(line, self.spec)
        req = checked.request
        if req is None and not checked.rejected:
            return  # an empty line (ended by CRLF, LF or CR alike): nothing to answer
        req_id = req.id if req is not None and isinstance(req.id, str) else None
        if checked.rejected:
            v = checked.rejecting[0]
            situation = VIOLATION_SITUATION.get(v.rule, "invalid_argument")
            topic = checked.command.name if checked.command else self._echo_topic(req)
            log.info("conn %d: rejected %s: %s (%s)", c.id, topic, v.message, v.rule)
            self._error(c, topic, ReplyKind.RESPONSE, req_id, situation, now)
            return
        cmd = checked.command
        assert cmd is not None and req is not None
        self._command(c, cmd, checked, req_id, now)

    def _echo_topic(self, req: Request | None) -> str:
        t = req.topic_str if req is not None else None
        if t and self.spec.formation.string_pattern.value.match(t):
            return t
        return UNKNOWN_TOPIC

    def _command(self, c: Conn, cmd: CommandSpec, checked: CheckedRequest, req_id: Any, now: float) -> None:
        args = dict(checked.args)
        ctx = Ctx(c, cmd, args, req_id, now)
        situation = modes.refusal(self.api, cmd, args, self.spec)
        if situation is not None and Fault.ACCEPT_IN_WRONG_MODE in self.faults and \
                modes.mode_refusal(self.api.mode, cmd) is not None:
            self._fake_success(ctx)
            return
        if situation is not None:
            log.info("conn %d: refused %s in %s: %s", c.id, cmd.name, self.api.mode.value, situation)
            self._error(c, cmd.name, ReplyKind.RESPONSE, req_id, situation, now)
            return
        handler = getattr(self, "_h_" + cmd.name, None)
        try:
            if cmd.seq.value and cmd.name in self._busy:
                raise Refused("project_load_in_progress" if cmd.name == "LoadProject" else "already_executing")
            result = handler(ctx) if handler is not None else Accepted()
        except Refused as r:
            log.info("conn %d: refused %s: %s", c.id, cmd.name, r.situation)
            self._error(c, cmd.name, ReplyKind.RESPONSE, req_id, r.situation, now)
            return
        if not cmd.seq.value:
            self._apply(cmd.name, args)
            self._reply(c, cmd.name, ReplyKind.RESPONSE, req_id, now, data=result.data)
            if cmd.name == "Shutdown":
                self._shutdown(now)
            return
        seq = self._next_seq()
        self._reply(c, cmd.name, ReplyKind.RESPONSE, req_id, now, data={"seq": seq, **result.data})
        if result.job is not None:
            result.job(seq)
            return
        self._busy.add(cmd.name)
        due = now + result.work / self.speedup

        def done() -> None:
            self._busy.discard(cmd.name)
            try:
                if result.finish is not None:
                    result.finish(due)
            except Refused as r:
                self._error(c, cmd.name, ReplyKind.DELAYED, req_id, r.situation, due)
                return
            self._apply(cmd.name, args)
            self._reply(c, cmd.name, ReplyKind.DELAYED, req_id, due, data={"seq": seq})

        self._at(due, done)

    def _fake_success(self, ctx: Ctx) -> None:
        """Fault accept-in-wrong-mode: code 0 without acting (and a code-0 DelayedResponse for seq commands)."""
        c, cmd = ctx.conn, ctx.cmd
        if cmd.seq.value:
            seq = self._next_seq()
            self._reply(c, cmd.name, ReplyKind.RESPONSE, ctx.id, ctx.now, data={"seq": seq})
            self._reply(c, cmd.name, ReplyKind.DELAYED, ctx.id, ctx.now, data={"seq": seq})
        else:
            self._reply(c, cmd.name, ReplyKind.RESPONSE, ctx.id, ctx.now)

    def _apply(self, name: str, args: Mapping[str, Any]) -> None:
        robots = None
        if name == "LoadProject":
            robots = list(self.projects[str(args["project_name"])].robots)
        self.api = modes.apply_success(self.api, name, args, project_robots=robots)

    def _shutdown(self, now: float) -> None:
        self._cancel_all(now)
        for c in list(self.conns.values()):
            self._emit(max(now, c.last_due), Close(c.id, "controller shut down"))
        self._emit(now, Stop("Shutdown"))
        self.stopped = True

    # --------------------------------------------------------------------------------------- project / modes

    def _h_SetResponseType(self, x: Ctx) -> Accepted:
        fmt = ReplyFormat(str(x.args["response_type"]))
        x.conn.fmt = fmt
        if x.args.get("set_ip_default"):
            old = self.ip_defaults.get(x.conn.ip, (None, None))
            self.ip_defaults[x.conn.ip] = (fmt, old[1])
        return Accepted()

    def _h_SetUnits(self, x: Ctx) -> Accepted:
        u = x.conn.units
        u.length = str(x.args.get("length", u.length))
        u.angle = str(x.args.get("angle", u.angle))
        if x.args.get("set_ip_default"):
            old = self.ip_defaults.get(x.conn.ip, (None, None))
            self.ip_defaults[x.conn.ip] = (old[0], replace(u))
        return Accepted()

    def _h_GetUnits(self, x: Ctx) -> Accepted:
        return Accepted({"length": x.conn.units.length, "angle": x.conn.units.angle})

    def _h_GetMode(self, x: Ctx) -> Accepted:
        return Accepted({"mode": self.api.mode.value})

    def _h_ClearFaults(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_GetLoadedProject(self, x: Ctx) -> Accepted:
        return Accepted({"project_name": self.api.project or ""})

    def _h_LoadProject(self, x: Ctx) -> Accepted:
        name = str(x.args["project_name"])
        if name not in self.projects:
            raise Refused("project_not_found")

        def finish(t: float) -> None:
            self._reset_session()

        return Accepted(work=SEQ_WORK_S["LoadProject"], finish=finish)

    def _h_UnloadProject(self, x: Ctx) -> Accepted:
        self._reset_session()
        return Accepted()

    def _reset_session(self) -> None:
        # the robots stay where they physically are; only the settings of the old project go
        self.session = Session()

    def _h_SetDefaultProject(self, x: Ctx) -> Accepted:
        name = x.args.get("project_name")
        if name is not None and name not in self.projects:
            raise Refused("project_not_found")
        self.default_project = name
        return Accepted()

    def _h_EnterOperationMode(self, x: Ctx) -> Accepted:
        return Accepted(work=SEQ_WORK_S["EnterOperationMode"])

    def _h_EnterConfigurationMode(self, x: Ctx) -> Accepted:
        self._cancel_all(x.now)
        return Accepted()

    def _h_GenerateInterlockData(self, x: Ctx) -> Accepted:
        return Accepted(work=SEQ_WORK_S["GenerateInterlockData"])

    # --------------------------------------------------------------------------------------- robots

    def _h_ActivateRobots(self, x: Ctx) -> Accepted:
        project = x.args.get("project_name")
        if project is not None and project != self.api.project:
            raise Refused("project_not_found")
        for r in x.args["robot_names"]:
            self._robot(r)
        return Accepted()

    def _h_DeactivateRobot(self, x: Ctx) -> Accepted:
        self._cancel_robot(str(x.args["robot_name"]), x.now)
        return Accepted()

    def _h_AcquireControl(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_ReleaseControl(self, x: Ctx) -> Accepted:
        return Accepted()

    def _h_SetMaxLinearSpeed(self, x: Ctx) -> Accepted:
        return self._limit(x, "speed", self.session.max_speed)

    def _h_SetMaxLinearAcceleration(self, x: Ctx) -> Accepted:
        return self._limit(x, "acceleration", self.session.max_accel)

    def _limit(self, x: Ctx, key: str, table: dict[str, float]) -> Accepted:
        robot = str(x.args["robot_name"])
        if x.args.get("reset"):
            table.pop(robot, None)
            return Accepted()
        value = x.args.get(key)
        if value is None:
            raise Refused("missing_argument")
        if value <= 0:
            raise Refused("out_of_range")
        table[robot] = float(value) * x.conn.units.lf
        return Accepted()

    def _h_SetInterruptBehavior(self, x: Ctx) -> Accepted:
        self.session.interrupt[str(x.args["robot_name"])] = (x.args.get("timeout"), x.args.get("complete_move"))
        return Accepted()

    def _h_SetAlternateLocation(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        target = x.args.get("target_name", x.args.get("target"))
        if target is not None:
            self._target(robot, str(target))
        self.session.alternate[robot] = (str(target or ""), str(x.args.get("mode", "0")), x.args.get("timeout"))
        return Accepted()

    def _h_SetRobotPreset(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        self._check_preset(robot, x.args["preset_name"])
        self.project.active_preset[robot] = str(x.args["preset_name"])
        return Accepted()

    def _h_GetRobotPresets(self, x: Ctx) -> Accepted:
        robot = str(x.args["robot_name"])
        self._robot(robot)
        return Accepted({"active_preset": self.project.active_preset[robot], "presets": list(DEFAULT_PRESETS)})


__all__ = ["Close", "ControllerState", "Outgoing", "Send", "Stop"]
