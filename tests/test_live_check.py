"""The live checker tap: a real proxy on loopback in front of the simulator, the checker in its child process;
findings reach the console sink, repeats are grouped, missing replies fire on the timer, the bytes pass through
unchanged, a slow or crashing checker process does not hold forwarding up."""

from __future__ import annotations

import asyncio
import os
import statistics
import time
from typing import Any

from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig, Thresholds
from analyzer.protocol.loader import load_spec
from analyzer.protocol.records import ChunkFramer, ChunkRecord, ConnectionEvent, Direction, LineRecord
from analyzer.proxy.server import Proxy
from analyzer.proxy.tap import NoteLevel, ProxyInfo, Tap
from analyzer.sim.server import start_sim
from analyzer.taps import build_taps
from analyzer.taps.livecheck import LiveChecker
from tests.harness import feed_tap

SPEC = load_spec()


class Notes:
    def __init__(self) -> None:
        self.notes: list[tuple[str, NoteLevel]] = []

    def note(self, text: str, level: NoteLevel = NoteLevel.INFO) -> None:
        self.notes.append((text, level))


class Wire(Tap):
    """The lines of what the taps get, framed as the recorder frames them."""

    def __init__(self) -> None:
        self.lines: list[LineRecord] = []
        self.framer = ChunkFramer()

    def chunk(self, record: ChunkRecord) -> None:
        self.lines.extend(r for r in self.framer.chunk(record) if type(r) is LineRecord)

    def connection(self, event: ConnectionEvent) -> None:
        self.lines.extend(r for r in self.framer.feed(event) if type(r) is LineRecord)

    def bytes(self, direction: Direction) -> bytes:
        return b"".join(r.line.wire for r in self.lines if r.direction is direction)


async def _session(sends: list[bytes], config: CheckConfig | None = None, wait_s: float = 0.0) -> dict[str, Any]:
    sim = await start_sim(speedup=50.0)
    notes, wire = Notes(), Wire()
    live = LiveChecker(notes, SPEC, config, tick_s=0.05)
    proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), build_taps(wire, notes, live))  # type: ignore[arg-type]
    await proxy.start()
    r, w = await asyncio.open_connection("127.0.0.1", proxy.port)
    received = b""
    for line in sends:
        w.write(line)
        await w.drain()
        received += await asyncio.wait_for(r.readline(), 3.0)
    await asyncio.sleep(wait_s)
    w.close()
    await proxy.stop(drain_seconds=0.2)
    await sim.close()
    return {"notes": notes.notes, "received": received, "sent": b"".join(sends), "wire": wire, "live": live}


def test_bad_boolean_reaches_the_console_and_bytes_are_identical() -> None:
    sends = [b"{topic: GetMode, id: 1}\r\n", b"{topic: ClearFaults, id: 2, data: {reset_connection: maybe}}\r\n"] * 3
    out = asyncio.run(_session(sends))
    texts = [t for t, _ in out["notes"]]
    first = [t for t in texts if t.startswith("RP113 invalid-boolean [error]")]
    assert len(first) == 1 and "line 2" in first[0], texts  # printed once ...
    assert any(t.startswith("RP113 invalid-boolean: 3 times in all") for t in texts), texts  # ... summed at the end
    assert [lv for t, lv in out["notes"] if t is first[0]] == [NoteLevel.ERROR]
    assert out["wire"].bytes(Direction.CLIENT) == out["sent"]
    assert out["wire"].bytes(Direction.CONTROLLER) == out["received"]


def test_timer_reports_a_missing_response_while_the_wire_is_quiet() -> None:
    """tick() on the tap's timer path reports a request whose Response is overdue."""
    cfg = CheckConfig(thresholds=Thresholds(response_timeout_s=0.01, slow_response_s=10.0))
    live = LiveChecker(Notes(), SPEC, cfg)
    # feed a request by hand, then let the clock run past the timeout: tick() must report it once
    from analyzer.checks.script import Script

    s = Script().open(1).client(1, "{topic: GetMode, id: 1}")
    feed_tap(live, s.records)
    live.clock = lambda: s.t + 1_000_000_000
    live._report(live.checker.tick(live.clock()))
    notes = [t for t, _ in live.console.notes]  # type: ignore[attr-defined]
    assert any(t.startswith("RP201 missing-response") for t in notes), notes


class _SlowChecker(Checker):
    """A checker that takes 20 ms per record: inline on the loop it would add >= 40 ms to every round trip."""

    def feed(self, record: Any) -> list[Any]:
        time.sleep(0.02)
        return super().feed(record)


def test_a_slow_checker_does_not_delay_forwarding() -> None:
    async def run() -> dict[str, Any]:
        sim = await start_sim(speedup=50.0)
        notes = Notes()
        live = LiveChecker(notes, SPEC, checker_class=_SlowChecker)  # the class is imported in the child
        proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), build_taps(None, notes, live))  # type: ignore[arg-type]
        await proxy.start()
        r, w = await asyncio.open_connection("127.0.0.1", proxy.port)
        rtts = []
        sends = [b"{topic: GetMode, id: %d}\r\n" % i for i in range(20)]
        sends.append(b"{topic: ClearFaults, id: 99, data: {reset_connection: maybe}}\r\n")
        for line in sends:
            t0 = time.perf_counter()
            w.write(line)
            await w.drain()
            await asyncio.wait_for(r.readline(), 3.0)
            rtts.append(time.perf_counter() - t0)
        before_stop = [t for t, _ in notes.notes]
        w.close()
        await proxy.stop(drain_seconds=0.2)  # done() waits for the child to catch up
        await sim.close()
        return {"rtts": rtts, "before": before_stop, "after": [t for t, _ in notes.notes]}

    out = asyncio.run(run())
    assert statistics.median(out["rtts"]) < 0.010, out["rtts"]  # the checker's 20 ms per record is not on the path
    assert not any(t.startswith("RP113") for t in out["before"]), out["before"]  # still behind when the reply came
    assert any(t.startswith("RP113 invalid-boolean [error]") for t in out["after"]), out["after"]  # ... but arrives


def test_overflow_is_counted_and_said_once() -> None:
    notes = Notes()
    live = LiveChecker(notes, SPEC, queue_size=3, checker_class=_SlowChecker)
    live.running(ProxyInfo("test", "test"))
    from analyzer.checks.script import Script

    s = Script().open(1)
    for i in range(30):
        s.client(1, f"{{topic: GetMode, id: {i}}}")
        s.controller(1, f"{{topic: GetMode, type: Response, id: {i}, data: {{mode: CONFIG}}}}")
    s.close(1)
    feed_tap(live, s.records)
    live.done()
    texts = [t for t, _ in notes.notes]
    assert live.skipped > 0
    assert sum("live check is behind" in t for t in texts) == 1, texts
    assert any(f"{live.skipped:,} lines were not checked live" in t for t in texts), texts
    assert not any(t.startswith(("RP201", "RP203", "RP501")) for t in texts), texts  # skipped lines are no findings


class _CrashingChecker(Checker):
    """A checker whose process dies hard (no exception, no cleanup) on the 5th record."""

    fed = 0

    def feed(self, record: Any) -> list[Any]:
        self.fed += 1
        if self.fed == 5:
            os._exit(3)
        return super().feed(record)


def test_a_checker_process_that_dies_does_not_stop_forwarding() -> None:
    async def run() -> dict[str, Any]:
        sim = await start_sim(speedup=50.0)
        notes, wire = Notes(), Wire()
        live = LiveChecker(notes, SPEC, checker_class=_CrashingChecker)
        proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), build_taps(wire, notes, live))  # type: ignore[arg-type]
        await proxy.start()
        r, w = await asyncio.open_connection("127.0.0.1", proxy.port)
        sends = [b"{topic: GetMode, id: %d}\r\n" % i for i in range(200)]
        received = b""
        died_at = None
        for i, line in enumerate(sends):
            w.write(line)
            await w.drain()
            received += await asyncio.wait_for(r.readline(), 3.0)
            if died_at is None and any("LIVE CHECK STOPPED" in t for t, _ in notes.notes):
                died_at = i
            if i % 10 == 0:
                await asyncio.sleep(0.03)  # let the sender hand batches over
        deadline = time.monotonic() + 60  # the child runs at idle priority: on a loaded machine it is slow
        while died_at is None and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
            if any("LIVE CHECK STOPPED" in t for t, _ in notes.notes):
                died_at = len(sends)
        for i in range(20):  # and still forwarding after the death was noticed
            w.write(b"{topic: GetMode, id: %d}\r\n" % (1000 + i))
            await w.drain()
            received += await asyncio.wait_for(r.readline(), 3.0)
        w.close()
        t0 = time.monotonic()
        await proxy.stop(drain_seconds=0.2)
        stop_s = time.monotonic() - t0
        await sim.close()
        return {"notes": notes.notes, "wire": wire, "received": received, "died_at": died_at, "stop_s": stop_s}

    out = asyncio.run(run())
    texts = [t for t, _ in out["notes"]]
    assert out["died_at"] is not None, texts
    stopped = [(t, lv) for t, lv in out["notes"] if "LIVE CHECK STOPPED" in t]
    assert len(stopped) == 1 and stopped[0][1] is NoteLevel.ERROR and "exit code 3" in stopped[0][0], texts
    assert out["received"].count(b"\n") == 220  # every request answered, before and after the death
    assert out["wire"].bytes(Direction.CONTROLLER) == out["received"]
    assert out["stop_s"] < 5, out["stop_s"]


class _UnstartableChecker(Checker):
    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise RuntimeError("no rules today")


def test_a_checker_that_cannot_start_is_said_once_and_the_run_goes_on() -> None:
    notes = Notes()
    live = LiveChecker(notes, SPEC, checker_class=_UnstartableChecker)
    live.start()
    from analyzer.checks.script import Script

    s = Script().open(1).client(1, "{topic: GetMode, id: 1}").close(1)
    feed_tap(live, s.records)
    live.done(timeout=10)
    texts = [t for t, _ in notes.notes]
    assert sum("LIVE CHECK FAILED to start" in t for t in texts) == 1, texts
    assert live._proc is not None and not live._proc.is_alive()


class _StuckChecker(Checker):
    def feed(self, record: Any) -> list[Any]:
        time.sleep(3600)
        return []


def test_a_stuck_checker_process_is_killed_at_stop() -> None:
    notes = Notes()
    live = LiveChecker(notes, SPEC, checker_class=_StuckChecker)
    live.start()
    from analyzer.checks.script import Script

    s = Script().open(1).client(1, "{topic: GetMode, id: 1}").close(1)
    feed_tap(live, s.records)
    time.sleep(0.5)
    t0 = time.monotonic()
    live.done(timeout=2.0)
    assert time.monotonic() - t0 < 6
    assert live._proc is not None and not live._proc.is_alive()
    texts = [t for t, _ in notes.notes]
    assert sum("still behind after 2 s at stop" in t for t in texts) == 1, texts
    assert not any("LIVE CHECK STOPPED" in t for t in texts), texts  # we killed it: no "died" alarm


def test_queue_is_bounded_in_bytes_too() -> None:
    """Long lines fill the byte budget long before the record count: the proxy process stays small."""
    notes = Notes()
    live = LiveChecker(notes, SPEC, queue_size=100_000, queue_bytes=200_000, checker_class=_SlowChecker)
    live.running(ProxyInfo("test", "test"))
    from analyzer.checks.script import Script

    s = Script().open(1)
    for i in range(40):
        s.client(1, "{topic: UserLog, data: {message: " + "x" * 60_000 + f"}}}} # {i}")
    s.close(1)
    feed_tap(live, s.records)
    assert live._records.backlog()[1] <= 200_000
    assert live.skipped > 0
    live.done()


def test_the_console_follows_the_controller_mode() -> None:
    """The live view's header shows the mode as the checker follows it from the replies."""
    import io

    from analyzer.proxy.console import LiveView, PlainLog

    async def run() -> str:
        sim = await start_sim(speedup=50.0)
        out = io.StringIO()
        console = PlainLog(out)
        live = LiveChecker(console, SPEC, None, tick_s=0.05)
        proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), build_taps(None, console, live))
        await proxy.start()
        _reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        for line in (b"{topic: GetMode, id: 1}", b"{topic: LoadProject, id: 2, data: {project_name: demo}}",
                     b"{topic: EnterOperationMode, id: 3}"):
            writer.write(line + b"\r\n")
            await writer.drain()
            await asyncio.sleep(0.3)  # the Response, and a DelayedResponse where a seq is announced
        await asyncio.sleep(0.5)
        writer.close()
        await proxy.stop(drain_seconds=0.2)
        await sim.close()
        return out.getvalue()

    printed = asyncio.run(run())
    modes = [line.split(": ", 1)[1] for line in printed.splitlines() if line.startswith("controller mode: ")]
    assert modes == ["CONFIG", "OPERATION"], printed
    view = LiveView()
    view.set_mode("OPERATION")
    from rich.console import Console

    con = Console(file=io.StringIO(), width=140, force_terminal=False)
    con.print(view._render())
    assert "mode OPERATION" in con.file.getvalue()  # type: ignore[attr-defined]


class _LaggingChecker(Checker):
    """A checker slower than the wire (1 ms per record): the live queue overflows, lines of both directions are
    skipped, and the checker must see gaps, not a misbehaving controller."""

    def feed(self, record: Any) -> list[Any]:
        time.sleep(0.001)
        return super().feed(record)


def test_lag_with_lines_skipped_both_ways_is_never_an_error() -> None:
    async def run() -> list[tuple[str, NoteLevel]]:
        sim = await start_sim(speedup=50.0)
        notes = Notes()
        # the proxy hands over chunks (up to 64 KiB of lines each): the byte budget is what overflows
        live = LiveChecker(notes, SPEC, queue_size=300, queue_bytes=100_000, checker_class=_LaggingChecker)
        proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), build_taps(None, notes, live))  # type: ignore[arg-type]
        await proxy.start()
        r, w = await asyncio.open_connection("127.0.0.1", proxy.port)
        n = 4000
        topics = ("GetMode", "GetUnits")
        w.write(b"".join(b"{topic: %s, id: %d}\r\n" % (topics[i % 2].encode(), i) for i in range(n)))
        await w.drain()
        for _ in range(n):
            await asyncio.wait_for(r.readline(), 20)
        w.close()
        await asyncio.sleep(0.2)
        await proxy.stop(drain_seconds=0.2)
        live.done(timeout=20)
        await sim.close()
        return notes.notes

    notes = asyncio.run(run())
    texts = [t for t, _ in notes]
    behind = [i for i, t in enumerate(texts) if "live check is behind" in t]
    assert behind, texts[:5]
    assert not [t for t, lv in notes if lv is NoteLevel.ERROR], [t for t, lv in notes if lv is NoteLevel.ERROR][:5]


def test_lines_skipped_just_before_a_close_are_a_gap_before_the_close() -> None:
    """The skipped lines' gap record used to wait for the next line that found room: a close in between made
    the checker report every request still pending as missing its Response."""
    from analyzer.checks.script import Script

    notes = Notes()
    live = LiveChecker(notes, SPEC, queue_size=3, checker_class=_SlowChecker)
    live.running(ProxyInfo("test", "test"))
    s = Script().open(1)
    for i in range(20):
        s.client(1, f"{{topic: GetMode, id: {i}}}")
    for i in range(20):
        s.controller(1, f"{{topic: GetMode, type: Response, id: {i}, data: {{mode: CONFIG}}}}")
    s.close(1, after=5.0)  # requests older than the slow-response grace when the client closes
    feed_tap(live, s.records)
    live.done(timeout=20)
    texts = [t for t, _ in notes.notes]
    assert live.skipped > 0
    assert not any(t.startswith(("RP201", "RP501")) for t in texts), texts
