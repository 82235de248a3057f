"""The mode tracker and RP301-RP304, RP308, RP309: the controller's mode and robot state as the REPLIES establish
it, per checker run.

How this works: one `Tracker` per checker run (found through the rule's `Context`) follows the conversation on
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

Rules that need the tracker's moments rather than only its state (RP305-RP307, analyzer.checks.robots) are its
`Follower`s, registered with `@follow` and made with each tracker: told at each judged Response (after the state
is corrected, before the reply's own effect), at each effect and at each DelayedResponse.

The tracker is kept in the `Context` (the checker's per-run object), because rule units are plain functions;
every unit that asks for it feeds the same event to the tracker once (memoised by identity).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import PendingRequest, ReplyEvent, SeqStatus
from analyzer.protocol.messages import MOVE_TOPICS, Mode, ReplyKind
from analyzer.protocol.modes import (
    MODE_TRANSITIONS,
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
_ROBOT_SITUATIONS = frozenset({"robot_not_connected", "no_control", "robot_not_active"})
_NS = 1_000_000_000
_VERDICTS_MAX = 4096


def finding(symbol: str, message: str, p: PendingRequest, ev: ReplyEvent, confidence: Confidence, key: str,
            max_severity: Severity | None = None) -> tuple[str, str, dict[str, Any]]:
    """A finding on request `p`, judged at reply `ev`, as the units pass it to `Context.emit`."""
    return (symbol, message, {
        "confidence": confidence, "connection": p.connection, "line": p.line, "direction": "client",
        "time_ns": p.time_ns, "topic": p.topic, "id": p.id, "evidence": p.text, "key": key,
        "related_line": ev.line, "related_direction": "controller", "max_severity": max_severity})


class Follower:
    """What a follower of the tracker is told; each moment does nothing unless a follower says otherwise."""

    def judged(self, t: Tracker, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, args: dict[str, Any],
               robot: str | None, accepted: bool) -> None:
        """A Response was judged: the state is as the rules saw it, before the reply's own effect."""

    def applied(self, cmd: CommandSpec, args: dict[str, Any], p: PendingRequest) -> None:
        """A success took effect (at its Response, or at its DelayedResponse when it announced a seq)."""

    def completed(self, p: PendingRequest, now: int) -> None:
        """The DelayedResponse of `p` came."""


_FOLLOWERS: list[Callable[[Context], Follower | None]] = []


def follow(make: Callable[[Context], Follower | None]) -> Callable[[Context], Follower | None]:
    """Register `make(ctx)`, called with each new tracker; it returns the run's follower, or None for none."""
    _FOLLOWERS.append(make)
    return make


@dataclass
class Tracker:
    spec: ApiSpec
    delayed_timeout_ns: int
    api: ApiState = field(default_factory=lambda: ApiState(project=_UNKNOWN_PROJECT, others=_OPTIMISTIC))
    mode_known: bool = False
    mode_conf: Confidence = Confidence.ASSUMED
    robots_known: bool = False  # LoadProject/UnloadProject seen: robot words are facts, not optimism
    acquired: set[str] = field(default_factory=set)  # robots whose control is known held
    seq_effects: dict[int, tuple[CommandSpec, dict[str, Any], PendingRequest]] = field(default_factory=dict)
    transitions_open: dict[tuple[int, int], int] = field(default_factory=dict)  # mode-changing requests open
    presets: dict[str, str] = field(default_factory=dict)
    named: set[str] = field(default_factory=set)  # robots a command other than a query was sent for
    followers: list[Follower] = field(default_factory=list)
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
        self.out.append(finding(symbol, message, p, ev, confidence, key, max_severity))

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
        if robot is not None and not name.startswith("Get"):
            self.named.add(robot)
        for f in self.followers:
            f.judged(self, ev, p, cmd, args, robot, accepted)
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
            for f in self.followers:
                f.completed(p, ev.time_ns)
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
        for f in self.followers:
            f.applied(cmd, args, p)

    # ------------------------------------------------------------------------------------------ questions

    def control_known(self, robot: str) -> bool:
        """Whether RTR is known to hold control of `robot` (not only optimistically assumed to)."""
        if robot in self.acquired:
            return True
        return self.robots_known and self.mode_known and self.api.robot(robot).control


# ---------------------------------------------------------------------------------------------- the rule units


def tracker(ctx: Context) -> Tracker:
    """This run's tracker, kept in the context (spec-diff reads the mode it follows, too), with its followers."""
    t = ctx.state.get(__name__)
    if t is None:
        t = ctx.state[__name__] = Tracker(ctx.spec, int(ctx.config.thresholds.delayed_timeout_s * _NS))
        t.followers = [f for f in (make(ctx) for make in _FOLLOWERS) if f is not None]
    assert isinstance(t, Tracker)
    return t


def current_mode(ctx: Context) -> str | None:
    """The controller mode this run follows, once a GetMode reply or a transition has settled it; None while it
    is unknown or a mode change still waits for its DelayedResponse."""
    t = ctx.state.get(__name__)
    if not isinstance(t, Tracker) or not t.mode_known or t.transitions_open:
        return None
    return t.api.mode.value


def state_mode(ctx: Context) -> str | None:
    """The mode in this run's tracked state; None while it is unknown. Unlike `current_mode` it keeps the old
    mode while a change waits for its DelayedResponse, as the state does until the change completes: the report's
    mode band draws this."""
    t = ctx.state.get(__name__)
    if not isinstance(t, Tracker) or not t.mode_known:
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
    if not isinstance(t, Tracker):
        return None
    # Called after every reply by a viewer: rebuilt only when something it shows may have changed (ApiState is
    # replaced, never mutated; the robot tables only grow by new names).
    key = (t.mode_known, bool(t.transitions_open), t.robots_known, len(t.named), len(t.acquired),
           tuple(t.presets.items()))
    cached = ctx.state.get(_VIEW)
    if cached is not None and cached[0] is t.api and cached[1] == key:
        return cached[2]  # type: ignore[no-any-return]
    names = sorted(set(t.api.robots) | set(t.presets) | t.named | t.acquired)
    robots = tuple((n, t.api.robot(n), t.presets.get(n)) for n in names)
    view = TrackedState(current_mode(ctx), robots, t.robots_known)
    ctx.state[_VIEW] = (t.api, key, view)
    return view


# The six rules of the mode and state share the tracker, so one unit implements them all and runs once per
# reply; emit() drops the findings of rules the configuration turned off.
@rule("command-not-allowed-in-mode", "reply")
@rule("accepted-in-wrong-mode", "reply")
@rule("mode-mismatch", "reply")
@rule("move-without-control", "reply")
@rule("command-during-fault", "reply")
@rule("no-project-loaded", "reply")
def mode_and_state_rules(ctx: Context, ev: ReplyEvent) -> None:
    for sym, message, where in tracker(ctx).observe(ev):
        ctx.emit(sym, message, **where)


def robot_rows(state: TrackedState) -> dict[str, dict[str, Any]]:
    """Each robot's state as a viewer shows it (the Foxglove export and the live view): one flat row per robot."""
    return {name: {"robot": name, "active": rs.active, "connected": rs.connected, "control": rs.control,
                   "preset": preset, "known": state.robots_known}
            for name, rs, preset in state.robots}
