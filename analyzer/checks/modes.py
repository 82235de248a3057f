"""RP3xx modes and state: the controller's mode and robot state as the REPLIES establish it, per checker run.

How this works: one `_Tracker` per checker run (found through the rule's `Context`) follows the conversation on
the `reply` hook. Its state is an `analyzer.protocol.modes.ApiState` -- the one transition table shared with
the simulator; no second table lives here -- in which every fact the capture has not shown yet is *optimistic*:
an unknown project counts as loaded, unknown robots as active, connected and under control, and an unknown mode
is never used (`mode_known` is False until GetMode answers or a transition that fixes the mode succeeds; a
capture may start mid-session). Every fact that turns False does so through the table on a success the capture
shows (LoadProject leaves robots disconnected, ReleaseControl drops control, ...), so a predicted refusal always
rests on something seen. That is what keeps a clean session at zero findings.

At each Response the request is judged against the state *before* its own effect (the controller decides when
it answers; requests of one socket are answered in order, so everything the connection sent earlier and that
took effect at its Response is applied):

- predicted mode refusal and the controller refused      -> RP301 (RP308 when the mode is FAULT)
- predicted mode refusal and the controller answered 0   -> RP302 (and the effect is NOT applied, as the
  simulator's `accept-in-wrong-mode` profile does; a later GetMode resynchronises either way)
- predicted no-project / robot refusal and it was refused -> RP309 / RP304; if it was accepted, the state was
  wrong and is corrected quietly. A refusal code that names the situation (2101, 2102, 2103, 2104) is itself
  evidence: it reports the rule and fixes the state.

Successes change the state with `apply_success` when they take effect (`effect_at`): at the DelayedResponse when
the Response announced a seq, else at the Response. A GetMode reply that disagrees with the known mode is RP303
(FAULT excepted: a fault is a controller event, not history) and the mode becomes what the controller said.
RP305 needs axis counts, learnt from GetJointConfiguration replies under each preset. RP306 keeps the successful
non-persistent settings (`Set*` commands with `persisted: false`) per robot (SetUnits per connection); LoadProject
and UnloadProject (`RESETS_SETTINGS`) mark them lost until reissued; the first accepted move that relies on one
reports it. RP307 keeps, per robot, when each command was sent and when it completed; a command sent on one
connection while another connection's command for the same robot was still open is reported.

The tracker is kept per `Context` (the checker's per-run object) in a small bounded table, because rule units
are plain functions; every unit of this module feeds the same event to the tracker once (memoised by identity).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace
from typing import Any

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import PendingRequest, ReplyEvent, SeqStatus
from analyzer.protocol.messages import MOVE_TOPICS, Mode, ReplyKind
from analyzer.protocol.modes import (
    MODE_TRANSITIONS,
    RESETS_SETTINGS,
    STATE_COMMANDS,
    ApiState,
    RobotState,
    apply_success,
    enter_fault,
    mode_refusal,
    refusal,
)
from analyzer.protocol.spec import ApiSpec, CommandSpec, Confidence, Severity

_UNKNOWN_PROJECT = "\x00unknown"  # an optimistic placeholder: some project may be loaded
_OPTIMISTIC = RobotState(active=True, connected=True, control=True)
_MODE_SITUATIONS = frozenset({"not_in_operation_mode", "not_in_config_mode", "in_fault"})
_ROBOT_SITUATIONS = frozenset({"robot_not_connected", "no_control", "robot_not_active"})
_NS = 1_000_000_000
_VERDICTS_MAX = 4096
_DONE_MAX = 100_000  # finished commands kept per robot for RP307 (those of the last response timeout)


class _Cmd:
    """A robot command's life for RP307: sent, Response seen, completed (Response or DelayedResponse). A plain
    slots class: one per robot command, and a dataclass __init__ stays interpreted in the compiled core."""

    __slots__ = ("connection", "done_ns", "line", "order", "reported", "sent_ns", "topic")

    def __init__(self, connection: int, line: int, sent_ns: int, done_ns: int | None, topic: str, order: int) -> None:
        self.connection = connection
        self.line = line
        self.sent_ns = sent_ns
        self.done_ns = done_ns
        self.topic = topic
        self.order = order  # when it was judged (its Response), counting from 1
        self.reported = False


@dataclass(slots=True)
class _Setting:
    name: str
    connection: int
    line: int
    lost_line: int | None = None  # line of the reload after which it was not reissued
    lost_conn: int | None = None
    confidence: Confidence = Confidence.DOCUMENTED


@dataclass
class _Tracker:
    spec: ApiSpec
    resp_timeout_ns: int
    delayed_timeout_ns: int
    api: ApiState = field(default_factory=lambda: ApiState(project=_UNKNOWN_PROJECT, others=_OPTIMISTIC))
    mode_known: bool = False
    mode_conf: Confidence = Confidence.ASSUMED
    robots_known: bool = False  # LoadProject/UnloadProject seen: robot words are facts, not optimism
    acquired: set[str] = field(default_factory=set)  # robots whose control is known held
    seq_effects: dict[int, tuple[CommandSpec, dict[str, Any], PendingRequest]] = field(default_factory=dict)
    transitions_open: dict[tuple[int, int], int] = field(default_factory=dict)  # mode-changing requests open
    presets: dict[str, str] = field(default_factory=dict)
    axes: dict[tuple[str, str], int] = field(default_factory=dict)
    settings: dict[tuple[str, str | int], _Setting] = field(default_factory=dict)  # (scope, key) -> setting
    open_by_robot: dict[str, dict[tuple[int, int], _Cmd]] = field(default_factory=dict)  # RP307, see there
    open_cmds: dict[tuple[int, int], tuple[str, _Cmd]] = field(default_factory=dict)
    done_cmds: dict[str, deque[_Cmd]] = field(default_factory=dict)
    cmd_count: int = 0
    last: ReplyEvent | None = None  # (`object` here fails at import once compiled)
    _verdicts: dict[tuple[str, str | None], str | None] = field(default_factory=dict)  # see _refusal
    _mode_verdicts: dict[str, str | None] = field(default_factory=dict)  # by command name: the mode check alone
    _verdict_api: ApiState | None = None
    _verdict_known: bool = False
    out: list[tuple[str, str, dict[str, Any]]] = field(default_factory=list)

    # ------------------------------------------------------------------------------------------ entry

    def observe(self, ev: ReplyEvent) -> list[tuple[str, str, dict[str, Any]]]:
        if ev is self.last:
            return self.out
        self.last = ev
        self.out = []
        r = ev.reply
        p = ev.request
        if r.kind is ReplyKind.RESPONSE:
            if p is not None and p.command is not None and not p.rejecting:
                self._response(ev, p, p.command)
        elif r.kind is ReplyKind.DELAYED and ev.seq_status is SeqStatus.KNOWN and ev.seq_state is not None:
            self._delayed(ev)
        return self.out

    # ------------------------------------------------------------------------------------------ helpers

    def _args(self, p: PendingRequest) -> dict[str, Any]:
        return p.args  # coerced by check_line when the request was read; never validated twice

    def _emit(self, symbol: str, message: str, p: PendingRequest, ev: ReplyEvent, confidence: Confidence,
              key: str, max_severity: Severity | None = None) -> None:
        self.out.append((symbol, message, {
            "confidence": confidence, "connection": p.connection, "line": p.line, "direction": "client",
            "time_ns": p.time_ns, "topic": p.topic, "id": p.id, "evidence": p.text, "key": key,
            "related_line": ev.line, "related_direction": "controller", "max_severity": max_severity}))

    def _mode_fact_conf(self, mode: Mode) -> Confidence:
        for f in self.spec.modes:
            if f.value == mode.value:
                return f.confidence
        return Confidence.ASSUMED

    def _conv_conf(self, name: str) -> Confidence:
        f = self.spec.convention(name)
        return f.confidence if f is not None else Confidence.ASSUMED

    def _code(self, situation: str) -> int | None:
        f = self.spec.error_policy.get(situation)
        return f.value if f is not None else None

    def _fresh_verdicts(self) -> dict[tuple[str, str | None], str | None]:
        if self._verdict_api is not self.api or self._verdict_known is not self.mode_known:
            self._verdicts.clear()
            self._mode_verdicts.clear()
            self._verdict_api, self._verdict_known = self.api, self.mode_known
        elif len(self._verdicts) >= _VERDICTS_MAX:  # robot names are the peer's words: keep the table bounded
            self._verdicts.clear()
        return self._verdicts

    def _mode_refusal(self, cmd: CommandSpec) -> str | None:
        self._fresh_verdicts()
        verdicts = self._mode_verdicts
        name = cmd.name
        if name not in verdicts:
            verdicts[name] = mode_refusal(self.api.mode, cmd)
        return verdicts[name]

    def _refusal(self, cmd: CommandSpec, args: dict[str, Any]) -> str | None:
        """`refusal` in the state to judge `cmd` in, memoised while the state object stays the same: the state
        only changes on effects, and most traffic is the same few queries and moves judged again and again."""
        verdicts = self._fresh_verdicts()
        robot = args.get("robot_name")
        key = (cmd.name, robot if isinstance(robot, str) else None)
        if key in verdicts:
            return verdicts[key]
        why = verdicts[key] = refusal(self._judge_state(cmd), cmd, args, self.spec)
        return why

    def _judge_state(self, cmd: CommandSpec) -> ApiState:
        """The state to judge `cmd` in: with an unknown mode, one the command accepts (so only facts decide)."""
        if self.mode_known:
            return self.api
        allowed = [m for m in Mode if m.value in cmd.modes.value]
        return replace(self.api, mode=allowed[0]) if allowed else self.api

    # ------------------------------------------------------------------------------------------ Response

    def _response(self, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec) -> None:
        r = ev.reply
        name = cmd.name
        args = self._args(p)
        robot = args.get("robot_name") if cmd.arg("robot_name") is not None else None
        robot = robot if isinstance(robot, str) else None
        accepted = r.code == 0
        mode = self.api.mode
        self._prune_transitions(ev.time_ns)
        # a mode change whose DelayedResponse is still outstanding leaves the mode uncertain: judge nothing
        why = self._mode_refusal(cmd) if self.mode_known and not self.transitions_open else None
        wrong_mode = False
        if why is not None:
            conf = min(cmd.modes.confidence, self.mode_conf)
            allowed = "/".join(m for m in ("CONFIG", "OPERATION", "FAULT", "CALIBRATION") if m in cmd.modes.value)
            if accepted:
                wrong_mode = True
                # Only a documented mode fact makes the accepting controller wrong; else it is the better witness.
                doubt = conf < Confidence.DOCUMENTED
                witness = f" (rules/ has this only as {conf.label}: see spec-diff)" if doubt else ""
                self._emit("accepted-in-wrong-mode", f"the controller accepted {name} (code 0) in {mode.value} mode;"
                           f" the rules accept it only in {allowed}{witness}", p, ev, conf, f"{name}|{mode.value}",
                           Severity.WARNING if doubt else None)
            elif why == "in_fault":
                self._emit("command-during-fault", f"{name} sent in FAULT mode (only ClearFaults, GetMode and "
                           f"read-only queries are accepted); clear the faults first", p, ev, conf, name)
            else:
                self._emit("command-not-allowed-in-mode", f"{name} sent in {mode.value} mode; it is accepted only "
                           f"in {allowed}", p, ev, conf, f"{name}|{mode.value}")
        else:
            self._state_rules(ev, p, cmd, args, robot, accepted)
        if name == "SetRobotPreset" and robot is not None:
            self._preset_rule(ev, p, cmd, args, robot)
        if accepted and name in MOVE_TOPICS and robot is not None:
            self._settings_rule(ev, p, robot)
        self._multi_source(ev, p, cmd, robot)
        # --- evidence and effects
        if not accepted:
            self._refusal_evidence(r.code, robot)
            self.transitions_open.pop((p.connection, p.line), None)
            return
        if name == "GetMode":
            self._get_mode(ev, p, cmd)
        elif name == "GetRobotPresets" and robot is not None:
            active = r.data.get("active_preset")
            if isinstance(active, str):
                self.presets[robot] = active
        elif name in ("GetJointConfiguration", "GetJointAngles") and robot is not None:
            joints = r.data.get("joints")
            n = len(joints) if isinstance(joints, list) else (len(r.fields) if r.fields else None)
            if n and robot in self.presets:
                self.axes[(robot, self.presets[robot])] = n
        if wrong_mode:
            self.transitions_open.pop((p.connection, p.line), None)
            return
        if r.seq is not None and ev.seq_state is not None:
            self.seq_effects[r.seq] = (cmd, args, p)
            if name in MODE_TRANSITIONS:
                self.transitions_open[(p.connection, p.line)] = ev.time_ns
        else:
            self.transitions_open.pop((p.connection, p.line), None)
            self._apply(cmd, args, p)

    def _state_rules(self, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, args: dict[str, Any],
                     robot: str | None, accepted: bool) -> None:
        name = cmd.name
        why = self._refusal(cmd, args)
        code = ev.reply.code
        if why is None and not accepted:  # the controller's code may name a state we did not know
            if code == self._code("no_project_loaded") and "project_loaded" in cmd.requires.value:
                why = "no_project_loaded"
            elif robot is not None and code in (self._code(s) for s in _ROBOT_SITUATIONS):
                why = next(s for s in _ROBOT_SITUATIONS if self._code(s) == code)
        if why is None:
            return
        if accepted:  # our state was wrong (capture started mid-session, or a missed event): correct it
            if why == "no_project_loaded":
                self.api = replace(self.api, project=_UNKNOWN_PROJECT)
            elif robot is not None and why in _ROBOT_SITUATIONS:
                robots = dict(self.api.robots)
                robots[robot] = _OPTIMISTIC
                self.api = replace(self.api, robots=robots)
            return
        conf = cmd.requires.confidence
        if why == "no_project_loaded" and (name == "EnterOperationMode" or name in MOVE_TOPICS):
            self._emit("no-project-loaded", f"{name} sent with no project loaded; LoadProject first", p, ev, conf,
                       name)
        elif why in _ROBOT_SITUATIONS and name in MOVE_TOPICS and robot is not None:
            what = {"robot_not_connected": "is not connected", "no_control": "is not under RTR control "
                    "(ReleaseControl, or a fault / EnterConfigurationMode released it)",
                    "robot_not_active": "is not active (DeactivateRobot)"}[why]
            self._emit("move-without-control", f"{name} for {robot}, which {what}; AcquireControl/Connect first",
                       p, ev, conf, f"{robot}|{why}")

    def _refusal_evidence(self, code: int, robot: str | None) -> None:
        if code == self._code("in_fault"):
            if not (self.mode_known and self.api.mode is Mode.FAULT):
                self.api = enter_fault(self.api)
                self.mode_known, self.mode_conf = True, self.spec.error_policy["in_fault"].confidence
        elif code == self._code("no_project_loaded"):
            self.api = replace(self.api, project=None, project_robots=None)
        elif robot is not None and code in (self._code("no_control"), self._code("robot_not_connected")):
            rs = self.api.robot(robot)
            conn = rs.connected and code != self._code("robot_not_connected")
            robots = dict(self.api.robots)
            robots[robot] = RobotState(rs.active, conn, False)
            self.api = replace(self.api, robots=robots)
            self.acquired.discard(robot)

    def _get_mode(self, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec) -> None:
        raw = ev.reply.data.get("mode")
        if raw is None and ev.reply.fields:
            raw = ev.reply.fields[0]
        try:
            said = Mode(str(raw).strip().upper())
        except ValueError:
            return  # not a mode we know: spec-diff reports the wire string
        reply = cmd.replies.get(ReplyKind.RESPONSE)
        conf = min(self._mode_fact_conf(said), reply.confidence if reply is not None else Confidence.ASSUMED)
        self._prune_transitions(ev.time_ns)
        if self.mode_known and said is not self.api.mode and said is not Mode.FAULT and not self.transitions_open:
            self._emit("mode-mismatch", f"GetMode reports {said.value}, but the session's successful mode changes "
                       f"imply {self.api.mode.value}; following the controller from here", p, ev,
                       min(conf, self.mode_conf), f"{self.api.mode.value}->{said.value}")
        if said is Mode.FAULT and self.api.mode is not Mode.FAULT:
            self.api = enter_fault(self.api)
            self.acquired.clear()
        elif said is not self.api.mode:
            self.api = replace(self.api, mode=said)
        self.mode_known, self.mode_conf = True, conf

    def _prune_transitions(self, now: int) -> None:
        if not self.transitions_open:
            return
        for k, t in list(self.transitions_open.items()):
            if now - t > self.delayed_timeout_ns:  # never completed: whether the mode changed is unknown
                del self.transitions_open[k]
                self.mode_known = False

    # ------------------------------------------------------------------------------------------ effects

    def _delayed(self, ev: ReplyEvent) -> None:
        assert ev.seq_state is not None
        seq = ev.seq_state.seq
        eff = self.seq_effects.pop(seq, None)
        p = ev.request
        if p is not None:
            self.transitions_open.pop((p.connection, p.line), None)
            self._complete(p, ev.time_ns)
        if eff is not None and ev.reply.code == 0:
            self._apply(*eff)

    def _apply(self, cmd: CommandSpec, args: dict[str, Any], p: PendingRequest) -> None:
        name = cmd.name
        if name not in STATE_COMMANDS and not name.startswith("Set"):
            return  # a query or a motion: no state effect, no setting (most of the traffic)
        before = self.api
        was_known = self.mode_known
        if not was_known and name in MODE_TRANSITIONS:
            sources = MODE_TRANSITIONS[name][0]
            allowed = {m for m in Mode if m.value in cmd.modes.value}
            if allowed and allowed <= sources:  # only accepted where it moves the mode: now the mode is known
                before = replace(before, mode=next(iter(allowed)))
                self.mode_known = True
                self.mode_conf = min(cmd.modes.confidence, self._conv_conf("mode_change_at_completion"))
        after = apply_success(before, name, args)
        if was_known and after.mode is not before.mode:
            self.mode_conf = min(self.mode_conf, self._conv_conf("mode_change_at_completion"))
        self.api = after
        robot = args.get("robot_name")
        if name in ("LoadProject", "UnloadProject"):
            self.robots_known = True
            self.acquired.clear()
        elif name == "AcquireControl" and isinstance(robot, str):
            self.acquired.add(robot)
        elif name in ("ReleaseControl", "DeactivateRobot") and isinstance(robot, str):
            self.acquired.discard(robot)
        elif name in ("EnterConfigurationMode", "Disconnect", "ClearFaults"):
            self.acquired.clear()
        if name == "SetRobotPreset" and isinstance(robot, str):
            preset = args.get("preset_name")
            if isinstance(preset, str):
                self.presets[robot] = preset
        self._settings_effect(cmd, args, p)

    # ------------------------------------------------------------------------------------------ RP305

    def _control_known(self, robot: str) -> bool:
        if robot in self.acquired:
            return True
        return self.robots_known and self.mode_known and self.api.robot(robot).control

    def _preset_rule(self, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, args: dict[str, Any],
                     robot: str) -> None:
        new = args.get("preset_name")
        old = self.presets.get(robot)
        if not isinstance(new, str) or old is None or new == old:
            return
        n_old, n_new = self.axes.get((robot, old)), self.axes.get((robot, new))
        if n_old is None or n_new is None or n_old == n_new or not self._control_known(robot):
            return
        self._emit("preset-axes-change-without-release", f"SetRobotPreset {robot}: {old} ({n_old} axes) -> {new} "
                   f"({n_new} axes) while RTR holds control; ReleaseControl first, AcquireControl after",
                   p, ev, min(Confidence.INFERRED, cmd.requires.confidence), f"{robot}|{old}->{new}")

    # ------------------------------------------------------------------------------------------ RP306

    def _is_setting(self, cmd: CommandSpec) -> bool:
        return (cmd.name.startswith("Set") and cmd.name not in ("SetResponseType", "SetDefaultProject")
                and not cmd.persisted.value)

    def _settings_effect(self, cmd: CommandSpec, args: dict[str, Any], p: PendingRequest) -> None:
        name = cmd.name
        if name in RESETS_SETTINGS:
            for s in self.settings.values():
                if s.lost_line is None:
                    s.lost_line, s.lost_conn = p.line, p.connection
            return
        if not self._is_setting(cmd):
            return
        robot = args.get("robot_name")
        if isinstance(robot, str):
            key: tuple[str, str | int] = (name, robot)
        elif name == "SetUnits":
            key = (name, p.connection)
        else:
            return
        self.settings[key] = _Setting(name, p.connection, p.line, confidence=cmd.persisted.confidence)

    def _settings_rule(self, ev: ReplyEvent, p: PendingRequest, robot: str) -> None:
        for key, s in list(self.settings.items()):
            if s.lost_line is None or key[1] not in (robot, p.connection):
                continue
            if key[0] == "SetUnits" and key[1] != p.connection:
                continue
            del self.settings[key]  # reported once per reload
            what = f"for {robot}" if key[1] == robot else f"on connection {p.connection}"
            self._emit("setting-lost-after-reload", f"{s.name} {what} (connection {s.connection} line {s.line}) "
                       f"is not persistent and was not reissued after the reload (connection {s.lost_conn} line "
                       f"{s.lost_line}); this {p.topic} runs with the default", p, ev,
                       s.confidence,
                       f"{s.name}|{key[1]}")

    # ------------------------------------------------------------------------------------------ RP307

    # Per robot, the commands still open (awaiting their DelayedResponse) by request, and the finished ones in the
    # order they finished. A new command can overlap only an open one or one that finished after it was sent,
    # so the scan walks the finished ones from the newest and stops at the first that finished before: a few
    # entries, however busy the cell (a list of every recent command cost most of the RP3xx time).

    def _complete(self, p: PendingRequest, now: int) -> None:
        key = (p.connection, p.line)
        found = self.open_cmds.pop(key, None)
        if found is not None:
            robot, c = found
            self.open_by_robot[robot].pop(key, None)
            c.done_ns = now
            self._finished(robot, c, now)

    def _finished(self, robot: str, c: _Cmd, now: int) -> None:
        done = self.done_cmds.get(robot)
        if done is None:
            done = self.done_cmds[robot] = deque()
        if done and (done[-1].done_ns or 0) > now:  # the clock stepped back: keep the order the walk relies on
            i = len(done)
            while i > 0 and (done[i - 1].done_ns or 0) > now:
                i -= 1
            done.insert(i, c)
        else:
            done.append(c)
        # A finished command overlaps only commands sent before it finished, and their Responses come within
        # the response timeout: finished ones older than that can never be reported again.
        settled = now - self.resp_timeout_ns
        while done and (done[0].done_ns or 0) <= settled:
            done.popleft()
        if len(done) > _DONE_MAX:
            done.popleft()

    def _multi_source(self, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, robot: str | None) -> None:
        if robot is None or cmd.name.startswith("Get"):
            return
        now = ev.time_ns
        open_here = self.open_by_robot.get(robot)
        if open_here is None:
            open_here = self.open_by_robot[robot] = {}
        done = None if (ev.reply.code == 0 and ev.reply.seq is not None) else now
        self.cmd_count += 1
        me = _Cmd(p.connection, p.line, p.time_ns, done, cmd.name, self.cmd_count)
        sent = me.sent_ns
        stale = now - self.delayed_timeout_ns
        candidates = []
        for key, c in list(open_here.items()):
            if c.sent_ns < stale:  # never completed within the delayed timeout: no longer open
                del open_here[key]
                self.open_cmds.pop(key, None)
            elif c.connection != me.connection:
                candidates.append(c)
        finished = self.done_cmds.get(robot)
        if finished:
            for c in reversed(finished):
                if c.done_ns is not None and c.done_ns <= sent:
                    break
                if c.connection != me.connection:
                    candidates.append(c)
        if candidates:
            candidates.sort(key=lambda c: c.order)  # in the order they were judged, as the messages name them
            conf = min(Confidence.INFERRED, cmd.arg("robot_name").confidence)  # type: ignore[union-attr]
            for c in candidates:
                self._overlap(ev, p, robot, me, c, conf)
        if done is None:
            open_here[(me.connection, me.line)] = me
            self.open_cmds[(me.connection, me.line)] = (robot, me)
        else:
            self._finished(robot, me, now)

    def _overlap(self, ev: ReplyEvent, p: PendingRequest, robot: str, me: _Cmd, c: _Cmd, conf: Confidence) -> None:
        if c.sent_ns <= me.sent_ns and (c.done_ns is None or c.done_ns > me.sent_ns):
            later, earlier = me, c
        elif me.sent_ns < c.sent_ns and (me.done_ns is None or me.done_ns > c.sent_ns):
            later, earlier = c, me
        else:
            return
        if later.reported:
            return
        later.reported = True
        if later is me:
            self._emit("unsynchronized-multi-source", f"{me.topic} for {robot} on connection {me.connection} was "
                       f"sent while {earlier.topic} (connection {earlier.connection} line {earlier.line}) was "
                       f"still open: the order between them is not deterministic", p, ev, conf,
                       f"{robot}|{earlier.connection}->{me.connection}")
        else:
            self.out.append(("unsynchronized-multi-source", f"{later.topic} for {robot} on connection "
                             f"{later.connection} was sent while {me.topic} (connection {me.connection} line "
                             f"{me.line}) was still open: the order between them is not deterministic", {
                                 "confidence": conf, "connection": later.connection, "line": later.line,
                                 "direction": "client", "time_ns": later.sent_ns, "topic": later.topic,
                                 "key": f"{robot}|{me.connection}->{later.connection}"}))


# ---------------------------------------------------------------------------------------------- the rule units


def _tracker(ctx: Context) -> _Tracker:
    """This run's tracker, kept in the context (spec-diff reads the mode it follows, too)."""
    t = ctx.state.get(__name__)
    if t is None:
        th = ctx.config.thresholds
        t = ctx.state[__name__] = _Tracker(ctx.spec, int(th.response_timeout_s * _NS), int(th.delayed_timeout_s * _NS))
    assert isinstance(t, _Tracker)
    return t


def current_mode(ctx: Context) -> str | None:
    """The controller mode this run follows, once a GetMode reply or a transition has settled it; None while it
    is unknown or a mode change still waits for its DelayedResponse."""
    t = ctx.state.get(__name__)
    if not isinstance(t, _Tracker) or not t.mode_known or t.transitions_open:
        return None
    return t.api.mode.value


@dataclass(frozen=True, slots=True)
class TrackedState:
    """What the RP3xx tracker follows, for viewers (the Foxglove export): the mode (None while unknown or a
    change waits for its DelayedResponse) and, per robot a command named, its state words and preset.
    `robots_known`: False while the words are the tracker's optimistic defaults (no LoadProject seen)."""

    mode: str | None
    robots: tuple[tuple[str, RobotState, str | None], ...]
    robots_known: bool


_VIEW = __name__ + ".view"


def tracked_state(ctx: Context) -> TrackedState | None:
    """This run's mode and robot state as the RP3xx rules see them; None before the first reply."""
    t = ctx.state.get(__name__)
    if not isinstance(t, _Tracker):
        return None
    # Called after every reply by a viewer: rebuilt only when something it shows may have changed (ApiState is
    # replaced, never mutated; the robot tables only grow by new names).
    key = (t.mode_known, bool(t.transitions_open), t.robots_known, len(t.open_by_robot), len(t.done_cmds),
           len(t.acquired), tuple(t.presets.items()))
    cached = ctx.state.get(_VIEW)
    if cached is not None and cached[0] is t.api and cached[1] == key:
        return cached[2]  # type: ignore[no-any-return]
    names = sorted(set(t.api.robots) | set(t.presets) | set(t.open_by_robot) | set(t.done_cmds) | t.acquired)
    robots = tuple((n, t.api.robot(n), t.presets.get(n)) for n in names)
    view = TrackedState(current_mode(ctx), robots, t.robots_known)
    ctx.state[_VIEW] = (t.api, key, view)
    return view


# The nine RP3xx rules share one state machine, so one unit implements them all and runs once per reply;
# emit() drops the findings of rules the configuration turned off.
@rule("command-not-allowed-in-mode", "reply")
@rule("accepted-in-wrong-mode", "reply")
@rule("mode-mismatch", "reply")
@rule("move-without-control", "reply")
@rule("preset-axes-change-without-release", "reply")
@rule("setting-lost-after-reload", "reply")
@rule("unsynchronized-multi-source", "reply")
@rule("command-during-fault", "reply")
@rule("no-project-loaded", "reply")
def mode_and_state_rules(ctx: Context, ev: ReplyEvent) -> None:
    for sym, message, where in _tracker(ctx).observe(ev):
        ctx.emit(sym, message, **where)
