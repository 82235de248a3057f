"""What a replay sends and waits for, decided from the original conversation alone (sans-IO).

How this works: every client line of the selected connections becomes a `Step`, in the original's global send
order, with its exact wire bytes and its offset from the start of the original session. For `lockstep` each step
also carries the waits a careful client makes before sending it: the replies the original client had *received*
before it sent this line — the Response of the previous request and, where a request announced a seq, its
DelayedResponse when the original waited for it (a PLC waits for the move to end before the next move, or before
reading the joints). Replies the original only got later (pipelined requests, moves queued behind each other,
a CancelMove sent mid-move) are not waited for, so the replayed controller sees the same interleaving. Each wait
has a timeout scaled from the original reply's latency, so a controller that never answers costs a bounded time.
Waits span connections, because one controller's state is shared: a second connection's GetMode sent after the
first connection's EnterOperationMode finished waits for it too.

`check_target()` is the safety gate: replay moves a real robot when pointed at a real controller.
"""

from __future__ import annotations

import ipaddress
from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum

from analyzer.protocol.records import ClosedBy
from analyzer.replay.conversation import Conversation, RequestLine

_NS = 1_000_000_000


class Timing(Enum):
    LOCKSTEP = "lockstep"
    RECORDED = "recorded"


class WaitKind(Enum):
    RESPONSE = "response"
    DELAYED = "delayed"


class PlanError(ValueError):
    """The replay cannot be planned (a selected connection is not in the capture, nothing to send)."""


@dataclass(frozen=True, slots=True)
class WaitPolicy:
    """How long to wait for a reply the original got: factor x its original latency + min_s, at most max_s."""

    factor: float = 4.0
    min_s: float = 1.0
    max_s: float = 60.0

    def timeout(self, latency_ns: int) -> float:
        return min(self.max_s, self.factor * max(0, latency_ns) / _NS + self.min_s)


@dataclass(frozen=True, slots=True)
class Wait:
    """Before a step: the reply of kind `kind` to request (`connection`, `index`) must have arrived."""

    connection: int  # original connection number
    index: int
    kind: WaitKind
    timeout_s: float


@dataclass(frozen=True, slots=True)
class Step:
    connection: int  # original connection number
    index: int  # line index within the original connection's client direction
    wire: bytes
    offset_ns: int  # original send time minus the session start
    topic: str | None
    is_move: bool
    answerable: bool
    waits: tuple[Wait, ...] = ()


@dataclass(frozen=True, slots=True)
class PlannedConnection:
    number: int  # original connection number
    open_offset_ns: int
    end_offset_ns: int  # original close (or last line) minus the session start
    closed_by_controller: bool
    final_waits: tuple[Wait, ...]  # replies the original got after its last line, before the close
    requests: int
    moves: int
    oversize: int
    unparsed: int  # lines that are not a request the spec knows (garbage, unknown topics)


@dataclass(frozen=True, slots=True)
class ReplayPlan:
    source: str
    timing: Timing
    rate: float
    connections: tuple[PlannedConnection, ...]
    steps: tuple[Step, ...]  # global original send order

    @property
    def requests(self) -> int:
        return len(self.steps)

    @property
    def moves(self) -> int:
        return sum(1 for s in self.steps if s.is_move)

    @property
    def duration_ns(self) -> int:
        ends = [c.end_offset_ns for c in self.connections] + [s.offset_ns for s in self.steps]
        return max(ends, default=0)

    def step_waits(self) -> int:
        return sum(len(s.waits) for s in self.steps)


def _reply_waits(rl: RequestLine, after_ns: int | None, until_ns: int | None, policy: WaitPolicy) -> list[
    tuple[int, Wait]
]:
    """Waits for rl's replies that arrived in (after_ns, until_ns] in the original (until None: any time)."""
    out: list[tuple[int, Wait]] = []
    for kind, t in ((WaitKind.RESPONSE, rl.response_ns), (WaitKind.DELAYED, rl.delayed_ns)):
        if t is None:
            continue
        if kind is WaitKind.DELAYED and not rl.announced:
            continue  # an error DelayedResponse matched by id: nothing a replay can wait on by seq
        if (after_ns is None or t > after_ns) and (until_ns is None or t <= until_ns):
            out.append((t, Wait(rl.connection, rl.index, kind, policy.timeout(t - rl.time_ns))))
    return out


def plan_replay(
    conversation: Conversation,
    source: str,
    connections: Sequence[int] | None = None,
    timing: Timing = Timing.LOCKSTEP,
    rate: float = 1.0,
    policy: WaitPolicy | None = None,
) -> ReplayPlan:
    """The steps replaying `connections` (default: every connection that sent or got a line) of a capture."""
    if rate <= 0:
        raise PlanError("--rate must be positive")
    policy = policy or WaitPolicy()
    known = sorted(n for n, c in conversation.connections.items() if c.requests or c.open_ns is not None)
    if connections:
        missing = [n for n in connections if n not in conversation.connections]
        if missing:
            have = ", ".join(map(str, known)) or "none"
            raise PlanError(f"connection {missing[0]} is not in the capture (it has: {have})")
        chosen = sorted(set(connections))
    else:
        chosen = known
    if not chosen:
        raise PlanError("the capture holds no connection to replay")
    logs = [conversation.connections[n] for n in chosen]
    firsts = [t for c in logs for t in (c.open_ns, c.requests[0].time_ns if c.requests else None) if t is not None]
    start = min(firsts) if firsts else 0
    lines = sorted((rl for c in logs for rl in c.requests), key=lambda r: (r.time_ns, r.connection, r.index))
    replies = sorted((tw for rl in lines for tw in _reply_waits(rl, None, None, policy)), key=lambda tw: tw[0])
    steps: list[Step] = []
    next_reply = 0
    for rl in lines:
        waits: list[Wait] = []
        if timing is Timing.LOCKSTEP:
            # every reply the original had received before sending this line (a reply follows its request)
            while next_reply < len(replies) and replies[next_reply][0] <= rl.time_ns:
                waits.append(replies[next_reply][1])
                next_reply += 1
        steps.append(Step(rl.connection, rl.index, rl.wire, rl.time_ns - start, rl.topic, rl.is_move,
                          rl.answerable, tuple(waits)))
    planned = []
    for c in logs:
        last = c.requests[-1].time_ns if c.requests else None
        end_ns = c.close_ns if c.close_ns is not None else (c.last_ns if c.last_ns is not None else start)
        final: list[tuple[int, Wait]] = []
        for rl in c.requests:
            final.extend(_reply_waits(rl, last, end_ns, policy))
        final.sort(key=lambda tw: tw[0])
        planned.append(PlannedConnection(
            c.number,
            (c.open_ns if c.open_ns is not None else (c.requests[0].time_ns if c.requests else start)) - start,
            end_ns - start,
            c.closed_by is ClosedBy.CONTROLLER,
            tuple(w for _, w in final),
            len(c.requests),
            sum(1 for r in c.requests if r.is_move),
            sum(1 for r in c.requests if r.oversize),
            sum(1 for r in c.requests if r.answerable and r.topic is None),
        ))
    return ReplayPlan(source, timing, rate, tuple(planned), tuple(steps))


def describe(plan: ReplayPlan, target: str) -> str:
    """What the replay will send, printed before anything is sent."""
    total = sum(len(s.wire) for s in plan.steps)
    span = plan.duration_ns / _NS
    timing = (f"recorded at --rate {plan.rate:g} (~{span / plan.rate:.1f} s)" if plan.timing is Timing.RECORDED
              else "lockstep")
    head = (f"replay {plan.source} -> {target}: {len(plan.connections)} connection(s), {plan.requests} line(s), "
            f"{plan.moves} move(s), {total} bytes; the original took {span:.1f} s; timing {timing}")
    rows = [head]
    for c in plan.connections:
        extra = []
        if c.oversize:
            extra.append(f"{c.oversize} oversize")
        if c.unparsed:
            extra.append(f"{c.unparsed} not a known request")
        rows.append(f"  connection {c.number}: {c.requests} line(s), {c.moves} move(s)"
                    + (f" ({', '.join(extra)})" if extra else ""))
    return "\n".join(rows)


def check_target(host: str, is_simulator: bool, i_understand: bool) -> str | None:
    """None when replaying toward `host` is allowed, else the reason it is refused (nothing was connected)."""
    if is_simulator or i_understand:
        return None
    if host.lower() in ("localhost", "localhost."):
        return None
    try:
        ip = ipaddress.ip_address(host.strip("[]"))
    except ValueError:
        return (f"{host} is a host name, not the simulator or a loopback address; replay moves a real robot on a "
                "real controller: pass --i-understand-this-moves-robots to replay toward it")
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    if ip.is_loopback:
        return None
    return (f"{host} is not the simulator or a loopback address; replay moves a real robot on a real controller: "
            "pass --i-understand-this-moves-robots to replay toward it")
