"""The asyncio TCP proxy: accept, connect upstream, pump bytes both ways unchanged, tell the taps.

How this works: every accepted client gets a `_Pair` with two asyncio Protocols, one per socket. Bytes read on
one side are written to the other side's transport at once, in the `data_received` callback (asyncio writes to
the socket immediately when its buffer is empty, so nothing waits for a line end), and only then queued for the
taps as they were read (`ChunkRecord`s: the proxy does not frame lines; its taps' processes do, see
analyzer.protocol.records). Nothing is ever altered, reordered, held or dropped.

Where the C relay is installed (analyzer/proxy/_relay.c: built with the compiled core, POSIX), a pair's sockets go
to it once upstream is connected (`_Pair.start_relay`): it forwards on a thread of its own, without the GIL, and
queues a copy of each read for the loop, whose turns (`_poll_relays`) put them in the same queue as below. Accept,
admission, connecting, the events and the taps stay here, on one path for both.

The taps hear of the bytes a little later, never the other way round: `data_received` forwards, stamps the
chunk with its arrival time and queues it; the queue is handed to the taps `OBSERVE_AFTER_S` after the first
chunk in it, `OBSERVE_SLICE` chunks per turn of the loop (which polls the sockets in between). Work done at the
moment of forwarding delays the reply that is about to come (and, on a small machine, the wake-up of the process
we just wrote to): measured on 2 cores, taps called in `data_received` added a third to the proxy's median
latency, taps called right after a reply as much, and taps called on a timer no more than this machine's noise
around a bare forwarder's. Framing lines on those turns still doubled the p99 added (docs/proxy.md); handing
over the chunks as read does not show. When more than `OBSERVE_BACKLOG` chunks wait, a turn hands them all over (the
taps must not fall behind the wire without bound; memory stays bounded by what arrives in one turn). Everything
the taps get (chunks, a direction's end, connection events, records of our own connections given to `observe`)
goes through the one queue, so they see it in arrival order; `settled_ns` tells them how far that order is
complete.

Backpressure: each transport has a write-buffer high-water mark; asyncio calls `pause_writing()` on the
destination's protocol when it is exceeded, and we pause *reading the source* until `resume_writing()`. A client
that does not read its replies thus stops the proxy reading the controller, which fills the controller's
socket buffers exactly as it would without the proxy. Memory per connection stays bounded by the marks.

Closing is passed on as the peer would see it: EOF (FIN) on one side becomes `write_eof()` (SHUT_WR) on the
other once its buffered bytes are out; the pair closes when both directions have ended. A reset becomes a reset
(SO_LINGER 0 then abort). An upstream that refuses or cannot be reached makes the proxy reset the client at once
and report `refused`; a client outside `--allow` is reset and reported `rejected`.

Admission: at most `max_connections` client connections are served at once; a client beyond that is reset at
once and counted (`rejected`, reason "connection limit"), never by evicting a connection that works. With
`idle_timeout` a connection on which no byte moved either way for that long is closed (FIN both ways, reason
"idle timeout"). A client whose address is one of our own upstream connections' local addresses is the proxy
talking to itself (an `--upstream` that loops back to the listen address): it is rejected, which ends the loop
at its first turn. `allow` (networks) limits who may connect; `default_allow` is the `record` default.

Connection numbers start at 1 and count every accepted client, refused and rejected ones included.
"""

from __future__ import annotations

import asyncio
import contextlib
import ipaddress
import os
import socket
import struct
import sys
import threading
import time
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from analyzer import native
from analyzer.protocol.records import (
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    new_chunk,
)
from analyzer.proxy.addresses import IP_TRANSPARENT, Network, format_address, is_local_peer
from analyzer.proxy.tap import ProxyInfo, Tap, hooks_of

HIGH_WATER = 256 * 1024
LOW_WATER = 64 * 1024
CONNECT_TIMEOUT = 5.0
OBSERVE_AFTER_S = 0.007  # the taps hear of a chunk this long after it (plus loop lag): not a multiple of the usual
# PLC cycles (2, 5, 10, 20 ms), so a cyclic client's next request does not meet the taps' turn every time; short,
# so that a turn has few chunks to hand over (at 1,000 requests/s: 13 ms 0.21-0.23 ms p99 added, 7 ms 0.11)
OBSERVE_SLICE = 4  # chunks handed to the taps per turn of the loop (the loop polls the sockets in between):
# a reply that arrives during a turn waits for at most this many (16: 0.21-0.23 ms p99 added, 4: 0.12-0.13)
OBSERVE_BACKLOG = 1024  # beyond this many queued chunks a turn hands over all of them
RELAY_POLL_LONGEST_S = 0.1  # the C relays' queues are looked at every OBSERVE_AFTER_S while bytes come, doubling to
# this while none do (an idle proxy with open connections wakes ~10 times a second)
RELAY_COPY_LIMIT = 64 * 1024 * 1024  # bytes a relay's copy for the taps may hold (a stalled loop); beyond: a gap

try:  # the forwarding loop in C (analyzer/proxy/_relay.c), built with the compiled core on POSIX
    from analyzer.proxy import _relay  # type: ignore[attr-defined]
except ImportError:
    _relay = None


def relay_available() -> bool:
    """Whether new proxies forward with the C relay: installed, and neither RAPIDPLAN_PURE=1 nor RAPIDPLAN_RELAY=0."""
    return _relay is not None and native.relay_allowed()


def _nodelay(transport: asyncio.BaseTransport) -> None:
    sock = transport.get_extra_info("socket")
    if sock is not None:
        with contextlib.suppress(OSError):
            sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)


def _reset(transport: asyncio.BaseTransport | None) -> None:
    """Close with RST (SO_LINGER 0), as a peer's reset or a refused connection looks on the wire."""
    abortable = hasattr(transport, "abort")  # uvloop's transports are not asyncio.Transport subclasses
    if transport is None or (transport.is_closing() and not abortable):
        return
    sock = transport.get_extra_info("socket")
    if sock is not None:
        with contextlib.suppress(OSError):
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    if abortable:
        transport.abort()  # type: ignore[attr-defined]
    else:
        transport.close()


@dataclass(slots=True)
class ProxyStats:
    connections: int = 0
    open: int = 0
    refused: int = 0
    rejected: int = 0
    errors: int = 0
    tap_errors: int = 0
    full: int = 0  # clients refused because max_connections were open (also counted in `rejected`)
    idle_closed: int = 0


class _Side(asyncio.Protocol):
    """One socket of a pair. `reads` is the direction of the bytes read from this socket."""

    __slots__ = ("ended", "eof", "lost", "number", "pair", "peer", "reads", "role", "transport")

    def __init__(self, pair: _Pair, reads: Direction) -> None:
        self.pair = pair
        self.number = pair.number
        self.reads = reads
        self.role = ClosedBy.CLIENT if reads is Direction.CLIENT else ClosedBy.CONTROLLER
        self.transport: asyncio.Transport | None = None
        self.peer: _Side | None = None
        self.ended = False  # the taps were told this direction ended
        self.eof = False
        self.lost = False

    def connection_made(self, transport: asyncio.BaseTransport) -> None:
        t: asyncio.Transport = transport  # type: ignore[assignment]  # asyncio's or uvloop's (duck-typed alike)
        self.transport = t
        _nodelay(t)
        t.set_write_buffer_limits(HIGH_WATER, LOW_WATER)
        self.pair.side_made(self)

    def data_received(self, data: bytes) -> None:
        peer = self.peer
        if peer is not None and peer.transport is not None and not peer.lost:
            peer.transport.write(data)  # forwarding first, always
        elif peer is not None and peer.transport is None:
            # Not expected (the client is paused until upstream is up); kept, and queued after the open event so
            # that a capture never has a line of a connection before it opened.
            self.pair.early.append(data)
            return
        # else: the peer socket is gone; the pair is being torn down (as without a proxy, the bytes have no reader)
        self.pair.proxy._observe_chunk(self, data)

    def eof_received(self) -> bool:
        self.pair.side_eof(self)
        return True  # keep the socket open: the other direction may still carry data (half-close)

    def connection_lost(self, exc: Exception | None) -> None:
        self.pair.side_lost(self, exc)

    def pause_writing(self) -> None:
        peer = self.peer
        if peer is not None and peer.transport is not None and not peer.lost:
            peer.transport.pause_reading()

    def resume_writing(self) -> None:
        peer = self.peer
        if peer is not None and peer.transport is not None and not peer.lost and not peer.eof:
            peer.transport.resume_reading()


class _Pair:
    """A client connection and its upstream connection."""

    def __init__(self, proxy: Proxy, number: int) -> None:
        self.proxy = proxy
        self.number = number  # before the sides, which copy it
        self.client = _Side(self, Direction.CLIENT)
        self.upstream = _Side(self, Direction.CONTROLLER)
        self.client.peer = self.upstream
        self.upstream.peer = self.client
        self.client_addr = "?"
        self.upstream_addr = proxy.upstream_label
        self.closed_by: ClosedBy | None = None
        self.reason: str | None = None
        self.finished = False
        self.opened = False
        self.early: list[bytes] = []
        self.last_activity = time.monotonic()
        self.local_addr = ""  # our upstream socket's own address
        self.own_port = 0
        self.relay: Any = None  # the C relay that forwards this pair (its sockets are no longer asyncio's)

    # -- lifecycle -------------------------------------------------------------------------------------

    def side_made(self, side: _Side) -> None:
        assert side.transport is not None
        if side is self.client:
            peer = side.transport.get_extra_info("peername")
            self.client_addr = format_address(peer)
            why = self.proxy._admit(self, peer)
            if why is not None:
                self.proxy.stats.rejected += 1
                self.proxy._event(self, ConnectionEventKind.REJECTED, ClosedBy.PROXY, why)
                self.finished = True
                self.proxy._forget(self)
                _reset(side.transport)
                return
            side.transport.pause_reading()  # until upstream is connected: the kernel holds the bytes
            self.proxy._start_upstream(self)
        else:
            self.upstream_addr = format_address(side.transport.get_extra_info("peername"))
            self.local_addr = format_address(side.transport.get_extra_info("sockname"))
            self.proxy._own.add(self.local_addr)
            if self.client.lost:  # client went away while we were connecting
                side.transport.close()
                return
            self.opened = True
            self.proxy.stats.open += 1
            self.proxy._event(self, ConnectionEventKind.OPEN, None, None)
            if self.early:
                for data in self.early:
                    side.transport.write(data)
                    self.proxy._observe_chunk(self.client, data)
                self.early.clear()
            assert self.client.transport is not None
            self.client.transport.resume_reading()

    def upstream_failed(self, exc: BaseException) -> None:
        self.proxy.stats.refused += 1
        reason = "timeout" if isinstance(exc, TimeoutError) else (getattr(exc, "strerror", None) or repr(exc))
        self.proxy._event(self, ConnectionEventKind.REFUSED, ClosedBy.CONTROLLER, reason)
        for data in self.early:  # what the client sent before the refusal: never forwarded, still recorded
            self.proxy._observe_chunk(self.client, data)
        self.early.clear()
        self.finished = True
        self.client.lost = True
        _reset(self.client.transport)

    def side_eof(self, side: _Side) -> None:
        side.eof = True
        self.last_activity = time.monotonic()
        if self.closed_by is None:
            self.closed_by, self.reason = side.role, "eof"
        self.proxy._end(side)
        peer = side.peer
        assert peer is not None
        if peer.transport is not None and not peer.lost:
            if peer.transport.can_write_eof():
                peer.transport.write_eof()  # after its buffered bytes: SHUT_WR, like the original sender's FIN
            else:
                peer.transport.close()
        if peer.eof or peer.lost:
            self.close_both()

    def close_both(self) -> None:
        if self.relay is not None:
            self.relay.close()  # flushes what is buffered, then FIN; the relay's thread ends
            return
        for s in (self.client, self.upstream):
            if s.transport is not None and not s.lost:
                s.transport.close()  # flushes what is buffered, then FIN

    def side_lost(self, side: _Side, exc: Exception | None) -> None:
        if self.relay is not None:  # the client's transport, closed when its socket went to the relay
            return
        side.lost = True
        peer = side.peer
        assert peer is not None
        if exc is not None:
            self.proxy.stats.errors += 1
            reason = _reason(exc)
            if self.closed_by is None:
                self.closed_by, self.reason = side.role, reason
            if self.opened:
                self.proxy._event(self, ConnectionEventKind.ERROR, side.role, reason)
            if peer.transport is not None and not peer.lost:
                _reset(peer.transport)  # a reset is passed on as a reset
        elif peer.transport is not None and not peer.lost:
            peer.transport.close()
        if not side.eof:
            self.proxy._end(side)
        if (peer.lost or peer.transport is None) and not self.finished:
            self.finished = True
            if self.opened:
                self.proxy.stats.open -= 1
                self.proxy._end(peer)
                self.proxy._event(self, ConnectionEventKind.CLOSE, self.closed_by or ClosedBy.PROXY,
                                  self.reason or "closed")
            self.proxy._forget(self)

    # -- the C relay (when installed): it forwards; these tell the taps what it did ---------------------

    def start_relay(self, upstream: socket.socket) -> None:
        """Upstream is connected: hand both sockets to a relay on a thread of its own (analyzer/proxy/_relay.c).
        The client's asyncio transport (paused since it was accepted: nothing was read) gives up its socket."""
        proxy = self.proxy
        client = self.client.transport
        sock = client.get_extra_info("socket") if client is not None else None
        if self.client.lost or sock is None:  # client went away while we were connecting
            upstream.close()
            return
        with contextlib.suppress(OSError):
            upstream.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self.upstream_addr = format_address(upstream.getpeername())
        self.local_addr = format_address(upstream.getsockname())
        proxy._own.add(self.local_addr)
        client_fd = os.dup(sock.fileno())
        early = b"".join(self.early)  # read by the loop before its transport paused (uvloop reads once first)
        relay = _relay.Relay(client_fd, upstream.detach(), RELAY_COPY_LIMIT, early)
        loop = asyncio.get_running_loop()

        def run() -> None:
            failure: BaseException | None = None
            try:
                relay.run()
            except BaseException as e:  # a bug of ours: said, and the pair is closed as ended by the proxy
                failure = e
            with contextlib.suppress(RuntimeError):  # the loop is closed: the process is ending
                loop.call_soon_threadsafe(self.relay_done, failure)

        self.opened = True
        proxy.stats.open += 1
        proxy._event(self, ConnectionEventKind.OPEN, None, None)
        for data in self.early:  # the relay sends them first; stamped before anything it reads
            proxy._observe_chunk(self.client, data)
        self.early.clear()
        self.relay = relay
        assert client is not None
        try:
            threading.Thread(target=run, name=f"relay-{self.number}", daemon=True).start()
        except RuntimeError as e:  # no thread (a pids limit): the relay never ran; its dealloc closes its sockets
            _reset(client)
            self.relay_done(e)
            return
        client.close()  # its fd only: the socket lives on in the relay's duplicate (no FIN, no reset)
        self.client.transport = self.upstream.transport = None
        proxy._relay_started(self)  # after the open event: nothing of this relay's reaches the taps before it

    def take_relayed(self, into: list[tuple[_Side | None, Any, int]]) -> None:
        """What the relay forwarded since the last look, as the taps' queue entries (in its order)."""
        sides = (self.client, self.upstream)
        for kind, direction, t, payload in self.relay.take():
            side = sides[direction]
            if kind == _relay.DATA:  # bytes forwarded
                into.append((side, payload, t))
            elif kind == _relay.END:  # EOF: passed on as SHUT_WR once its bytes were out
                side.eof = True
                if self.closed_by is None:
                    self.closed_by, self.reason = side.role, "eof"
                if not side.ended:
                    side.ended = True
                    into.append((side, b"", t))
            elif kind == _relay.ERROR:  # this socket failed; the relay reset the other
                self.proxy.stats.errors += 1
                reason = _reason(OSError(payload, os.strerror(payload)))  # as asyncio's exception would say it
                if self.closed_by is None:
                    self.closed_by, self.reason = side.role, reason
                into.append((None, ConnectionEvent(self.number, t, ConnectionEventKind.ERROR, self.client_addr,
                                                   self.upstream_addr, side.role, reason), t))
            else:  # LOST: the relay's copy for the taps fell behind (the loop stalled): whole lines, counted
                lines, nbytes, since = payload
                self.proxy._relay_lost(nbytes)
                into.append((None, GapRecord(self.number, side.reads, since, lines, nbytes,
                                             "the proxy's copy for its taps fell behind; forwarding went on"), t))

    def relay_done(self, failure: BaseException | None) -> None:
        """The relay returned (or never ran): both sockets are closed. Its last entries, then the close event."""
        proxy = self.proxy
        proxy._take_relays([self])
        proxy._relay_ended(self)
        if failure is not None:
            proxy.stats.errors += 1
            self.closed_by, self.reason = ClosedBy.PROXY, f"relay failed ({failure!r})"
            proxy._on_tap_error(f"CONNECTION {self.number}: THE RELAY FAILED ({failure!r}); the connection is closed")
            proxy._event(self, ConnectionEventKind.ERROR, ClosedBy.PROXY, self.reason)
        if not self.finished:
            self.finished = True
            proxy.stats.open -= 1
            for side in (self.client, self.upstream):
                side.lost = True
                proxy._end(side)
            proxy._event(self, ConnectionEventKind.CLOSE, self.closed_by or ClosedBy.PROXY, self.reason or "closed")
        proxy._forget(self)
        self.relay = None  # its pipe now; and a relay that never ran closes its sockets (a reset, after `_reset`)

    def idle_seconds(self, now: float) -> float:
        if self.relay is not None:
            # the relay's clock is CLOCK_MONOTONIC, which time.monotonic is not on macOS
            return max(0, time.clock_gettime_ns(time.CLOCK_MONOTONIC) - int(self.relay.state()[0])) / 1e9
        return now - self.last_activity

    def reset_both(self) -> None:
        if self.relay is not None:
            self.relay.close(True)
            return
        for s in (self.client, self.upstream):
            if not s.lost:
                _reset(s.transport)

    def write_buffered(self) -> int:
        if self.relay is not None:
            return int(self.relay.state()[1])
        n = 0
        for s in (self.client, self.upstream):
            if s.transport is not None and not s.lost:
                n += s.transport.get_write_buffer_size()
        return n


def _reason(exc: BaseException) -> str:
    if isinstance(exc, ConnectionResetError):
        return "reset"
    if isinstance(exc, BrokenPipeError):
        return "broken pipe"
    if isinstance(exc, OSError) and exc.strerror:
        return exc.strerror
    return type(exc).__name__


class Proxy:
    """A listening proxy; `await start()`, later `await stop()`. Taps are called on the loop thread."""

    def __init__(
        self,
        listen: tuple[str, int],
        upstream: tuple[str, int],
        taps: Sequence[Tap] = (),
        allow: Sequence[Network] = (),
        on_tap_error: Callable[[str], None] | None = None,
        max_connections: int = 16,
        idle_timeout: float | None = None,
        per_client_source: bool = False,
    ) -> None:
        self.listen = listen
        self.upstream = upstream
        self.upstream_label = format_address(upstream)
        self.allow = list(allow)
        self.taps = list(taps)
        self.stats = ProxyStats()
        self._on_tap_error = on_tap_error or (lambda m: print(f"rapidplan-analyzer: {m}", file=sys.stderr))
        self._chunk_hooks = hooks_of(self.taps, "chunk")
        self._event_hooks = hooks_of(self.taps, "connection")
        self._gap_hooks = hooks_of(self.taps, "gap")
        self._pairs: dict[int, _Pair] = {}
        self._server: asyncio.base_events.Server | None = None
        self._next = 0
        self._connecting: set[asyncio.Task[Any]] = set()
        self.bound: str = ""
        self.max_connections = max_connections
        self.idle_timeout = idle_timeout
        self._own: set[str] = set()  # local addresses of our upstream connections
        self._own_ports: set[int] = set()  # their ports, known from before they connect
        self.per_client_source = per_client_source
        self._idle_task: asyncio.Task[None] | None = None
        # (side that read it, its bytes, arrival time_ns) or (None, a record given to `observe`, its time_ns), in
        # arrival order; see the module docstring
        self._pending: deque[tuple[_Side | None, Any, int]] = deque()
        self._observing = False  # a slice of the queue is scheduled
        self.relay = relay_available()  # forward with the C relay (see analyzer/proxy/_relay.c)
        self._relays: dict[int, _Pair] = {}  # pairs a relay forwards, by number
        self._relay_poll: asyncio.TimerHandle | None = None
        self._relay_delay = OBSERVE_AFTER_S
        # `settled_ns` (other threads) and the move of relays' entries into `_pending` exclude each other: while
        # entries are between the two, neither tells their time
        self._moving = threading.RLock()

    # -- public ---------------------------------------------------------------------------------------

    async def start(self) -> str:
        loop = asyncio.get_running_loop()
        self._server = await loop.create_server(self._accept, self.listen[0], self.listen[1], reuse_address=True)
        sockets = self._server.sockets
        self.bound = format_address(sockets[0].getsockname()) if sockets else format_address(self.listen)
        if self.idle_timeout:
            self._idle_task = loop.create_task(self._idle_loop())
        info = ProxyInfo(self.bound, self.upstream_label, self.settled_ns)
        for tap, hook in hooks_of(self.taps, "running"):
            self._call(tap, hook, info)
        return self.bound

    @property
    def port(self) -> int:
        return int(self.bound.rpartition(":")[2])

    async def stop(self, drain_seconds: float = 1.0) -> None:
        """Stop accepting, let replies in flight drain briefly, close every connection, then tell the taps."""
        if self._server is not None:
            self._server.close()
        if self._idle_task is not None:
            self._idle_task.cancel()
        deadline = time.monotonic() + drain_seconds
        while self._pairs and time.monotonic() < deadline:
            now = time.monotonic()
            quiet = all(p.write_buffered() == 0 and p.idle_seconds(now) > 0.1 for p in self._pairs.values())
            if quiet:
                break
            await asyncio.sleep(0.02)
        for task in list(self._connecting):
            task.cancel()
        for p in list(self._pairs.values()):
            if p.closed_by is None:
                p.closed_by, p.reason = ClosedBy.PROXY, "shutdown"
            p.close_both()
        deadline = time.monotonic() + 1.0
        while self._pairs and time.monotonic() < deadline:
            await asyncio.sleep(0.01)
        for p in list(self._pairs.values()):  # still not closed (peer not reading): reset
            p.reset_both()
        deadline = time.monotonic() + 1.0
        while self._relays and time.monotonic() < deadline:  # a reset relay returns at once
            await asyncio.sleep(0.005)
        if self._relay_poll is not None:
            self._relay_poll.cancel()
        await asyncio.sleep(0)
        self._drain()
        for tap, hook in hooks_of(self.taps, "done"):
            self._call(tap, hook)

    def observe(self, record: ChunkRecord | ConnectionEvent) -> None:
        """A chunk or connection event of a connection the proxy did not accept (the joint poller's own), for the
        taps, in arrival order with the forwarded traffic (its `time_ns` is its arrival time)."""
        self._queue(None, record, record.time_ns)

    def settled_ns(self) -> int:
        """Everything that arrived before this time (ns since the epoch) has been handed to the taps. Any thread
        may ask (a tap's sender, for the horizon of its timers)."""
        with self._moving:
            now = time.time_ns()
            for pair in list(self._relays.values()):
                t = pair.relay.oldest_ns()
                if t:
                    now = min(now, t - 1)
            try:
                return min(now, self._pending[0][2] - 1)
            except IndexError:
                return now

    def connections(self) -> list[_Pair]:
        return list(self._pairs.values())

    def reserve_connection_number(self) -> int:
        """A connection number for a connection the proxy did not accept (the joint observer's own)."""
        self._next += 1
        return self._next

    def allowed(self, peer: Any) -> bool:
        if not self.allow:
            return True
        try:
            ip = ipaddress.ip_address(peer[0])
        except (ValueError, TypeError, IndexError):
            return False
        if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
            ip = ip.ipv4_mapped
        return any(ip in net for net in self.allow)

    # -- internals ------------------------------------------------------------------------------------

    def _accept(self) -> _Side:
        self._next += 1
        self.stats.connections += 1
        pair = _Pair(self, self._next)
        self._pairs[pair.number] = pair
        return pair.client

    def _start_upstream(self, pair: _Pair) -> None:
        task = asyncio.get_running_loop().create_task(self._connect(pair))
        self._connecting.add(task)
        task.add_done_callback(self._connecting.discard)

    async def _upstream_socket(self, pair: _Pair) -> socket.socket:
        """A socket bound before connecting, so its port is known while it connects (loop detection) and, with
        `per_client_source`, bound to the client's own address (IP_TRANSPARENT)."""
        loop = asyncio.get_running_loop()
        infos = await loop.getaddrinfo(self.upstream[0], self.upstream[1], type=socket.SOCK_STREAM)
        family, _, proto, _, addr = infos[0]
        sock = socket.socket(family, socket.SOCK_STREAM, proto)
        try:
            sock.setblocking(False)
            if self.per_client_source:
                sock.setsockopt(socket.SOL_IP, IP_TRANSPARENT, 1)
                sock.bind((pair.client_addr.rpartition(":")[0].strip("[]"), 0))
            else:
                sock.bind(("::" if family == socket.AF_INET6 else "0.0.0.0", 0))
            pair.own_port = sock.getsockname()[1]
            self._own_ports.add(pair.own_port)
            await loop.sock_connect(sock, addr)
        except BaseException:
            sock.close()
            raise
        return sock

    async def _connect(self, pair: _Pair) -> None:
        loop = asyncio.get_running_loop()
        try:
            async def connect() -> None:
                sock = await self._upstream_socket(pair)
                if self.relay:
                    try:
                        pair.start_relay(sock)
                    except BaseException:
                        sock.close()
                        raise
                else:
                    await loop.create_connection(lambda: pair.upstream, sock=sock)

            await asyncio.wait_for(connect(), CONNECT_TIMEOUT)
        except asyncio.CancelledError:
            pair.upstream_failed(ConnectionAbortedError("proxy shutting down"))
            self._forget(pair)
            raise
        except (OSError, TimeoutError) as e:
            pair.upstream_failed(e)
            self._forget(pair)

    def _forget(self, pair: _Pair) -> None:
        self._pairs.pop(pair.number, None)
        if pair.local_addr:
            self._own.discard(pair.local_addr)
        self._own_ports.discard(pair.own_port)

    def _admit(self, pair: _Pair, peer: Any) -> str | None:
        """Why this client may not be served (None: it may)."""
        if pair.client_addr in self._own or (
            isinstance(peer, tuple) and peer[1] in self._own_ports and is_local_peer(peer[0])
        ):
            return "the proxy's own upstream connection: --upstream leads back to the listen address"
        if not self.allowed(peer):
            return "address not in --allow"
        serving = sum(1 for p in self._pairs.values() if p is not pair and not p.finished)
        if serving >= self.max_connections:
            self.stats.full += 1
            return f"connection limit ({self.max_connections}) reached; no working connection is evicted"
        return None

    async def _idle_loop(self) -> None:
        assert self.idle_timeout is not None
        period = min(1.0, self.idle_timeout / 4)
        while True:
            await asyncio.sleep(period)
            now = time.monotonic()
            for p in list(self._pairs.values()):
                if p.opened and not p.finished and p.idle_seconds(now) > self.idle_timeout \
                        and p.write_buffered() == 0:
                    self.stats.idle_closed += 1
                    if p.closed_by is None:
                        p.closed_by, p.reason = ClosedBy.PROXY, "idle timeout"
                    p.close_both()

    def _relay_started(self, pair: _Pair) -> None:
        self._relays[pair.number] = pair
        if self._relay_poll is None:
            self._relay_delay = OBSERVE_AFTER_S
            self._relay_poll = asyncio.get_running_loop().call_later(OBSERVE_AFTER_S, self._poll_relays)

    def _relay_ended(self, pair: _Pair) -> None:
        self._relays.pop(pair.number, None)

    def _poll_relays(self) -> None:
        """A turn for the relays: what they forwarded goes to the taps (all of it: this thread forwards nothing)."""
        self._relay_poll = None
        took = self._take_relays(list(self._relays.values()))
        if self._pending:
            self._drain()
        if self._relays:
            self._relay_delay = OBSERVE_AFTER_S if took else min(self._relay_delay * 2, RELAY_POLL_LONGEST_S)
            self._relay_poll = asyncio.get_running_loop().call_later(self._relay_delay, self._poll_relays)

    def _take_relays(self, pairs: list[_Pair]) -> bool:
        """Move the relays' entries into `_pending`, in time order with what is there; True when there were any."""
        if not any(p.relay.oldest_ns() for p in pairs):
            return False
        items: list[tuple[_Side | None, Any, int]] = []
        with self._moving:
            for p in pairs:
                p.take_relayed(items)
            if items:
                merged = sorted([*self._pending, *items], key=lambda e: e[2])  # stable: each source is in order
                self._pending.clear()
                self._pending.extend(merged)
        return bool(items)

    def _relay_lost(self, nbytes: int) -> None:
        self.stats.tap_errors += 1
        self._on_tap_error(f"THE TAPS FELL BEHIND: {nbytes} bytes forwarded but not recorded (a gap in the "
                           "capture says where); still forwarding")

    def _observe_chunk(self, side: _Side, data: bytes) -> None:
        # As little as can be, right after the write: until the loop sleeps again, the process we just wrote to
        # may be waiting for this core. The turn makes the record.
        self._queue(side, data, time.time_ns())

    def _queue(self, side: _Side | None, item: Any, t: int) -> None:
        self._pending.append((side, item, t))
        if not self._observing:
            self._observing = True
            asyncio.get_running_loop().call_later(OBSERVE_AFTER_S, self._drain_slice)

    def _drain_slice(self) -> None:
        """A turn's share of the queue; the rest on the next turns (after the loop has polled the sockets)."""
        if self._drain(None if len(self._pending) > OBSERVE_BACKLOG else OBSERVE_SLICE):
            asyncio.get_running_loop().call_soon(self._drain_slice)
        else:
            self._observing = False

    def _drain(self, limit: int | None = None) -> bool:
        """Hand queued records to the taps (all, or `limit`); True when some are left. Each entry leaves the queue
        only after the taps have had it (`settled_ns` reads the queue's head from other threads). What the relays
        forwarded and the loop has not taken yet goes in first, in time order."""
        if self._relays:
            self._take_relays(list(self._relays.values()))
        pending = self._pending
        n = 0
        now = time.monotonic()
        while pending and (limit is None or n < limit):
            side, item, t = pending[0]
            n += 1
            try:
                if side is not None:  # bytes this proxy read
                    side.pair.last_activity = now
                    record = new_chunk(side.number, side.reads, t, item)
                else:
                    record = item
                if type(record) is ChunkRecord:
                    for tap, hook in self._chunk_hooks:
                        try:
                            hook(record)  # type: ignore[operator]
                        except Exception as e:  # switched off from the next record on; the taps after it still get this one
                            self._tap_failed(tap, e)
                elif type(record) is GapRecord:
                    for tap, hook in self._gap_hooks:
                        self._call(tap, hook, record)
                else:
                    for tap, hook in self._event_hooks:
                        self._call(tap, hook, record)
            except Exception as e:  # a bug of ours: said, and the queue goes on (the bytes were forwarded)
                self.stats.tap_errors += 1
                self._on_tap_error(f"CHUNKS NOT GIVEN TO THE TAPS ({e!r}); still forwarding")
            finally:
                pending.popleft()
        return bool(pending)

    def _end(self, side: _Side) -> None:
        """The direction `side` reads ended: the taps frame its unterminated rest as a last line (once)."""
        if not side.ended:
            side.ended = True
            self._queue(side, b"", time.time_ns())

    def _event(self, pair: _Pair, kind: ConnectionEventKind, closed_by: ClosedBy | None, reason: str | None) -> None:
        self._drain()  # what arrived before the event reaches the taps before it
        ev = ConnectionEvent(pair.number, time.time_ns(), kind, pair.client_addr, pair.upstream_addr, closed_by, reason)
        for tap, hook in self._event_hooks:
            self._call(tap, hook, ev)

    def _call(self, tap: Tap, hook: object, *args: Any) -> None:
        try:
            hook(*args)  # type: ignore[operator]
        except Exception as e:
            self._tap_failed(tap, e)

    def _tap_failed(self, tap: Tap, e: Exception) -> None:
        self.stats.tap_errors += 1
        self._chunk_hooks = [(t, h) for t, h in self._chunk_hooks if t is not tap]
        self._event_hooks = [(t, h) for t, h in self._event_hooks if t is not tap]
        self._gap_hooks = [(t, h) for t, h in self._gap_hooks if t is not tap]
        self._on_tap_error(f"TAP {type(tap).__name__} FAILED and is switched off ({e!r}); still forwarding")
