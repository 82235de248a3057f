"""The asyncio edge of replay: run a `ReplayPlan` through the `record` proxy toward a controller.

How this works: a `Proxy` with the recorder tap listens on an ephemeral loopback port in front of the upstream, so
the new capture is written by exactly the code `record` uses. One `ReplayClient` (an `analyzer.replay.client.LineClient`;
all of them feed one `LivePairing`, the checker's reply lifecycle) per planned connection connects to that proxy;
connections are opened one at a time in plan order, so the proxy numbers them 1, 2, ... in the order the metadata
records (`replay_connections`). One task walks the timeline (opens, steps, closes, in original order):

- lockstep: before each step, await its waits (replies the original had by then), each bounded by its timeout;
- recorded: sleep until `t0 + offset / rate` — every deadline is computed from the start, never by adding up
  delays, so lateness does not accumulate — `asyncio.sleep` to 0.3 ms before, then yielding until due, on an
  event loop over select(2), whose timeout has microsecond granularity (epoll's is a millisecond, rounded up);
  the garbage collector is paused meanwhile. Send times are measured right before the write.

A connection whose controller closed it gets no more steps (they are counted as not sent). Closing a connection
first awaits the replies the original got after its last line (in `recorded` mode in the background, so the
timeline is not held up), and, if the controller closed it originally, the controller's close.
"""

from __future__ import annotations

import asyncio
import contextlib
import gc
import selectors
import sys
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field

from analyzer.capture.writer import CaptureWriter
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.server import Proxy
from analyzer.proxy.tap import Tap
from analyzer.replay.client import ClientError, LineClient
from analyzer.replay.conversation import LivePairing, RequestLine
from analyzer.replay.plan import PlannedConnection, ReplayPlan, Step, Timing, Wait, WaitKind
from analyzer.sim.faults import Fault
from analyzer.taps import build_taps
from analyzer.taps.recorder import RecorderTap

_NS = 1_000_000_000
_SPIN_S = 0.0003  # the last stretch before a deadline is spent yielding to the loop, not sleeping
_EOF_WAIT_S = 1.0


@dataclass(frozen=True, slots=True)
class SentLine:
    connection: int  # original connection number
    index: int
    scheduled_s: float  # offset from the replay's start the plan asked for (recorded timing), else 0
    sent_s: float  # measured offset from the replay's start, just before the write


@dataclass(frozen=True, slots=True)
class ReplayResult:
    sent: tuple[SentLine, ...]
    not_sent: int  # steps skipped because their connection was already closed by the controller
    timeouts: tuple[Wait, ...]  # waits that ran out
    files: tuple[str, ...]
    recorder_error: str | None
    connection_map: tuple[int, ...]  # original connection number of new connection 1, 2, ...
    duration_s: float
    refused: int = 0  # connections the upstream refused or could not be reached for


def connection_order(plan: ReplayPlan) -> tuple[int, ...]:
    """Original connection numbers in the order the replay opens them (= new connection 1, 2, ...)."""
    return tuple(c.number for c in sorted(plan.connections, key=lambda c: (c.open_offset_ns, c.number)))


class ReplayClient(LineClient):
    """LineClient that sends recorded bytes as they are, numbered as in the original (the pairing's key and the
    plan's waits' connection), into the run's shared `LivePairing`."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, spec: ApiSpec,
                 number: int, pairing: LivePairing) -> None:
        self.lines: dict[int, RequestLine] = {}
        super().__init__(reader, writer, spec, pairing, number)

    @property
    def closed(self) -> bool:
        return self._closed or self._writer.is_closing()

    def write_step(self, step: Step) -> None:
        self.lines[step.index] = self._write(step.wire, step.index, step.topic, step.answerable)

    def satisfied(self, wait: Wait) -> bool:
        rl = self.lines.get(wait.index)
        if rl is None:
            return True  # never sent (the connection closed first): nothing will come
        # settled: the checker linked it for good (its DelayedResponse came, it was not announced, or it was
        # skipped by a later request's Response): nothing more will come
        if wait.kind is WaitKind.RESPONSE:
            return rl.response is not None or rl.settled
        return rl.settled

    async def await_reply(self, wait: Wait) -> bool:
        """True when the reply came (or cannot come any more because it was not announced), False on timeout."""
        try:
            await self._until(lambda: self.satisfied(wait), wait.timeout_s)
        except ClientError:
            return self.satisfied(wait) or self._closed
        return True

    async def await_eof(self, timeout: float) -> None:
        with contextlib.suppress(ClientError):
            await self._until(lambda: False, timeout)


async def _sleep_until(loop: asyncio.AbstractEventLoop, deadline: float) -> None:
    left = deadline - loop.time()
    if left > _SPIN_S:
        await asyncio.sleep(left - _SPIN_S)
    while loop.time() < deadline:
        await asyncio.sleep(0)


@dataclass
class _Run:
    plan: ReplayPlan
    spec: ApiSpec
    proxy_port: int
    pairing: LivePairing
    clients: dict[int, ReplayClient] = field(default_factory=dict)
    sent: list[SentLine] = field(default_factory=list)
    timeouts: list[Wait] = field(default_factory=list)
    not_sent: int = 0
    closers: list[asyncio.Task[None]] = field(default_factory=list)


async def _open(run: _Run, c: PlannedConnection) -> None:
    reader, writer = await asyncio.open_connection("127.0.0.1", run.proxy_port)
    run.clients[c.number] = ReplayClient(reader, writer, run.spec, c.number, run.pairing)


async def _close(run: _Run, c: PlannedConnection) -> None:
    client = run.clients.get(c.number)
    if client is None:
        return
    for w in c.final_waits:
        if not client.closed and not await client.await_reply(w):
            run.timeouts.append(w)
    if c.closed_by_controller and not client.closed:
        await client.await_eof(_EOF_WAIT_S)
    await client.close()


async def _run_timeline(run: _Run, t0: float) -> None:
    loop = asyncio.get_running_loop()
    plan = run.plan
    recorded = plan.timing is Timing.RECORDED
    by_number = {c.number: c for c in plan.connections}
    # (offset, order, kind, payload): opens before steps before closes at one instant
    timeline: list[tuple[int, int, int, PlannedConnection | Step]] = []
    for c in plan.connections:
        timeline.append((c.open_offset_ns, 0, 0, c))
    for i, s in enumerate(plan.steps):
        timeline.append((s.offset_ns, 1, i, s))
    last_step = {s.connection: s.offset_ns for s in plan.steps}
    for c in plan.connections:
        timeline.append((max(c.end_offset_ns, last_step.get(c.number, 0)), 2, c.number, c))
    timeline.sort(key=lambda e: (e[0], e[1], e[2]))
    opened: set[int] = set()
    for offset, order, _, item in timeline:
        due = t0 + offset / _NS / plan.rate
        if recorded:
            await _sleep_until(loop, due)
        if order == 0:
            assert isinstance(item, PlannedConnection)
            await _open(run, item)
            opened.add(item.number)
        elif order == 1:
            assert isinstance(item, Step)
            if not recorded:
                for w in item.waits:
                    waiter = run.clients.get(w.connection)
                    if waiter is not None and not waiter.closed and not await waiter.await_reply(w):
                        run.timeouts.append(w)
            client = run.clients.get(item.connection)
            if client is None or client.closed:
                run.not_sent += 1
                continue
            now = loop.time()
            client.write_step(item)
            run.sent.append(SentLine(item.connection, item.index, (due - t0) if recorded else 0.0, now - t0))
            if not recorded:
                with contextlib.suppress(ConnectionError, OSError):
                    await client._writer.drain()
        else:
            assert isinstance(item, PlannedConnection)
            c = by_number[item.number]
            if recorded:
                run.closers.append(asyncio.ensure_future(_close(run, c)))
            else:
                await _close(run, c)
    if run.closers:
        await asyncio.gather(*run.closers, return_exceptions=True)


async def replay_session(
    plan: ReplayPlan,
    upstream: tuple[str, int],
    writer: CaptureWriter,
    spec: ApiSpec,
    console: Tap | None = None,
) -> ReplayResult:
    """Replay `plan` toward `upstream` through a recording proxy; the writer is closed when this returns."""
    taps = build_taps(RecorderTap(writer), console) if console is not None else [RecorderTap(writer)]
    proxy = Proxy(("127.0.0.1", 0), upstream, taps)
    try:
        await proxy.start()
    except BaseException:
        writer.close()
        raise
    order = connection_order(plan)
    ordered = ReplayPlan(plan.source, plan.timing, plan.rate,
                         tuple(next(c for c in plan.connections if c.number == n) for n in order), plan.steps)
    run = _Run(ordered, spec, proxy.port, LivePairing(spec))
    loop = asyncio.get_running_loop()
    recorded = plan.timing is Timing.RECORDED
    gc_was_enabled = gc.isenabled()
    if recorded:
        # a full collection of a big heap stops the loop for milliseconds: collect now, then not while sending
        # (the replay itself makes few reference cycles; collection resumes when it ends)
        gc.collect()
        gc.disable()
    t0 = loop.time() + 0.05  # a moment to settle, so the first deadline is not already late
    try:
        await _run_timeline(run, t0)
    finally:
        if recorded and gc_was_enabled:
            gc.enable()
        for client in run.clients.values():
            with contextlib.suppress(Exception):
                await client.close()
        await proxy.stop()
    return ReplayResult(tuple(run.sent), run.not_sent, tuple(run.timeouts), tuple(str(p) for p in writer.paths),
                        writer.error, order, max(0.0, loop.time() - t0), proxy.stats.refused)


async def replay_to(
    plan: ReplayPlan,
    upstream: tuple[str, int] | None,
    open_writer: Callable[[str], CaptureWriter],
    spec: ApiSpec,
    console: Tap | None = None,
    sim_faults: Iterable[Fault] = (),
    sim_speedup: float = 1.0,
) -> ReplayResult:
    """Replay toward `upstream`, or (None) toward an in-process simulator started for the run.
    `open_writer(upstream_label)` creates the capture writer once the upstream is known."""
    sim = None
    if upstream is None:
        from analyzer.sim.server import start_sim

        sim = await start_sim("127.0.0.1", 0, faults=sim_faults, speedup=sim_speedup)
        upstream = (sim.host, sim.port)
    try:
        writer = open_writer(f"{upstream[0]}:{upstream[1]}")
        return await replay_session(plan, upstream, writer, spec, console)
    finally:
        if sim is not None:
            await sim.close()


def run_replay(
    plan: ReplayPlan,
    upstream: tuple[str, int] | None,
    open_writer: Callable[[str], CaptureWriter],
    spec: ApiSpec,
    console: Tap | None = None,
    sim_faults: Iterable[Fault] = (),
    sim_speedup: float = 1.0,
) -> ReplayResult:
    """Blocking entry point of the `replay` command."""
    sys.setswitchinterval(0.0005)  # as `record`: the writer thread must not delay replies by 5 ms GIL slices
    with asyncio.Runner(loop_factory=event_loop_factory(plan)) as runner:
        return runner.run(replay_to(plan, upstream, open_writer, spec, console, sim_faults, sim_speedup))


def event_loop_factory(plan: ReplayPlan) -> Callable[[], asyncio.AbstractEventLoop] | None:
    """For recorded timing, an event loop on select(2): epoll and poll wait in whole milliseconds (rounded up),
    select in microseconds, so timers fire within tens of microseconds without spinning the CPU."""
    if plan.timing is not Timing.RECORDED or not hasattr(selectors, "SelectSelector"):
        return None
    return lambda: asyncio.SelectorEventLoop(selectors.SelectSelector())


def send_errors(result: ReplayResult) -> Sequence[float]:
    """Lateness of each send against its schedule, in seconds (recorded timing)."""
    return [s.sent_s - s.scheduled_s for s in result.sent]
