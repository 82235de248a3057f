"""`record --observe-joints HZ`: a joint observer on its own connection to the controller.

How this works: the observer is a tap. From the traffic it forwards it learns which robots are moving: the
traffic goes through the reply lifecycle (analyzer.protocol.lifecycle, the one pairing `check`, `diff` and
`replay` use) with `_Moves` as its observer; a Move/CombinedMove (read with the shared
`parse_request` + `spec.command()`, so topics match case-insensitively) whose Response announced a seq runs
until that seq's DelayedResponse (or the connection's close). While any move runs (and 0.2 s after), it polls GetJointConfiguration for those robots at HZ
on a second TCP connection it opened itself (never on a client's socket), and records that connection like any
other: its own connection number, an `open` event naming its real local address, its lines, a `close` at the
end. The kinematic replay (RP4xx) then sees the robot's configuration during roadmap and planning moves.

Why a connection and not a separate MCAP topic: the capture format (docs/capture-format.md, owned by
analyzer/capture) has no observer channel yet; recording the observer as what it is — one more client of the
controller — keeps the capture truthful and readable by every existing reader. The observer sends only
well-formed, read-only requests, one at a time, so the checker's pairing rules see a clean conversation.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from analyzer.protocol.framer import Line
from analyzer.protocol.lifecycle import Lifecycle
from analyzer.protocol.messages import MOVE_TOPICS, Request
from analyzer.protocol.parse import parse_request
from analyzer.protocol.records import (
    ChunkFramer,
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    new_chunk,
)
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.tap import ProxyInfo, Tap

if TYPE_CHECKING:
    from analyzer.protocol.events import PendingRequest, SeqState

TAIL_S = 0.2  # keep polling this long after the last move ended (the stop position)
REPLY_TIMEOUT_S = 1.0


class JointPoller(Tap):
    def __init__(self, upstream: tuple[str, int], hz: float, submit: Callable[[ChunkRecord | ConnectionEvent], None],
                 number: Callable[[], int], spec: ApiSpec) -> None:
        if hz <= 0:
            raise ValueError("--observe-joints must be positive")
        self.upstream = upstream
        self.period = 1.0 / hz
        self.submit = submit
        self.number = number
        self.spec = spec
        self.polls = 0
        self._active: dict[int, str] = {}  # seq -> robot
        self._lifecycle = Lifecycle(spec, observer=_Moves(self))
        self._overlong_said = False
        self._last_active = 0.0
        self._task: asyncio.Task[None] | None = None
        self._wake = asyncio.Event()
        self._conn: int | None = None
        self._own: set[int] = set()  # the numbers of our connections (one per reconnect)
        self._writer: asyncio.StreamWriter | None = None
        self._peer = ""
        self._framer = ChunkFramer()  # the forwarded chunks as lines, for the lifecycle (only with --observe-joints)
        self._id = 0

    # --------------------------------------------------------------------------------------- taps

    def running(self, info: ProxyInfo) -> None:
        self._task = asyncio.get_running_loop().create_task(self._run())

    def chunk(self, record: ChunkRecord) -> None:
        if record.connection not in self._own:  # our own polls come back through the proxy's queue: not moves
            for framed in self._framer.chunk(record):
                self._lifecycle.feed(framed)

    def connection(self, event: ConnectionEvent) -> None:
        self._feed(event)

    def gap(self, record: GapRecord) -> None:
        self._feed(record)

    def _feed(self, record: ConnectionEvent | GapRecord) -> None:
        if record.connection not in self._own:
            for framed in self._framer.feed(record):  # a gap renumbers the lines after it
                self._lifecycle.feed(framed)

    def move_started(self, seq: int, robot: str) -> None:
        self._active[seq] = robot
        self._wake.set()

    def move_ended(self, seq: int) -> None:
        if self._active.pop(seq, None) is not None:
            self._last_active = time.monotonic()

    async def stop(self) -> None:
        """Before the proxy stops (and the recorder closes): end the poll loop and close the connection."""
        if self._task is not None:
            self._task.cancel()
            with contextlib.suppress(asyncio.CancelledError, Exception):
                await self._task
            self._task = None
        self._close(ClosedBy.PROXY, "shutdown")

    # --------------------------------------------------------------------------------------- polling

    def _robots(self) -> list[str]:
        if self._active:
            return sorted(set(self._active.values()))
        return []

    async def _run(self) -> None:
        reader: asyncio.StreamReader | None = None
        recent: list[str] = []
        while True:
            robots = self._robots()
            if robots:
                recent = robots
            elif not recent or time.monotonic() - self._last_active > TAIL_S:
                recent = []
                self._wake.clear()
                await self._wake.wait()
                continue
            if reader is None:
                try:
                    reader = await self._open()
                except OSError as e:
                    print(f"rapidplan-analyzer: joint observer cannot connect to the controller: {e}",
                          file=sys.stderr)
                    return
            t0 = time.monotonic()
            for robot in recent:
                failed = await self._poll(reader, robot)
                if failed is not None:
                    self._close(*failed)
                    reader = None
                    break
            await asyncio.sleep(max(0.0, self.period - (time.monotonic() - t0)))

    async def _open(self) -> asyncio.StreamReader:
        reader, writer = await asyncio.open_connection(*self.upstream)
        self._writer = writer
        local = writer.get_extra_info("sockname")
        self._peer = f"{local[0]}:{local[1]}" if local else "observer:0"
        self._conn = self.number()
        self._own.add(self._conn)
        self.submit(ConnectionEvent(self._conn, time.time_ns(), ConnectionEventKind.OPEN, self._peer,
                                    f"{self.upstream[0]}:{self.upstream[1]}"))
        return reader

    def _record(self, d: Direction, data: bytes) -> None:
        """Our own bytes, as the proxy's are: chunks for the taps, which frame them."""
        assert self._conn is not None
        self.submit(new_chunk(self._conn, d, time.time_ns(), data))

    async def _poll(self, reader: asyncio.StreamReader, robot: str) -> tuple[ClosedBy, str] | None:
        """One GetJointConfiguration and its reply; None when it went well, else how to close the connection."""
        assert self._writer is not None
        self._id += 1
        line = f"{{topic: GetJointConfiguration, id: {self._id}, data: {{robot_name: {robot}}}}}\r\n".encode()
        try:
            self._writer.write(line)
            self._record(Direction.CLIENT, line)
            await self._writer.drain()
            reply = await asyncio.wait_for(reader.readline(), REPLY_TIMEOUT_S)
        except (ValueError, asyncio.LimitOverrunError) as e:  # a reply of 64 KiB+ (the reader's limit)
            if not self._overlong_said:
                self._overlong_said = True
                print(f"rapidplan-analyzer: joint observer: the controller's reply to GetJointConfiguration is "
                      f"longer than the reader's limit ({e}); reconnecting (said once)", file=sys.stderr)
            return ClosedBy.PROXY, "reply over the observer's 64 KiB line limit"
        except (TimeoutError, OSError):
            return ClosedBy.CONTROLLER, "eof"
        if not reply:
            return ClosedBy.CONTROLLER, "eof"
        self._record(Direction.CONTROLLER, reply)
        self.polls += 1
        return None

    def _close(self, by: ClosedBy, reason: str) -> None:
        if self._conn is None:
            return
        for d in Direction:
            self.submit(new_chunk(self._conn, d, time.time_ns(), b""))  # each direction's end
        self.submit(ConnectionEvent(self._conn, time.time_ns(), ConnectionEventKind.CLOSE, self._peer,
                                    f"{self.upstream[0]}:{self.upstream[1]}", by, reason))
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
        self._writer = None
        self._conn = None


class _Moves:
    """The checker's observer for the joint observer: a move starts when its Response announces a seq and ends
    when the checker links that seq for good (its DelayedResponse, or the connection's close)."""

    def __init__(self, owner: JointPoller) -> None:
        self.owner = owner

    def on_line(self, connection: int, direction: str, line: Line, time_ns: int, text: str, kind: str | None,
                topic: str | None, fmt: str | None, code: int | None, id: str | None, seq: int | None) -> None:
        pass

    def on_announce(self, request: PendingRequest, seq: SeqState) -> None:
        req = parse_request(request.text)
        if not isinstance(req, Request):
            return
        cmd = self.owner.spec.command(req.topic_str) if req.topic_str else None
        robot = req.args.get("robot_name")
        if cmd is not None and cmd.name in MOVE_TOPICS and isinstance(robot, str) and robot:
            self.owner.move_started(seq.seq, robot)

    def on_link(self, request: PendingRequest, response_line: int | None, response_ns: int | None,
                response_code: int | None, seq: SeqState | None) -> None:
        if seq is not None:
            self.owner.move_ended(seq.seq)

    def on_connection(self, event: ConnectionEvent) -> None:
        pass

    def on_setting(self, connection: int, time_ns: int, line: int, name: str, value: str) -> None:
        pass
