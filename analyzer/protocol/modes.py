"""The controller's mode and robot state machine: the ONE transition table simulator and checker share.

How this works: everything that affects controller state lives in this file. `ApiState` is a small frozen value
(mode, loaded project, per-robot state words); it is never mutated. Two pure functions drive it:

- `refusal(state, cmd, args, spec)` -> the `error_policy` situation name a controller answers a formally valid
  request with in this state (`"not_in_operation_mode"`, `"no_project_loaded"`, `"robot_not_connected"`, ...),
  or None when the command is accepted. `spec.policy_code(situation)` gives the wire code.
- `apply_success(state, command_name, args)` -> the state after the command *succeeded*. Call it when the
  success is on the wire: at the DelayedResponse when the Response announced a seq, else at the Response
  (`effect_at(cmd)` says which). A refused command changes nothing, so never call it for a refusal.

The tables below say which command moves the mode from which modes to which (`MODE_TRANSITIONS`) and what each
command does to the robot state words (`ROBOT_EFFECTS`, plus the few argument-dependent cases in
`apply_success`). Which modes accept a command, and which state words it `requires`, are spec facts read from
`rules/rapidplan-2.4.yaml` (`cmd.modes`, `cmd.requires`); they are not repeated here.

Robots a recording never named are unknown to an offline checker. `ApiState.robots` therefore holds explicit
per-robot states and `ApiState.others` the state of every robot not listed; `project_robots` is the set of robot
names of the loaded project when known (the simulator knows it; the checker may leave it None), and only then is
`robot_not_found` decided here.

Decisions (assumed, see rules/DECISIONS.md): LoadProject starts every robot of the project active (unless it
was deactivated in that project before: ActivateRobots/DeactivateRobot are stored on disk), disconnected and not
under control. EnterOperationMode connects the active robots unless `connect: false`, and RTR then holds control
of every connected robot. EnterConfigurationMode and faults release control. ClearFaults in FAULT returns to
CONFIG; with `reset_connection` (default true) it reconnects the active robots. ActivateRobots makes exactly the
listed robots active. DeactivateRobot also disconnects the robot. Shutdown marks the controller shut down.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from enum import Enum
from typing import Any

from analyzer.protocol.messages import Mode, ReplyKind
from analyzer.protocol.spec import ApiSpec, CommandSpec

# ------------------------------------------------------------------------------------------------- state


@dataclass(frozen=True, slots=True)
class RobotState:
    """The per-robot state words of `requires`: robot_active, robot_connected, robot_control."""

    active: bool = True
    connected: bool = False
    control: bool = False

    def has(self, word: str) -> bool:
        return {"robot_active": self.active, "robot_connected": self.connected, "robot_control": self.control}.get(
            word, True
        )


DISCONNECTED = RobotState(active=True, connected=False, control=False)


@dataclass(frozen=True, slots=True)
class ApiState:
    """Controller state that decides acceptance. Treat the mappings as read-only (functions return new states)."""

    mode: Mode = Mode.CONFIG
    project: str | None = None  # the loaded project; None: none loaded
    project_robots: frozenset[str] | None = None  # robot names of the loaded project when known
    robots: Mapping[str, RobotState] = field(default_factory=dict)
    others: RobotState = DISCONNECTED  # state of every robot not in `robots`
    # robots deactivated per project: ActivateRobots/DeactivateRobot are persisted (stored on disk)
    stored_inactive: Mapping[str, frozenset[str]] = field(default_factory=dict)
    shut_down: bool = False

    @property
    def project_loaded(self) -> bool:
        return self.project is not None

    def robot(self, name: str) -> RobotState:
        return self.robots.get(name, self.others)

    def has(self, word: str, robot_name: str | None = None) -> bool:
        """Whether a `requires` state word holds (robot words for `robot_name`, or for every robot when None)."""
        if word == "project_loaded":
            return self.project_loaded
        if robot_name is not None:
            return self.robot(robot_name).has(word)
        return True


# ------------------------------------------------------------------------------------------------- tables

_ALL_MODES = frozenset(Mode)

# command -> (modes it moves the controller out of, mode it moves to). A command missing here leaves the mode.
# Commands accepted in other modes (ClearFaults outside FAULT) succeed without a transition.
MODE_TRANSITIONS: Mapping[str, tuple[frozenset[Mode], Mode]] = {
    "EnterOperationMode": (frozenset({Mode.CONFIG}), Mode.OPERATION),
    "EnterConfigurationMode": (frozenset({Mode.OPERATION}), Mode.CONFIG),
    "ClearFaults": (frozenset({Mode.FAULT}), Mode.CONFIG),
}
# A fault (controller event, not a command) moves every mode to FAULT; see `enter_fault`.
FAULT_TRANSITION: tuple[frozenset[Mode], Mode] = (_ALL_MODES, Mode.FAULT)


class Scope(Enum):
    NAMED = "named"  # the robot in data.robot_name
    ACTIVE = "active"  # every active robot of the project
    ALL = "all"  # every robot of the project


@dataclass(frozen=True, slots=True)
class RobotEffect:
    """What a successful command sets on the robots of `scope` (None: leaves the word as it was)."""

    scope: Scope
    active: bool | None = None
    connected: bool | None = None
    control: bool | None = None


ROBOT_EFFECTS: Mapping[str, RobotEffect] = {
    "Connect": RobotEffect(Scope.ACTIVE, connected=True),
    "Disconnect": RobotEffect(Scope.ALL, connected=False, control=False),
    "AcquireControl": RobotEffect(Scope.NAMED, control=True),
    "ReleaseControl": RobotEffect(Scope.NAMED, control=False),
    "DeactivateRobot": RobotEffect(Scope.NAMED, active=False, connected=False, control=False),
    "EnterConfigurationMode": RobotEffect(Scope.ALL, control=False),
    # argument-dependent: EnterOperationMode (connect), ClearFaults (reset_connection), ActivateRobots
    # (robot_names), LoadProject/UnloadProject (reset) are handled in apply_success.
}

# Commands after whose success the non-persistent settings (speed/acceleration limits, interrupt behaviour,
# alternate locations, scene modelling) start over; persisted ones (`cmd.persisted`) survive.
RESETS_SETTINGS: frozenset[str] = frozenset({"LoadProject", "UnloadProject"})

# Every command whose success can change the state: `apply_success` returns any other command's state as it was.
STATE_COMMANDS: frozenset[str] = frozenset(
    {"LoadProject", "UnloadProject", "Shutdown", "EnterOperationMode", "ClearFaults", "ActivateRobots",
     *ROBOT_EFFECTS, *MODE_TRANSITIONS}
)

# Order in which a state-dependent refusal is decided (first failing one wins).
REQUIRE_ORDER: tuple[tuple[str, str], ...] = (
    ("project_loaded", "no_project_loaded"),
    ("robot_active", "robot_not_active"),
    ("robot_connected", "robot_not_connected"),
    ("robot_control", "no_control"),
)


# ------------------------------------------------------------------------------------------------- queries


def effect_at(cmd: CommandSpec) -> ReplyKind:
    """When a command's success takes effect: at its DelayedResponse if it announces a seq, else its Response."""
    return ReplyKind.DELAYED if cmd.seq.value else ReplyKind.RESPONSE


def mode_refusal(mode: Mode, cmd: CommandSpec) -> str | None:
    """The situation name when `cmd` is not accepted in `mode` (unknown modes in the spec: accepted)."""
    allowed = cmd.modes.value
    if not allowed or mode.value in allowed:
        return None
    if mode is Mode.FAULT:
        return "in_fault"
    if Mode.OPERATION.value in allowed and Mode.CONFIG.value not in allowed:
        return "not_in_operation_mode"
    return "not_in_config_mode"


def refusal(state: ApiState, cmd: CommandSpec, args: Mapping[str, Any], spec: ApiSpec | None = None) -> str | None:
    """The `error_policy` situation a formally valid request is refused with in `state`, or None if accepted.

    Order: mode, then `project_loaded`, then the robot's existence (when the project's robots are known), then
    the robot words in `REQUIRE_ORDER`. `spec` is accepted for symmetry with callers that map the situation to
    a code; the decision itself needs only the command's spec facts.
    """
    del spec
    why = mode_refusal(state.mode, cmd)
    if why is not None:
        return why
    requires = cmd.requires.value
    if "project_loaded" in requires and not state.project_loaded:
        return "no_project_loaded"
    robot_name = args.get("robot_name") if cmd.arg("robot_name") is not None else None
    if isinstance(robot_name, str):
        if state.project_robots is not None and robot_name not in state.project_robots:
            return "robot_not_found"
        for word, situation in REQUIRE_ORDER[1:]:
            if word in requires and not state.robot(robot_name).has(word):
                return situation
    return None


def mode_after(state: ApiState, command_name: str) -> Mode:
    """The mode after `command_name` succeeded in `state`."""
    move = MODE_TRANSITIONS.get(command_name)
    if move is not None and state.mode in move[0]:
        return move[1]
    return state.mode


# ------------------------------------------------------------------------------------------------- transitions


def _names(state: ApiState, scope: Scope, args: Mapping[str, Any]) -> Iterable[str]:
    if scope is Scope.NAMED:
        name = args.get("robot_name")
        return [name] if isinstance(name, str) else []
    names = set(state.project_robots or ()) | set(state.robots)
    if scope is Scope.ACTIVE:
        return [n for n in names if state.robot(n).active]
    return names


def _set(rs: RobotState, active: bool | None = None, connected: bool | None = None,
         control: bool | None = None) -> RobotState:
    return RobotState(
        rs.active if active is None else active,
        rs.connected if connected is None else connected,
        rs.control if control is None else control,
    )


def _apply_effect(state: ApiState, effect: RobotEffect, args: Mapping[str, Any]) -> ApiState:
    robots = dict(state.robots)
    for n in _names(state, effect.scope, args):
        robots[n] = _set(state.robot(n), effect.active, effect.connected, effect.control)
    others = state.others
    if effect.scope is not Scope.NAMED and (effect.scope is Scope.ALL or others.active):
        others = _set(others, effect.active, effect.connected, effect.control)
    return replace(state, robots=robots, others=others)


def _map_all(state: ApiState, fn: Any) -> ApiState:
    names = set(state.project_robots or ()) | set(state.robots)
    return replace(state, robots={n: fn(state.robot(n)) for n in names}, others=fn(state.others))


def load_project(state: ApiState, project: str, robots: Iterable[str] | None = None) -> ApiState:
    """State after LoadProject of `project` (its robot names when known)."""
    inactive = state.stored_inactive.get(project, frozenset())
    names = None if robots is None else frozenset(robots)
    per = {n: RobotState(active=n not in inactive) for n in (names or ())} | {
        n: RobotState(active=False) for n in inactive
    }
    return replace(state, project=project, project_robots=names, robots=per, others=DISCONNECTED)


def apply_success(state: ApiState, command_name: str, args: Mapping[str, Any],
                  project_robots: Iterable[str] | None = None) -> ApiState:
    """The state after `command_name` (canonical spelling) succeeded with coerced `args`.

    `project_robots`: for LoadProject, the loaded project's robot names when the caller knows them.
    """
    name = command_name
    if name not in STATE_COMMANDS:
        return state
    if name == "LoadProject":
        return load_project(state, str(args.get("project_name")), project_robots)
    if name == "UnloadProject":
        return replace(state, project=None, project_robots=None, robots={}, others=DISCONNECTED)
    if name == "Shutdown":
        return replace(state, shut_down=True)
    new_mode = mode_after(state, name)
    s = state
    if name == "EnterOperationMode" and state.mode is Mode.CONFIG:
        connect = args.get("connect", True) is not False

        def op(rs: RobotState) -> RobotState:
            conn = rs.connected or (connect and rs.active)
            return RobotState(rs.active, conn, conn)

        s = _map_all(s, op)
    elif name == "ClearFaults":
        if state.mode is not Mode.FAULT:
            return state  # accepted outside FAULT as a no-op
        reset = args.get("reset_connection", True) is not False
        s = _map_all(s, lambda rs: RobotState(rs.active, rs.connected or (reset and rs.active), False))
    elif name == "ActivateRobots":
        listed = frozenset(str(n) for n in args.get("robot_names") or ())
        known = set(s.project_robots or ()) | set(s.robots) | listed

        def act(n: str) -> RobotState:
            rs = s.robot(n)
            return rs if n in listed and rs.active else RobotState(active=n in listed)

        s = replace(s, robots={n: act(n) for n in known}, others=RobotState(active=False))
        if s.project is not None:
            inactive = frozenset(n for n in known if n not in listed)
            s = replace(s, stored_inactive={**s.stored_inactive, s.project: inactive})
    elif name in ROBOT_EFFECTS:
        if name == "EnterConfigurationMode" and state.mode is not Mode.OPERATION:
            return state
        s = _apply_effect(s, ROBOT_EFFECTS[name], args)
        if name == "DeactivateRobot" and s.project is not None:
            gone = s.stored_inactive.get(s.project, frozenset()) | {str(args.get("robot_name"))}
            s = replace(s, stored_inactive={**s.stored_inactive, s.project: gone})
    return replace(s, mode=new_mode) if new_mode is not s.mode else s


def enter_fault(state: ApiState) -> ApiState:
    """A controller fault (not a command): FAULT from any mode; RTR loses control of every robot."""
    s = _map_all(state, lambda rs: RobotState(rs.active, rs.connected, False))
    return replace(s, mode=FAULT_TRANSITION[1])


__all__ = [
    "DISCONNECTED",
    "FAULT_TRANSITION",
    "MODE_TRANSITIONS",
    "REQUIRE_ORDER",
    "RESETS_SETTINGS",
    "ROBOT_EFFECTS",
    "STATE_COMMANDS",
    "ApiState",
    "RobotEffect",
    "RobotState",
    "Scope",
    "apply_success",
    "effect_at",
    "enter_fault",
    "load_project",
    "mode_after",
    "mode_refusal",
    "refusal",
]
