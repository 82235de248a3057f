"""A small asyncio RapidPlan client that sends lines and waits for their replies, as a careful PLC does.

Used by the demo's scripted session, by replay's driver (`analyzer.replay.driver.ReplayClient`) and by tests. It
frames replies with the shared LineFramer and pairs them with the checker's reply lifecycle, fed as lines go out
and come in (`analyzer.replay.conversation.LivePairing`): the same pairing `check` and `diff` apply to a capture, so
a request the controller skipped is settled without a Response instead of taking the next request's.
"""

from __future__ import annotations

import asyncio
import contextlib
import time
from dataclasses import dataclass

from analyzer.protocol.framer import Line, LineFramer
from analyzer.protocol.messages import ParseError, Reply
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.conversation import LivePairing, RequestLine


class ClientError(Exception):
    """The controller did not answer as the protocol requires (timeout or closed connection)."""


@dataclass(frozen=True, slots=True)
class Exchange:
    """One request and every reply it got (a view of the pairing's RequestLine)."""

    request: RequestLine

    @property
    def line(self) -> bytes:
        return self.request.wire

    @property
    def response(self) -> Reply | ParseError | None:
        return self.request.response

    @property
    def delayed(self) -> Reply | None:
        return self.request.delayed

    @property
    def feedback_ns(self) -> list[int]:
        return self.request.feedback_ns

    @property
    def seq(self) -> int | None:
        return self.request.seq

    @property
    def ok(self) -> bool:
        return isinstance(self.response, Reply) and self.response.code == 0


class LineClient:
    """One TCP connection to a controller (or to the proxy in front of it).

    `pairing` may be shared by several clients (each with its own `number`), so seqs pair session-wide."""

    def __init__(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter, spec: ApiSpec,
                 pairing: LivePairing | None = None, number: int = 1) -> None:
        self._reader = reader
        self._writer = writer
        self._spec = spec
        self.pairing = pairing or LivePairing(spec)
        self.number = number  # this connection's number in the pairing
        self._sent = 0
        self._framer = LineFramer()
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
                    self._on_line(line)
        except (ConnectionError, OSError):
            pass
        finally:
            self._closed = True
            self._changed.set()

    def _on_line(self, line: Line) -> None:
        self.pairing.received(self.number, line, time.time_ns())
        self._changed.set()

    def _write(self, wire: bytes, index: int | None = None, topic: str | None = None,
               answerable: bool | None = None) -> RequestLine:
        """Register `wire` with the pairing (as line `index`, default the next one) and write it."""
        self._sent = index if index is not None else self._sent + 1
        t = time.time_ns()
        self._writer.write(wire)  # first: the checker's work must not delay a timed send (its reply is read later)
        return self.pairing.sent(self.number, self._sent, wire, t, topic, answerable)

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
        when the Response announced a seq), or `none`. A request the controller skipped (a later one was
        answered first) ends the wait without a Response."""
        raw = line if isinstance(line, bytes) else line.encode() + b"\r\n"
        rl = self._write(raw)
        ex = Exchange(rl)
        await self._writer.drain()
        if wait == "none" or not rl.answerable:  # blank or 2 KB+: the controller sends nothing back
            return ex
        await self._until(lambda: rl.response is not None or rl.settled, timeout)
        if wait == "delayed" and ex.seq is not None:
            await self.wait_delayed(ex, timeout)
        return ex

    async def wait_delayed(self, ex: Exchange, timeout: float = 10.0) -> Exchange:
        await self._until(lambda: ex.request.settled, timeout)
        return ex

    async def close(self) -> None:
        if not self._writer.is_closing():
            self._writer.close()
        with contextlib.suppress(ConnectionError, OSError):
            await self._writer.wait_closed()
        self._pump.cancel()
