"""The shared mode/robot state table (analyzer/protocol/modes.py), driven by the real spec."""

from __future__ import annotations

from typing import Any

import pytest

from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import Mode, ReplyKind
from analyzer.protocol.modes import (
    ApiState,
    RobotState,
    apply_success,
    effect_at,
    enter_fault,
    mode_after,
    refusal,
)

SPEC = load_spec()


def cmd(name: str) -> Any:
    c = SPEC.command(name)
    assert c is not None
    return c


def run(state: ApiState, *steps: tuple[str, dict[str, Any]]) -> ApiState:
    for name, args in steps:
        why = refusal(state, cmd(name), args, SPEC)
        assert why is None, f"{name} refused: {why}"
        state = apply_success(state, name, args, project_robots=("robot1", "robot2") if name == "LoadProject" else None)
    return state


LOADED = run(ApiState(), ("LoadProject", {"project_name": "demo"}))
OPER = run(LOADED, ("EnterOperationMode", {"connect": True}))


@pytest.mark.parametrize(
    ("state", "name", "args", "situation"),
    [
        (ApiState(), "Move", {"robot_name": "robot1"}, "not_in_operation_mode"),
        (ApiState(), "UnloadProject", {}, "no_project_loaded"),
        (ApiState(), "EnterOperationMode", {}, "no_project_loaded"),
        (ApiState(), "EnterConfigurationMode", {}, "not_in_operation_mode"),
        (ApiState(), "GetMode", {}, None),
        (ApiState(), "ClearFaults", {}, None),
        (OPER, "LoadProject", {"project_name": "x"}, "not_in_config_mode"),
        (OPER, "Move", {"robot_name": "robot1"}, None),
        (OPER, "Move", {"robot_name": "nobody"}, "robot_not_found"),
        (OPER, "Move", {"robot_name": "null"}, "robot_not_found"),
        (enter_fault(OPER), "Move", {"robot_name": "robot1"}, "in_fault"),
        (enter_fault(OPER), "GetMode", {}, None),
        (enter_fault(OPER), "LoadProject", {"project_name": "x"}, "in_fault"),
        (LOADED, "GetJointConfiguration", {"robot_name": "robot1"}, "robot_not_connected"),
        (run(OPER, ("ReleaseControl", {"robot_name": "robot1"})), "Move", {"robot_name": "robot1"}, "no_control"),
        (run(OPER, ("ReleaseControl", {"robot_name": "robot1"})), "Move", {"robot_name": "robot2"}, None),
        (run(LOADED, ("DeactivateRobot", {"robot_name": "robot1"}), ("EnterOperationMode", {})), "Move",
         {"robot_name": "robot1"}, "robot_not_active"),
        (run(LOADED, ("EnterOperationMode", {"connect": False})), "Move", {"robot_name": "robot1"},
         "robot_not_connected"),
    ],
)
def test_refusal(state: ApiState, name: str, args: dict[str, Any], situation: str | None) -> None:
    assert refusal(state, cmd(name), args, SPEC) == situation
    if situation is not None:
        assert SPEC.policy_code(situation) > 0


def test_mode_transitions() -> None:
    assert mode_after(ApiState(), "EnterOperationMode") is Mode.OPERATION
    assert mode_after(OPER, "EnterConfigurationMode") is Mode.CONFIG
    assert mode_after(enter_fault(OPER), "ClearFaults") is Mode.CONFIG
    assert mode_after(OPER, "ClearFaults") is Mode.OPERATION  # no-op outside FAULT
    assert mode_after(OPER, "Move") is Mode.OPERATION
    assert enter_fault(ApiState()).mode is Mode.FAULT


def test_effect_at_follows_seq() -> None:
    assert effect_at(cmd("EnterOperationMode")) is ReplyKind.RESPONSE  # no DelayedResponse (vendor client)
    assert effect_at(cmd("CreateTarget")) is ReplyKind.DELAYED
    assert effect_at(cmd("EnterConfigurationMode")) is ReplyKind.RESPONSE
    assert effect_at(cmd("LoadProject")) is ReplyKind.DELAYED


def test_operation_mode_connects_and_controls() -> None:
    assert OPER.mode is Mode.OPERATION
    assert OPER.robot("robot1") == RobotState(True, True, True)
    back = run(OPER, ("EnterConfigurationMode", {}))
    assert back.mode is Mode.CONFIG
    assert back.robot("robot1") == RobotState(True, True, False)
    off = run(back, ("Disconnect", {}))
    assert off.robot("robot2") == RobotState(True, False, False)
    on = run(off, ("Connect", {}))
    assert on.robot("robot2").connected


def test_control_words() -> None:
    s = run(OPER, ("ReleaseControl", {"robot_name": "robot1"}))
    assert not s.robot("robot1").control and s.robot("robot2").control
    s = run(s, ("AcquireControl", {"robot_name": "robot1"}))
    assert s.robot("robot1").control


def test_clear_faults_reset_connection() -> None:
    f = enter_fault(run(LOADED, ("EnterOperationMode", {"connect": False})))
    assert run(f, ("ClearFaults", {"reset_connection": True})).robot("robot1").connected
    cleared = run(f, ("ClearFaults", {"reset_connection": False}))
    assert cleared.mode is Mode.CONFIG and not cleared.robot("robot1").connected


def test_load_unload_reset_and_activation_persists() -> None:
    s = run(LOADED, ("DeactivateRobot", {"robot_name": "robot2"}))
    assert not s.robot("robot2").active
    s = run(s, ("UnloadProject", {}))
    assert s.project is None and s.robots == {}
    s = run(s, ("LoadProject", {"project_name": "demo"}))
    assert not s.robot("robot2").active and s.robot("robot1").active  # stored on disk
    s = run(s, ("ActivateRobots", {"robot_names": ["robot1", "robot2"]}))
    assert s.robot("robot2").active
    s = run(s, ("ActivateRobots", {"robot_names": ["robot2"]}))
    assert not s.robot("robot1").active


def test_unknown_robots_for_offline_checker() -> None:
    """Without the project's robot names, words are tracked through `others`."""
    s = apply_success(ApiState(), "LoadProject", {"project_name": "p"})
    assert s.project_robots is None
    s = apply_success(s, "EnterOperationMode", {"connect": True})
    assert refusal(s, cmd("Move"), {"robot_name": "anything"}, SPEC) is None
    s = apply_success(s, "ReleaseControl", {"robot_name": "r9"})
    assert refusal(s, cmd("Move"), {"robot_name": "r9"}, SPEC) == "no_control"
    assert refusal(s, cmd("Move"), {"robot_name": "r8"}, SPEC) is None


def test_shutdown() -> None:
    assert run(LOADED, ("Shutdown", {})).shut_down


def test_every_command_apply_success_handles_is_a_state_command() -> None:
    """apply_success returns early for names outside STATE_COMMANDS (the checker's fast path relies on it):
    a branch for a new command must not be skipped silently because the set was not extended."""
    import ast

    from analyzer import native
    from analyzer.protocol import modes

    source = native.source_path(modes.__name__).read_text()  # (a compiled module has no source of its own)
    tree = next(n for n in ast.walk(ast.parse(source)) if isinstance(n, ast.FunctionDef) and n.name == "apply_success")
    named = {c.value for node in ast.walk(tree) if isinstance(node, ast.Compare)
             for c in ast.walk(node) if isinstance(c, ast.Constant) and isinstance(c.value, str)}
    named |= {c.value for node in ast.walk(tree) if isinstance(node, ast.Compare)
              for c in node.comparators if isinstance(c, ast.Tuple | ast.Set)
              for c in c.elts if isinstance(c, ast.Constant)}
    known = set(SPEC.commands)
    assert named & known, "the AST walk found no command names"
    assert named & known <= modes.STATE_COMMANDS
    for name in sorted(known - modes.STATE_COMMANDS):
        assert apply_success(OPER, name, {"robot_name": "robot1"}) is OPER, name
