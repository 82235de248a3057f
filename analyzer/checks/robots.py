"""RP305-RP307: what one robot's commands need beyond the mode, judged on the RP3xx tracker's moments.

How this works: the mode tracker (analyzer.checks.modes) follows the controller's state; this module's `_Robots`
is one of its followers, told at each judged Response (before its effect), at each effect and at each
DelayedResponse, so it sees the state exactly as the RP3xx rules judge it.

- RP305 needs axis counts, learnt from GetJointConfiguration replies under each preset; a SetRobotPreset that
  changes the count while RTR is known to hold control is reported.
- RP306 keeps the successful non-persistent settings (`Set*` commands with `persisted: false`) per robot
  (SetUnits per connection); LoadProject and UnloadProject (`RESETS_SETTINGS`) mark them lost until reissued;
  the first accepted move that relies on one reports it.
- RP307 keeps, per robot, when each command was sent and when it completed; a command sent on one connection
  while another connection's command for the same robot was still open is reported.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Any

from analyzer.checks.context import Context
from analyzer.checks.modes import Follower, Tracker, finding, follow, tracker
from analyzer.checks.registry import rule
from analyzer.protocol.events import PendingRequest, ReplyEvent
from analyzer.protocol.messages import MOVE_TOPICS
from analyzer.protocol.modes import RESETS_SETTINGS
from analyzer.protocol.spec import CommandSpec, Confidence

SYMBOLS = ("preset-axes-change-without-release", "setting-lost-after-reload", "unsynchronized-multi-source")
_NS = 1_000_000_000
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


class _Robots(Follower):
    def __init__(self, resp_timeout_ns: int, delayed_timeout_ns: int) -> None:
        self.resp_timeout_ns = resp_timeout_ns
        self.delayed_timeout_ns = delayed_timeout_ns
        self.axes: dict[tuple[str, str], int] = {}
        self.settings: dict[tuple[str, str | int], _Setting] = {}  # (scope, key) -> setting
        self.open_by_robot: dict[str, dict[tuple[int, int], _Cmd]] = {}  # RP307, see there
        self.open_cmds: dict[tuple[int, int], tuple[str, _Cmd]] = {}
        self.done_cmds: dict[str, deque[_Cmd]] = {}
        self.cmd_count = 0
        self.out: list[tuple[str, str, dict[str, Any]]] = []

    # ------------------------------------------------------------------------------------------ the tracker's moments

    def judged(self, t: Tracker, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, args: dict[str, Any],
               robot: str | None, accepted: bool) -> None:
        name = cmd.name
        if name == "SetRobotPreset" and robot is not None:
            self._preset_rule(t, ev, p, cmd, args, robot)
        if accepted and name in MOVE_TOPICS and robot is not None:
            self._settings_rule(ev, p, robot)
        self._multi_source(ev, p, cmd, robot)
        if accepted and name in ("GetJointConfiguration", "GetJointAngles") and robot is not None:
            joints = ev.reply.data.get("joints")
            n = len(joints) if isinstance(joints, list) else (len(ev.reply.fields) if ev.reply.fields else None)
            if n and robot in t.presets:
                self.axes[(robot, t.presets[robot])] = n

    def applied(self, cmd: CommandSpec, args: dict[str, Any], p: PendingRequest) -> None:
        name = cmd.name
        if name in RESETS_SETTINGS:
            for s in self.settings.values():
                if s.lost_line is None:
                    s.lost_line, s.lost_conn = p.line, p.connection
            return
        if not _is_setting(cmd):
            return
        robot = args.get("robot_name")
        if isinstance(robot, str):
            key: tuple[str, str | int] = (name, robot)
        elif name == "SetUnits":
            key = (name, p.connection)
        else:
            return
        self.settings[key] = _Setting(name, p.connection, p.line, confidence=cmd.persisted.confidence)

    def completed(self, p: PendingRequest, now: int) -> None:
        key = (p.connection, p.line)
        found = self.open_cmds.pop(key, None)
        if found is not None:
            robot, c = found
            self.open_by_robot[robot].pop(key, None)
            c.done_ns = now
            self._finished(robot, c, now)

    # ------------------------------------------------------------------------------------------ RP305

    def _preset_rule(self, t: Tracker, ev: ReplyEvent, p: PendingRequest, cmd: CommandSpec, args: dict[str, Any],
                     robot: str) -> None:
        new = args.get("preset_name")
        old = t.presets.get(robot)
        if not isinstance(new, str) or old is None or new == old:
            return
        n_old, n_new = self.axes.get((robot, old)), self.axes.get((robot, new))
        if n_old is None or n_new is None or n_old == n_new or not t.control_known(robot):
            return
        self.out.append(finding(
            "preset-axes-change-without-release", f"SetRobotPreset {robot}: {old} ({n_old} axes) -> {new} "
            f"({n_new} axes) while RTR holds control; ReleaseControl first, AcquireControl after",
            p, ev, min(Confidence.INFERRED, cmd.requires.confidence), f"{robot}|{old}->{new}"))

    # ------------------------------------------------------------------------------------------ RP306

    def _settings_rule(self, ev: ReplyEvent, p: PendingRequest, robot: str) -> None:
        for key, s in list(self.settings.items()):
            if s.lost_line is None or key[1] not in (robot, p.connection):
                continue
            if key[0] == "SetUnits" and key[1] != p.connection:
                continue
            del self.settings[key]  # reported once per reload
            what = f"for {robot}" if key[1] == robot else f"on connection {p.connection}"
            self.out.append(finding(
                "setting-lost-after-reload", f"{s.name} {what} (connection {s.connection} line {s.line}) "
                f"is not persistent and was not reissued after the reload (connection {s.lost_conn} line "
                f"{s.lost_line}); this {p.topic} runs with the default", p, ev, s.confidence, f"{s.name}|{key[1]}"))

    # ------------------------------------------------------------------------------------------ RP307

    # Per robot, the commands still open (awaiting their DelayedResponse) by request, and the finished ones in the
    # order they finished. A new command can overlap only an open one or one that finished after it was sent,
    # so the scan walks the finished ones from the newest and stops at the first that finished before: a few
    # entries, however busy the cell.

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
            self.out.append(finding(
                "unsynchronized-multi-source", f"{me.topic} for {robot} on connection {me.connection} was "
                f"sent while {earlier.topic} (connection {earlier.connection} line {earlier.line}) was "
                f"still open: the order between them is not deterministic", p, ev, conf,
                f"{robot}|{earlier.connection}->{me.connection}"))
        else:
            self.out.append(("unsynchronized-multi-source", f"{later.topic} for {robot} on connection "
                             f"{later.connection} was sent while {me.topic} (connection {me.connection} line "
                             f"{me.line}) was still open: the order between them is not deterministic", {
                                 "confidence": conf, "connection": later.connection, "line": later.line,
                                 "direction": "client", "time_ns": later.sent_ns, "topic": later.topic,
                                 "key": f"{robot}|{me.connection}->{later.connection}"}))


def _is_setting(cmd: CommandSpec) -> bool:
    return (cmd.name.startswith("Set") and cmd.name not in ("SetResponseType", "SetDefaultProject")
            and not cmd.persisted.value)


# ---------------------------------------------------------------------------------------------- the rule unit


@follow
def _robots(ctx: Context) -> Follower | None:
    """This run's follower, made with its tracker; none when the configuration turned all three rules off."""
    if not any(ctx.enabled(s) for s in SYMBOLS):
        return None
    th = ctx.config.thresholds
    f = ctx.state[__name__] = _Robots(int(th.response_timeout_s * _NS), int(th.delayed_timeout_s * _NS))
    return f


# The three rules share the follower's tables, so one unit implements them and runs once per reply.
@rule("preset-axes-change-without-release", "reply")
@rule("setting-lost-after-reload", "reply")
@rule("unsynchronized-multi-source", "reply")
def robot_rules(ctx: Context, ev: ReplyEvent) -> None:
    tracker(ctx).observe(ev)  # drives the follower (once per reply, whichever unit asks first)
    f = ctx.state[__name__]
    assert isinstance(f, _Robots)
    for sym, message, where in f.out:
        ctx.emit(sym, message, **where)
    f.out.clear()
