"""RP4xx: the moves a PLC really sent, replayed against the cell model (`check --cell CELL.yaml`).

The ten rules share one replay (analyzer.motion.KinematicReplay), so one set of units implements them all, as
the RP3xx tracker's does: `_follow_*` feed the replay every request, reply and connection setting of the run
(registered for each of the ten rules on the `request`, `reply` and `setting` hooks, so the replay state is
complete whichever of them are selected), and `_report` emits its findings at the end of an offline check (the
`capture` hook) through `ctx.emit`, which applies configuration and the assumed-fact cap; RP4xx therefore does
not run in the proxy's live checker. They run only when the run has a cell (`ctx.cell`): without one every unit
returns at once, and numpy, pinocchio and coal are never imported. See docs/kinematics.md.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import ReplyEvent, RequestEvent, SettingEvent

if TYPE_CHECKING:  # imported when a cell is given: it brings numpy, pinocchio and coal
    from analyzer.motion import KinematicReplay

RP4_SYMBOLS = (
    "joint-limit-violation", "collision", "clearance-below-margin", "tcp-pose-mismatch", "goal-not-reached",
    "linear-speed-exceeded", "unreachable-pose", "unknown-target", "suspicious-units", "path-not-observed",
)


class _State:
    __slots__ = ("done", "replay")

    def __init__(self, replay: KinematicReplay) -> None:
        self.replay = replay
        self.done = False


def _state(ctx: Context) -> _State | None:
    st: _State | None = ctx.state.get(__name__)
    if st is None and ctx.cell is not None:
        from analyzer.motion import KinematicReplay

        st = ctx.state[__name__] = _State(KinematicReplay(ctx.cell, ctx.spec))
    return st


def motion_replay(ctx: Context) -> KinematicReplay | None:
    """This run's replay (None without a cell): set its `trace` to [] before feeding to get per-move samples."""
    st = _state(ctx)
    return None if st is None else st.replay


def _follow_setting(ctx: Context, ev: SettingEvent) -> None:
    if ctx.cell is None:
        return
    st = _state(ctx)
    if st is not None and ev.name == "units" and len(ev.value) == 2:
        st.replay.set_units(ev.connection, ev.value[0], ev.value[1])


def _follow_request(ctx: Context, ev: RequestEvent) -> None:
    if ctx.cell is None:
        return
    st = _state(ctx)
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


def _follow_reply(ctx: Context, ev: ReplyEvent) -> None:
    if ctx.cell is None:
        return
    st = _state(ctx)
    if st is None:
        return
    p = ev.request
    seq = ev.seq_state.seq if ev.seq_state is not None else ev.reply.seq
    st.replay.on_reply(ev.connection, ev.line, ev.time_ns, ev.reply, p.connection if p else None,
                       p.line if p else None, seq)


def _report(ctx: Context, _read: object) -> None:
    st = _state(ctx)
    if st is None or st.done:
        return  # no cell: the RP4xx rules do not run
    st.done = True
    st.replay.finish()
    by_symbol: dict[str, list[Any]] = {}
    for f in st.replay.findings:
        by_symbol.setdefault(f.symbol, []).append(f)
    for symbol in RP4_SYMBOLS:
        for f in by_symbol.get(symbol, ()):
            ctx.emit(symbol, f.message, confidence=f.confidence, connection=f.connection, line=f.line,
                     direction="client" if f.line is not None else None, time_ns=f.time_ns, topic=f.topic, id=f.id,
                     evidence=f.evidence, key=f.key, related_line=f.related_line,
                     related_direction=f.related_direction)


for _symbol in RP4_SYMBOLS:
    rule(_symbol, "request")(_follow_request)
    rule(_symbol, "reply")(_follow_reply)
    rule(_symbol, "setting")(_follow_setting)
    rule(_symbol, "capture")(_report)
