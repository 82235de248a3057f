"""The asyncio driver of the simulator: sockets and the clock around the sans-IO `ControllerState`.

How this works: one `asyncio.Protocol` per client connection feeds bytes to the shared ControllerState with the
loop's monotonic time and writes out what comes back; one loop timer, re-armed after every call, polls the state
at `next_deadline()` so DelayedResponses and Feedback go out on time. A `Close` event closes the socket (with an
RST when the event asks for a reset). An exception while handling one connection's bytes closes that connection
only and is logged; a client that stops reading while more than `MAX_WRITE_BUFFER` bytes of replies wait for it
is dropped. `Stop` (Shutdown) closes the listener and ends `serve_forever()`.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import logging
import signal
import socket
import struct
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from analyzer.protocol.spec import ApiSpec
from analyzer.sim.faults import Fault
from analyzer.sim.state import Close, ControllerState, Outgoing, Send, Stop

log = logging.getLogger("analyzer.sim")

MAX_WRITE_BUFFER = 4 * 1024 * 1024


class _Client(asyncio.Protocol):
    def __init__(self, server: SimServer) -> None:
        self.server = server
        self.id = next(server._ids)
        self.transport: asyncio.Transport | None = None
        self.peer: Any = None

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        assert isinstance(transport, asyncio.Transport)
        self.transport = transport
        self.peer = transport.get_extra_info("peername") or ("?", 0)
        self.server.clients[self.id] = self
        log.info("conn %d: open from %s:%s", self.id, self.peer[0], self.peer[1])
        self.server.dispatch(self.server.state.open(self.id, self.peer, self.server.now()))

    def data_received(self, data: bytes) -> None:
        srv = self.server
        try:
            out = srv.state.receive(self.id, data, srv.now())
        except Exception:
            log.exception("conn %d: internal error; closing this connection", self.id)
            self.abort(reset=False)
            return
        srv.dispatch(out)

    def eof_received(self) -> bool | None:
        # A half-close ends the connection (replies already written are flushed). Replies still pending
        # (DelayedResponses of running moves) are lost, as the connection no longer counts as open for
        # set_ip_default either: use `nc -q SECONDS` / keep the socket open to see them.
        return False

    def connection_lost(self, exc: Exception | None) -> None:
        srv = self.server
        srv.clients.pop(self.id, None)
        log.info("conn %d: closed%s", self.id, f" ({exc})" if exc else "")
        with contextlib.suppress(Exception):
            srv.dispatch(srv.state.close(self.id, srv.now()))

    def send(self, data: bytes) -> None:
        t = self.transport
        if t is None or t.is_closing():
            return
        t.write(data)
        if t.get_write_buffer_size() > MAX_WRITE_BUFFER:
            log.info("conn %d: client does not read (%d bytes waiting); dropped", self.id, t.get_write_buffer_size())
            self.abort(reset=True)

    def abort(self, reset: bool) -> None:
        t = self.transport
        if t is None or t.is_closing():
            return
        if reset:
            sock = t.get_extra_info("socket")
            if sock is not None:
                with contextlib.suppress(OSError):
                    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
            t.abort()
        else:
            t.close()


class SimServer:
    """A listening simulator. Create with `await start_sim(...)`."""

    def __init__(self, state: ControllerState) -> None:
        self.state = state
        self.clients: dict[int, _Client] = {}
        self._ids = itertools.count(1)
        self._server: asyncio.base_events.Server | None = None
        self._timer: asyncio.TimerHandle | None = None
        self._loop = asyncio.get_running_loop()
        self._stopped = asyncio.Event()
        self.host = ""
        self.port = 0

    def now(self) -> float:
        return self._loop.time()

    async def listen(self, host: str, port: int) -> None:
        self._server = await self._loop.create_server(lambda: _Client(self), host, port, reuse_address=True)
        sock = self._server.sockets[0].getsockname()
        self.host, self.port = str(sock[0]), int(sock[1])

    def dispatch(self, out: Iterable[Outgoing]) -> None:
        for ev in out:
            if isinstance(ev, Send):
                c = self.clients.get(ev.conn)
                if c is not None:
                    c.send(ev.data)
            elif isinstance(ev, Close):
                c = self.clients.get(ev.conn)
                if c is not None:
                    log.info("conn %d: closing (%s)", ev.conn, ev.reason)
                    c.abort(ev.reset)
            elif isinstance(ev, Stop):
                log.info("controller stopped (%s)", ev.reason)
                self._loop.call_soon(self._stop)
        self._arm()

    def _arm(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None
        due = self.state.next_deadline()
        if due is not None:
            self._timer = self._loop.call_at(due, self._tick)

    def _tick(self) -> None:
        self._timer = None
        try:
            out = self.state.poll(self.now())
        except Exception:
            log.exception("simulator timer failed")
            out = []
        self.dispatch(out)

    def _stop(self) -> None:
        if self._server is not None:
            self._server.close()
        for c in list(self.clients.values()):
            c.abort(reset=False)
        if self._timer is not None:
            self._timer.cancel()
        self._stopped.set()

    async def close(self) -> None:
        self._stop()
        if self._server is not None:
            with contextlib.suppress(Exception):
                await asyncio.wait_for(self._server.wait_closed(), 2.0)

    async def wait_stopped(self) -> None:
        await self._stopped.wait()


async def start_sim(
    host: str = "127.0.0.1",
    port: int = 0,
    *,
    cells: Sequence[Path | str] = (),
    faults: Iterable[Fault] = (),
    speedup: float = 1.0,
    state: ControllerState | None = None,
    spec: ApiSpec | None = None,
) -> SimServer:
    """Start a simulator on the running loop and return once it listens (`port=0`: any free port, see `.port`).
    `spec`: the rules it answers by (rules/ with a site's overlay: it then accepts what that firmware accepts)."""
    server = SimServer(state or ControllerState(spec, cells=cells, faults=faults, speedup=speedup))
    await server.listen(host, port)
    log.info("simulator listening on %s:%d (faults: %s, speedup %g)", server.host, server.port,
             ",".join(sorted(f.value for f in server.state.faults)) or "none", server.state.speedup)
    return server


async def serve(
    host: str = "127.0.0.1",
    port: int = 9999,
    *,
    cells: Sequence[Path | str] = (),
    faults: Iterable[Fault] = (),
    speedup: float = 1.0,
    ready: asyncio.Future[tuple[str, int]] | None = None,
    spec: ApiSpec | None = None,
) -> None:
    """Run a simulator until Shutdown or cancellation; `ready` gets (host, port) once it listens."""
    server = await start_sim(host, port, cells=cells, faults=faults, speedup=speedup, spec=spec)
    if ready is not None and not ready.done():
        ready.set_result((server.host, server.port))
    try:
        await server.wait_stopped()
    finally:
        await server.close()


def run_sim(
    host: str = "127.0.0.1",
    port: int = 9999,
    *,
    cells: Sequence[Path | str] = (),
    faults: Iterable[Fault] = (),
    speedup: float = 1.0,
    spec: ApiSpec | None = None,
) -> None:
    """Blocking entry point of `rapidplan-analyzer sim`: serves until SIGINT/SIGTERM or Shutdown."""

    async def main() -> None:
        task = asyncio.ensure_future(serve(host, port, cells=cells, faults=faults, speedup=speedup, spec=spec))
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(NotImplementedError, RuntimeError):
                loop.add_signal_handler(sig, task.cancel)
        with contextlib.suppress(asyncio.CancelledError):
            await task

    asyncio.run(main())
