"""A small asyncio RapidPlan client that sends lines and waits for their replies, as a careful PLC does.

Used by the demo's scripted session (and by tests). It frames replies with the shared LineFramer and reads them
with the shared reply parser; it pairs replies to its own requests the way the protocol does: the next
Response on the socket answers the oldest unanswered request, Feedback and DelayedResponse follow by `seq`.
"""

from __future__ import annotations

import asyncio
import contextlib
from dataclasses import dataclass, field

from analyzer.protocol.framer import LineFramer
from analyzer.protocol.messages import ParseError, Reply, ReplyKind
from analyzer.protocol.parse import decode, parse_reply
from analyzer.protocol.spec import ApiSpec


class ClientError(Exception):
    """The controller did not answer as the protocol requires (timeout or closed connection)."""


@dataclass
class Exchange:
    """One request and every reply it got."""

    line: bytes
    response: Reply | ParseError | None = None
    feedback: list[Reply] = field(default_factory=list)
    delayed: Reply | None = None

    @property
    def seq(self) -> int | None:
        return self.response.seq if isinstance(self.response, Reply) else None

    @property
    def ok(self) -> bool:
        return isinstance(self.response, Reply) and self.response.code == 0


class LineClient:
    """One TCP connection to a controller (or to the proxy in front of it)."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, spec: ApiSpec) -> None:
        self._reader = reader
        self._writer = writer
        self._spec = spec
        self._framer = LineFramer()
        self._waiting: list[Exchange] = []  # requests without their Response yet, oldest first
        self._by_seq: dict[int, Exchange] = {}
        self._changed = asyncio.Event()
        self._closed = False
        self._pump = asyncio.ensure_future(self._read_loop())

    @classmethod
    async def connect(cls, host: str, port: int, spec: ApiSpec) -> LineClient:
        reader, writer = await asyncio.open_connection(host, port)
        return cls(reader, writer, spec)

    async def _read_loop(self) -> None:
        try:
            while True:
                chunk = await self._reader.read(65536)
                if not chunk:
                    break
                for line in self._framer.feed(chunk):
                    self._on_line(decode(line.data))
        except (ConnectionError, OSError):
            pass
        finally:
            self._closed = True
            self._changed.set()

    def _on_line(self, text: str) -> None:
        reply = parse_reply(text, self._spec)
        if isinstance(reply, ParseError) or reply.kind is ReplyKind.RESPONSE:
            if self._waiting:
                ex = self._waiting.pop(0)
                ex.response = reply
                if isinstance(reply, Reply) and reply.seq is not None and reply.code == 0:
                    self._by_seq[reply.seq] = ex
        elif reply.seq is not None and reply.seq in self._by_seq:
            ex = self._by_seq[reply.seq]
            if reply.kind is ReplyKind.FEEDBACK:
                ex.feedback.append(reply)
            else:
                ex.delayed = reply
        self._changed.set()

    async def _until(self, done: object, timeout: float) -> None:
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout
        while not done():  # type: ignore[operator]
            if self._closed:
                raise ClientError("the controller closed the connection")
            left = deadline - loop.time()
            if left <= 0:
                raise ClientError("timed out waiting for a reply")
            self._changed.clear()
            try:
                await asyncio.wait_for(self._changed.wait(), left)
            except TimeoutError:
                continue

    async def send(self, line: str | bytes, *, wait: str = "response", timeout: float = 10.0) -> Exchange:
        """Send one request (CRLF added to str lines) and wait for: `response`, `delayed` (its DelayedResponse
        when the Response announced a seq), or `none`."""
        raw = line if isinstance(line, bytes) else line.encode() + b"\r\n"
        ex = Exchange(raw)
        self._waiting.append(ex)
        self._writer.write(raw)
        await self._writer.drain()
        if wait == "none":
            return ex
        await self._until(lambda: ex.response is not None, timeout)
        if wait == "delayed" and ex.seq is not None:
            await self.wait_delayed(ex, timeout)
        return ex

    async def wait_delayed(self, ex: Exchange, timeout: float = 10.0) -> Exchange:
        await self._until(lambda: ex.delayed is not None, timeout)
        return ex

    async def close(self) -> None:
        if not self._writer.is_closing():
            self._writer.close()
        with contextlib.suppress(ConnectionError, OSError):
            await self._writer.wait_closed()
        self._pump.cancel()
