"""RP4xx kinematic and collision replay: the moves a PLC really sent, replayed against the cell model.

Runs only when a cell is given (`check --cell CELL.yaml`, `Checker(..., cell=cell)`): then `install()` puts
two collectors in front of the checker's `request` and `reply` hooks — whatever rules are selected, so the
replay state is complete — and they feed `analyzer.kinematics.KinematicReplay`. The ten catalog rules are
registered on the `capture` hook (end of an offline check): each emits the replay's findings of its own symbol
through `ctx.emit`, which applies configuration and the assumed-fact cap. Without a cell they do nothing.
See docs/kinematics.md.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import ReplyEvent, RequestEvent, SettingEvent

if TYPE_CHECKING:  # loaded by install(), only when a cell is given: it brings numpy, pinocchio and coal
    from analyzer.kinematics.replay import KinematicReplay

RP4_SYMBOLS = (
    "joint-limit-violation", "collision", "clearance-below-margin", "tcp-pose-mismatch", "goal-not-reached",
    "linear-speed-exceeded", "unreachable-pose", "unknown-target", "suspicious-units", "path-not-observed",
)


class _State:
    __slots__ = ("by_symbol", "done", "replay")

    def __init__(self, replay: KinematicReplay) -> None:
        self.replay = replay
        self.done = False
        self.by_symbol: dict[str, list[Any]] = {}


def install(ctx: Context, hooks: dict[str, list[Callable[[Context, Any], None]]]) -> None:
    """Attach a replay for `ctx.cell` to a checker's hook table (called by Checker when a cell is given)."""
    if ctx.cell is None:
        return
    from analyzer.kinematics.replay import KinematicReplay

    ctx.kinematics = _State(KinematicReplay(ctx.cell, ctx.spec))
    hooks.setdefault("request", []).insert(0, _on_request)
    hooks.setdefault("reply", []).insert(0, _on_reply)
    hooks.setdefault("setting", []).insert(0, _on_setting)


def _on_setting(ctx: Context, ev: SettingEvent) -> None:
    st: _State | None = ctx.kinematics
    if st is not None and ev.name == "units" and len(ev.value) == 2:
        st.replay.set_units(ev.connection, ev.value[0], ev.value[1])


def _on_request(ctx: Context, ev: RequestEvent) -> None:
    st: _State | None = ctx.kinematics
    c = ev.checked
    if st is None or c.command is None or c.request is None:
        return
    data = c.request.data
    keys: set[str] = set(data) if isinstance(data, dict) else set()
    moves = data.get("moves") if isinstance(data, dict) else None
    if isinstance(moves, list):  # what each CombinedMove segment wrote (its args have Move's defaults filled in)
        keys.update(f"moves[{i}].{k}" for i, seg in enumerate(moves) if isinstance(seg, dict) for k in seg)
    given = frozenset(keys)
    st.replay.on_request(ev.connection, ev.line.index, ev.time_ns, c.command.name, ev.id, ev.text, c.args,
                         c.rejected, given)


def _on_reply(ctx: Context, ev: ReplyEvent) -> None:
    st: _State | None = ctx.kinematics
    if st is None:
        return
    p = ev.request
    seq = ev.seq_state.seq if ev.seq_state is not None else ev.reply.seq
    st.replay.on_reply(ev.connection, ev.line, ev.time_ns, ev.reply, p.connection if p else None,
                       p.line if p else None, seq)


def _emit_symbol(ctx: Context, symbol: str) -> None:
    st: _State | None = ctx.kinematics
    if st is None:
        return  # no cell: the RP4xx rules do not run
    if not st.done:
        st.done = True
        st.replay.finish()
        for f in st.replay.findings:
            st.by_symbol.setdefault(f.symbol, []).append(f)
    for f in st.by_symbol.pop(symbol, ()):
        ctx.emit(symbol, f.message, confidence=f.confidence, connection=f.connection, line=f.line,
                 direction="client" if f.line is not None else None, time_ns=f.time_ns, topic=f.topic, id=f.id,
                 evidence=f.evidence, key=f.key, related_line=f.related_line, related_direction=f.related_direction)


@rule("joint-limit-violation", "capture")
def joint_limit_violation(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "joint-limit-violation")


@rule("collision", "capture")
def collision(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "collision")


@rule("clearance-below-margin", "capture")
def clearance_below_margin(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "clearance-below-margin")


@rule("tcp-pose-mismatch", "capture")
def tcp_pose_mismatch(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "tcp-pose-mismatch")


@rule("goal-not-reached", "capture")
def goal_not_reached(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "goal-not-reached")


@rule("linear-speed-exceeded", "capture")
def linear_speed_exceeded(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "linear-speed-exceeded")


@rule("unreachable-pose", "capture")
def unreachable_pose(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "unreachable-pose")


@rule("unknown-target", "capture")
def unknown_target(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "unknown-target")


@rule("suspicious-units", "capture")
def suspicious_units(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "suspicious-units")


@rule("path-not-observed", "capture")
def path_not_observed(ctx: Context, _report: object) -> None:
    _emit_symbol(ctx, "path-not-observed")
