"""`record --observe-joints HZ`: a joint observer on its own connection to the controller.

How this works: the observer is a tap. From the traffic it forwards it learns which robots are moving (a
Move/CombinedMove request's robot_name, paired with the Response that announces its seq, until that seq's
DelayedResponse). While any move runs (and 0.2 s after), it polls GetJointConfiguration for those robots at HZ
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
import re
import sys
import time
from collections import deque
from collections.abc import Callable

from analyzer.capture.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
    Record,
)
from analyzer.protocol.framer import LineFramer
from analyzer.protocol.messages import Reply, ReplyKind
from analyzer.protocol.parse import parse_reply
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.taps import ProxyInfo, Tap

_MOVE = re.compile(rb"topic\s*:\s*'?(?:Combined)?Move'?\s*[,}]")
_ROBOT = re.compile(rb"robot_name\s*:\s*'?([A-Za-z0-9_.\-]+)")
TAIL_S = 0.2  # keep polling this long after the last move ended (the stop position)
REPLY_TIMEOUT_S = 1.0


class JointObserver(Tap):
    def __init__(self, upstream: tuple[str, int], hz: float, submit: Callable[[Record], None],
                 number: Callable[[], int], spec: ApiSpec) -> None:
        if hz <= 0:
            raise ValueError("--observe-joints must be positive")
        self.upstream = upstream
        self.period = 1.0 / hz
        self.submit = submit
        self.number = number
        self.spec = spec
        self.polls = 0
        self._pending: dict[int, deque[str]] = {}  # client connection -> robots of Move requests not yet answered
        self._active: dict[int, str] = {}  # seq -> robot
        self._last_active = 0.0
        self._task: asyncio.Task[None] | None = None
        self._wake = asyncio.Event()
        self._conn: int | None = None
        self._writer: asyncio.StreamWriter | None = None
        self._peer = ""
        self._framers = {Direction.CLIENT: LineFramer(), Direction.CONTROLLER: LineFramer()}
        self._id = 0

    # --------------------------------------------------------------------------------------- taps

    def running(self, info: ProxyInfo) -> None:
        self._task = asyncio.get_running_loop().create_task(self._run())

    def line(self, record: LineRecord) -> None:
        data = record.line.data
        if record.direction is Direction.CLIENT:
            if _MOVE.search(data):
                m = _ROBOT.search(data)
                if m is not None:
                    self._pending.setdefault(record.connection, deque()).append(m.group(1).decode("ascii"))
            return
        if b"Move" not in data:
            return
        r = parse_reply(data.decode("latin-1"), self.spec)
        if not isinstance(r, Reply) or r.topic not in ("Move", "CombinedMove"):
            return
        if r.kind is ReplyKind.RESPONSE:
            q = self._pending.get(record.connection)
            robot = q.popleft() if q else None
            if robot is not None and r.code == 0 and r.seq is not None:
                self._active[r.seq] = robot
                self._wake.set()
        elif r.kind is ReplyKind.DELAYED and r.seq is not None and self._active.pop(r.seq, None) is not None:
            self._last_active = time.monotonic()

    def connection(self, event: ConnectionEvent) -> None:
        if event.kind is ConnectionEventKind.CLOSE:
            self._pending.pop(event.connection, None)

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
                if not await self._poll(reader, robot):
                    self._close(ClosedBy.CONTROLLER, "eof")
                    reader = None
                    break
            await asyncio.sleep(max(0.0, self.period - (time.monotonic() - t0)))

    async def _open(self) -> asyncio.StreamReader:
        reader, writer = await asyncio.open_connection(*self.upstream)
        self._writer = writer
        local = writer.get_extra_info("sockname")
        self._peer = f"{local[0]}:{local[1]}" if local else "observer:0"
        self._conn = self.number()
        self._framers = {Direction.CLIENT: LineFramer(), Direction.CONTROLLER: LineFramer()}
        self.submit(ConnectionEvent(self._conn, time.time_ns(), ConnectionEventKind.OPEN, self._peer,
                                    f"{self.upstream[0]}:{self.upstream[1]}"))
        return reader

    def _record(self, d: Direction, data: bytes) -> None:
        assert self._conn is not None
        t = time.time_ns()
        for ln in self._framers[d].feed(data):
            self.submit(LineRecord(self._conn, d, t, ln))

    async def _poll(self, reader: asyncio.StreamReader, robot: str) -> bool:
        assert self._writer is not None
        self._id += 1
        line = f"{{topic: GetJointConfiguration, id: {self._id}, data: {{robot_name: {robot}}}}}\r\n".encode()
        try:
            self._writer.write(line)
            self._record(Direction.CLIENT, line)
            await self._writer.drain()
            reply = await asyncio.wait_for(reader.readline(), REPLY_TIMEOUT_S)
        except (TimeoutError, OSError):
            return False
        if not reply:
            return False
        self._record(Direction.CONTROLLER, reply)
        self.polls += 1
        return True

    def _close(self, by: ClosedBy, reason: str) -> None:
        if self._conn is None:
            return
        for d, fr in self._framers.items():
            for ln in fr.close():
                self.submit(LineRecord(self._conn, d, time.time_ns(), ln))
        self.submit(ConnectionEvent(self._conn, time.time_ns(), ConnectionEventKind.CLOSE, self._peer,
                                    f"{self.upstream[0]}:{self.upstream[1]}", by, reason))
        if self._writer is not None:
            with contextlib.suppress(Exception):
                self._writer.close()
        self._writer = None
        self._conn = None
