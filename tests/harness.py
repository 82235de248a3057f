"""The test harness: conversations, the simulator on a fake clock, the checker, and `expect()`.

- A conversation is a `Script` (analyzer/checks/script.py: client and controller lines, connection events, the
  catalog examples' step format); `run_checker(spec, script)` gives its findings through the real Checker.
- `SimDriver` runs the real simulator (the sans-IO ControllerState) on a fake clock and frames both directions
  into the capture records the proxy's recorder would write: `SimDriver().open(1).ready().send(1, line)`.
- `record_session(out, spec)`: the demo's commissioning day in miniature, recorded through the real proxy into
  the real simulator (sockets on loopback); `run_async(coro)` runs a coroutine with a time limit.
- `expect(spec, *steps)` plays a conversation and checks what it produces, in order (mitmproxy's Playbook):

      expect(spec,
             send("{topic: GetMode, id: 7}"),
             reply("{topic: GetMode, type: Response, id: 8, data: {mode: CONFIG}}"),
             finding("RP204", line=1))

  `send` is a client line, `reply` a controller line, `finding` the next finding the checker must give at that
  point; any other step is a catalog example step (`{"event": "close", "by": "controller"}`). Every finding
  must be expected before the next line is played, in the order of the records that gave them (those of one
  record in any order). After the last step the conversation ends as a catalog example does (10 s later the
  client closes); what the checker finds then must be expected after an `end()` step. With
  `sim=SimDriver(...)` the client lines go to the simulator, and each `reply` is what the simulator must
  answer next on that connection.
"""

from __future__ import annotations

import asyncio
from collections import deque
from collections.abc import Awaitable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NoReturn

from analyzer.checks import CheckConfig, Checker
from analyzer.checks.finding import Finding
from analyzer.checks.script import END_WAIT_S, T0, UPSTREAM, Script
from analyzer.protocol.records import (
    ChunkFramer,
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
)
from analyzer.protocol.spec import ApiSpec
from analyzer.sim.faults import Fault

if TYPE_CHECKING:
    from pathlib import Path

    from analyzer.protocol.records import Record
    from analyzer.proxy.tap import Tap
    from analyzer.replay.client import LineClient
    from analyzer.sim.state import Close, Outgoing

# --------------------------------------------------------------------------------------------------- checker


def feed_tap(tap: Tap, records: Iterable[Record]) -> None:
    """A conversation as the proxy hands it to a tap: each line as the chunk that carried it, events as they are
    (the tap's `ChunkFramer` ends a connection's lines at its close)."""
    for rec in records:
        if type(rec) is LineRecord:
            tap.chunk(ChunkRecord(rec.connection, rec.direction, rec.time_ns, rec.line.wire))
        else:
            tap.connection(rec)  # type: ignore[arg-type]


def run_checker(spec: ApiSpec, conversation: Script | Iterable[Record], config: CheckConfig | None = None
                ) -> list[Finding]:
    """Every finding of a conversation (a Script or capture records), the end of the capture included."""
    records = conversation.records if isinstance(conversation, Script) else conversation
    ch = Checker(spec, config)
    return ch.feed_all(records) + ch.finish()


# ------------------------------------------------------------------------------------------------- simulator


class SimDriver:
    """Clients talking to the real simulator on a fake clock; both directions framed into capture records.

    `send(conn, line, wait)` sends a line (CRLF added to text; bytes go as they are) and lets `wait` seconds of
    fake time pass; `ask(line)` sends and returns the reply lines due at once; `run()` lets time pass until
    nothing is pending. `replies` logs every controller line (time, connection, text without CRLF)."""

    def __init__(self, faults: Iterable[Fault] = (), speedup: float = 1.0, **state: Any) -> None:
        # imported here: the simulator loads the cell model (pinocchio), which the checker's tests do not need
        from analyzer.sim.state import ControllerState

        self.sim = ControllerState(faults=faults, speedup=speedup, **state)
        self.now = 0.0
        self.records: list[Record] = []
        self.replies: list[tuple[float, int, str]] = []
        self.closes: list[Close] = []  # the controller's closes, in order
        self.stopped = False  # the controller shut down
        self.framer = ChunkFramer()  # as the recorder frames what the proxy hands it
        self.peers: dict[int, str] = {}
        self.closed: set[int] = set()

    def _t(self) -> int:
        return T0 + round(self.now * 1e9)

    def _emit(self, out: list[Outgoing]) -> None:
        from analyzer.sim.state import Close, Send, Stop

        for ev in out:
            if isinstance(ev, Send):
                text = ev.data.decode("latin-1")
                assert text.endswith("\r\n"), ev
                self.replies.append((self.now, ev.conn, text[:-2]))
                self._line(ev.conn, Direction.CONTROLLER, ev.data)
            elif isinstance(ev, Close) and ev.conn not in self.closed:
                self.closes.append(ev)
                self._close(ev.conn, ClosedBy.CONTROLLER, "reset" if ev.reset else "eof")
            elif isinstance(ev, Stop):
                self.stopped = True

    def _line(self, conn: int, d: Direction, data: bytes) -> None:
        self.records += self.framer.chunk(ChunkRecord(conn, d, self._t(), data))

    def _close(self, conn: int, by: ClosedBy, reason: str) -> None:
        for d in Direction:
            self.records += self.framer.chunk(ChunkRecord(conn, d, self._t(), b""))
        if reason == "reset":
            self.records.append(ConnectionEvent(conn, self._t(), ConnectionEventKind.ERROR, self.peers[conn],
                                                UPSTREAM, by, "reset"))
        self.records.append(ConnectionEvent(conn, self._t(), ConnectionEventKind.CLOSE, self.peers[conn], UPSTREAM,
                                            by, reason))
        self.closed.add(conn)
        self._emit(self.sim.close(conn, self.now))  # what else fell due (nothing, when polled just before)

    def wait(self, seconds: float) -> SimDriver:
        end = self.now + seconds
        while (nxt := self.sim.next_deadline()) is not None and nxt <= end:
            self.now = max(self.now, nxt)
            self._emit(self.sim.poll(self.now))
        self.now = end
        self._emit(self.sim.poll(self.now))
        return self

    def run(self, until: float | None = None) -> list[tuple[float, str]]:
        """Let time pass to `until` (or until nothing is pending): (time, line) of every line sent meanwhile."""
        mark = len(self.replies)
        if until is not None:
            self.wait(until - self.now)
        else:
            while (nxt := self.sim.next_deadline()) is not None:
                self.wait(max(nxt - self.now, 0.0))
        return [(t, line) for t, _, line in self.replies[mark:]]

    def open(self, conn: int = 1, ip: str = "10.0.0.7") -> SimDriver:
        self.peers[conn] = f"{ip}:{50000 + conn}"
        self.records.append(ConnectionEvent(conn, self._t(), ConnectionEventKind.OPEN, self.peers[conn], UPSTREAM))
        self._emit(self.sim.open(conn, ip, self.now))
        return self

    def send(self, conn: int, line: str | bytes, wait: float = 0.05) -> SimDriver:
        if conn in self.closed:
            return self
        data = line if isinstance(line, bytes) else line.encode() + b"\r\n"
        self._line(conn, Direction.CLIENT, data)
        self._emit(self.sim.receive(conn, data, self.now))
        return self.wait(wait)

    def ask(self, line: str | bytes, conn: int = 1) -> list[str]:
        """Send a line without letting time pass: the lines the controller sent at once."""
        mark = len(self.replies)
        self.send(conn, line, wait=0.0)
        return [text for _, _, text in self.replies[mark:]]

    def close(self, conn: int) -> SimDriver:
        """The client closes the connection."""
        if conn not in self.closed:
            self._close(conn, ClosedBy.CLIENT, "eof")
        return self

    def ready(self, conn: int = 1, project: str = "demo") -> SimDriver:
        """The project loaded and OPERATION mode, each command's replies waited out."""
        self.send(conn, f"{{topic: LoadProject, data: {{project_name: {project}}}}}", wait=2.0)
        return self.send(conn, "{topic: EnterOperationMode}", wait=2.0)


# ---------------------------------------------------------------------------------------------------- expect


@dataclass(frozen=True)
class Expected:
    """A finding the checker must give next: its code, and the fields given (`in_message`: a part of it)."""

    code: str
    fields: Mapping[str, Any] = field(default_factory=dict)

    def mismatch(self, f: Finding) -> str | None:
        if f.code != self.code:
            return f"code {f.code}"
        for k, want in self.fields.items():
            got = f.message if k == "in_message" else getattr(f, k)
            if (want not in got) if k == "in_message" else (got != want):
                return f"{k} {got!r}"
        return None

    def __str__(self) -> str:
        return " ".join([self.code, *(f"{k}={v!r}" for k, v in self.fields.items())])


@dataclass(frozen=True)
class End:
    """The end of the conversation: 10 s pass (every reply timeout), the client closes what is open."""


def send(line: str, conn: int = 1, after: float | None = None) -> dict[str, Any]:
    """A client line (a catalog example step)."""
    return _line_step("client", line, conn, after)


def reply(line: str, conn: int = 1, after: float | None = None) -> dict[str, Any]:
    """A controller line: said by the script, or (with a simulator) what the simulator must answer next."""
    return _line_step("controller", line, conn, after)


def _line_step(direction: str, line: str, conn: int, after: float | None) -> dict[str, Any]:
    step: dict[str, Any] = {"dir": direction, "line": line, "conn": conn}
    if after is not None:
        step["after"] = after
    return step


def finding(code: str, **fields: Any) -> Expected:
    """The next finding: its code and any Finding fields (`line=2`, `severity=...`, `in_message="seq 3"`)."""
    return Expected(code, fields)


def end() -> End:
    return End()


Step = Mapping[str, Any] | Expected | End


class Playbook:
    """What `expect()` runs; see the module docstring."""

    def __init__(self, spec: ApiSpec, sim: SimDriver | None = None, config: CheckConfig | None = None) -> None:
        self.sim = sim
        self.script = Script()
        self.checker = Checker(spec, config)
        self.found: deque[list[Finding]] = deque()  # what each record gave (in the checker's order of rules)
        self.fed = 0
        self.heard = len(sim.replies) if sim is not None else 0
        self.ended = False
        self.n = 0

    @property
    def records(self) -> list[Record]:
        return self.sim.records if self.sim is not None else self.script.records

    def _feed(self) -> None:
        new = self.records[self.fed:]
        self.fed = len(self.records)
        for r in new:
            self._found(self.checker.feed(r))

    def _found(self, batch: list[Finding]) -> None:
        if batch:
            self.found.append(list(batch))

    def _fail(self, what: str) -> NoReturn:
        raise AssertionError(f"step {self.n}: {what}")

    def _nothing_unexpected(self) -> None:
        """Before a line is played: every finding and every simulator reply so far was expected."""
        if self.found:
            f = self.found[0][0]
            self._fail(f"unexpected finding {f.code} {f.rule} at line {f.line}: {f.message}")
        if self.sim is not None and self.heard < len(self.sim.replies):
            self._fail(f"unexpected reply {self.sim.replies[self.heard][2]!r}")

    def play(self, steps: Iterable[Step]) -> Playbook:
        for st in steps:
            self.n += 1
            if isinstance(st, Expected):
                self._expect(st)
            elif isinstance(st, End):
                self._end()
            else:
                if self.ended:
                    self._fail("the conversation has ended")
                if not (self.sim is not None and st.get("dir") == "controller"):  # a reply may come first
                    self._nothing_unexpected()
                if self.sim is None:
                    self.script.play([st])
                else:
                    self._sim_step(st)
                self._feed()
        if not self.ended:
            self.n += 1
            self._end()
        self._nothing_unexpected()
        return self

    def _expect(self, want: Expected) -> None:
        """The next finding: in the order of the records that gave them; those of one record in any order."""
        if not self.found:
            self._fail(f"expected {want}, the checker found nothing (more) here")
        batch = self.found[0]
        got = next((f for f in batch if want.mismatch(f) is None), None)
        if got is None:
            f = next((f for f in batch if f.code == want.code), batch[0])
            self._fail(f"expected {want}, got {f.code} {f.rule} at line {f.line} ({want.mismatch(f)}): {f.message}")
        batch.remove(got)
        if not batch:
            self.found.popleft()

    def _sim_step(self, st: Mapping[str, Any]) -> None:
        assert self.sim is not None
        conn = int(st.get("conn", 1))
        if "after" in st:
            self.sim.wait(float(st["after"]))
        if st.get("dir") == "client":
            if conn not in self.sim.peers:
                self.sim.open(conn)
            self.sim.send(conn, st["line"], wait=0.0)
        elif st.get("dir") == "controller":
            self._hear(conn, str(st["line"]))
        elif st.get("event") == "open":
            self.sim.open(conn)
        elif st.get("event") == "close" and st.get("by", "client") == "client":
            self.sim.close(conn)
        else:
            self._fail(f"a simulator conversation cannot play {dict(st)}")

    def _hear(self, conn: int, line: str) -> None:
        """The simulator's next line on `conn` (fake time passes until it comes) must be `line`."""
        sim = self.sim
        assert sim is not None
        deadline = sim.now + END_WAIT_S
        while True:
            for i in range(self.heard, len(sim.replies)):
                if sim.replies[i][1] == conn:
                    if i != self.heard:
                        self._fail(f"unexpected reply {sim.replies[self.heard][2]!r} before {line!r}")
                    self.heard += 1
                    if sim.replies[i][2] != line:
                        self._fail(f"the simulator answered {sim.replies[i][2]!r}, expected {line!r}")
                    return
            nxt = sim.sim.next_deadline()
            if nxt is None or nxt > deadline:
                self._fail(f"the simulator said nothing more on connection {conn}, expected {line!r}")
            sim.wait(max(nxt - sim.now, 0.0))

    def _end(self) -> None:
        self._nothing_unexpected()
        if self.sim is None:
            self.script.end()
        else:
            self.sim.wait(END_WAIT_S)
            self._nothing_unexpected()
            for conn in sorted(set(self.sim.peers) - self.sim.closed):
                self.sim.close(conn)
        self._feed()
        self._found(self.checker.finish())
        self.ended = True


def expect(spec: ApiSpec, *steps: Step, sim: SimDriver | None = None, config: CheckConfig | None = None
           ) -> Playbook:
    """Play the steps and check, in order, every reply (with a simulator) and every finding; see the module
    docstring. Returns the Playbook (its `records` for a capture, `checker` for what it tracked)."""
    return Playbook(spec, sim, config).play(steps)


# ------------------------------------------------------------------------------------ through the real proxy


def run_async(coro: Awaitable[Any], timeout: float = 10.0) -> Any:
    """Run a coroutine in a new event loop; a TimeoutError after `timeout` seconds rather than a hung test."""
    async def main() -> Any:
        return await asyncio.wait_for(coro, timeout)

    return asyncio.run(main())


SPEEDUP = 50.0  # moves take tens of milliseconds
R = "robot_name: robot1"

# (line, wait): the demo's commissioning day in miniature, with garbage, an odd terminator and a queued move.
SESSION: tuple[tuple[str | bytes, str], ...] = (
    ("{topic: GetMode, id: 1}", "response"),
    ("{topic: LoadProject, id: 2, data: {project_name: demo}}", "delayed"),
    ("{topic: EnterOperationMode, id: 3}", "delayed"),
    (f"{{topic: AcquireControl, id: 4, data: {{{R}}}}}", "response"),
    (f"{{topic: Move, id: 5, data: {{{R}, target: home, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetJointConfiguration, id: 6, data: {{{R}}}}}", "response"),
    (b"this is not yaml at all\n", "response"),
    (f"{{topic: Move, id: 7, data: {{{R}, target: pick_approach, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetTCPPose, id: 8, data: {{{R}}}}}", "response"),
    (f"{{topic: Move, id: 9, data: {{{R}, target: home, move_type: direct}}}}", "response"),
    (f"{{topic: Move, id: 10, data: {{{R}, target: pick_approach, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetJointConfiguration, id: 11, data: {{{R}}}}}", "response"),
    ("{topic: EnterConfigurationMode, id: 12}", "response"),
    (f"{{topic: Move, id: 13, data: {{{R}, target: home, move_type: direct}}}}", "response"),
    ("{topic: GetMode, id: 14}", "response"),
)
HMI: tuple[tuple[str | bytes, str], ...] = (
    ("{topic: SetResponseType, data: {response_type: csv}}", "response"),
    ("{topic: GetMode}", "response"),
    (f"{{topic: GetJointConfiguration, data: {{{R}}}}}", "response"),
)


async def drive_client(client: LineClient, steps: Sequence[tuple[str | bytes, str]]) -> None:
    for line, wait in steps:
        ex = await client.send(line, wait="response", timeout=5.0)
        if wait == "delayed" and ex.seq is not None:
            await client.wait_delayed(ex, 5.0)
    # the last move is still running: let its DelayedResponse come before closing, as the original did
    await asyncio.sleep(0.3)


async def record_session(out: Path, spec: ApiSpec, faults: Sequence[Fault] = (),
                         hmi: bool = True, odd: bool = False) -> Path:
    """The original capture: scripted client -> proxy with the recorder -> simulator."""
    from analyzer.capture.writer import CaptureWriter, metadata_for
    from analyzer.proxy.server import Proxy
    from analyzer.replay.client import LineClient
    from analyzer.sim.server import start_sim
    from analyzer.taps.recorder import RecorderTap

    sim = await start_sim(faults=faults, speedup=SPEEDUP)
    writer = CaptureWriter(out, metadata_for("127.0.0.1:0", f"127.0.0.1:{sim.port}"))
    proxy = Proxy(("127.0.0.1", 0), ("127.0.0.1", sim.port), [RecorderTap(writer)])
    await proxy.start()
    try:
        plc = await LineClient.connect("127.0.0.1", proxy.port, spec)
        await drive_client(plc, SESSION)
        await plc.close()
        if hmi:
            c2 = await LineClient.connect("127.0.0.1", proxy.port, spec)
            await drive_client(c2, HMI)
            await c2.close()
        if odd:
            # a CR terminator, then a line of 3000 bytes, which the controller drops and answers by closing
            c3 = await LineClient.connect("127.0.0.1", proxy.port, spec)
            await c3.send(b"{topic: GetMode, id: 31}\r", wait="none")  # the CR completes with the next byte
            await c3.send(b"{topic: UserLog, data: {message: " + b"x" * 3000 + b"}}\r\n", wait="none")
            await asyncio.sleep(0.2)
            await c3.close()
        await asyncio.sleep(0.05)
    finally:
        await proxy.stop()
        await sim.close()
    return out
