"""The proxy on real loopback sockets: byte-exactness, closes, resets, refusals, backpressure, concurrency."""

from __future__ import annotations

import asyncio
import contextlib
import random
import socket
import struct
import time
from collections.abc import Awaitable, Callable
from typing import Any

import pytest

from analyzer.protocol.records import (
    ChunkFramer,
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
)
from analyzer.proxy.addresses import default_allow, loops_back, parse_allow, parse_hostport
from analyzer.proxy.server import HIGH_WATER, Proxy
from analyzer.proxy.tap import Tap
from tests.harness import run_async

Handler = Callable[[asyncio.StreamReader, asyncio.StreamWriter], Awaitable[None]]


class ListTap(Tap):
    """What the taps get, and the lines the recorder frames of it (the same `ChunkFramer`)."""

    def __init__(self) -> None:
        self.chunks: list[ChunkRecord] = []
        self.lines: list[LineRecord] = []
        self.events: list[ConnectionEvent] = []
        self.finished = False
        self.framer = ChunkFramer()

    def chunk(self, record: ChunkRecord) -> None:
        self.chunks.append(record)
        self.lines.extend(r for r in self.framer.chunk(record) if type(r) is LineRecord)

    def connection(self, event: ConnectionEvent) -> None:
        self.events.append(event)
        self.lines.extend(r for r in self.framer.feed(event) if type(r) is LineRecord)

    def done(self) -> None:
        self.finished = True

    def wire(self, connection: int, direction: Direction) -> bytes:
        return b"".join(r.line.wire for r in self.lines if r.connection == connection and r.direction is direction)

    def kinds(self, connection: int) -> list[ConnectionEventKind]:
        return [e.kind for e in self.events if e.connection == connection]


async def echo(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
    try:
        while data := await reader.read(65536):
            writer.write(data)
            await writer.drain()
        writer.write_eof()
        await writer.drain()
    except ConnectionError:
        pass
    finally:
        writer.close()


async def with_proxy(handler: Handler | None, body: Callable[[Proxy, ListTap], Awaitable[Any]], **kw: Any) -> Any:
    if handler is not None:
        upstream = await asyncio.start_server(handler, "127.0.0.1", 0)
        up_port = upstream.sockets[0].getsockname()[1]
    else:  # a port nobody listens on
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        up_port = s.getsockname()[1]
        s.close()
        upstream = None
    tap = ListTap()
    proxy = Proxy(("127.0.0.1", 0), ("127.0.0.1", up_port), [tap], **kw)
    await proxy.start()
    try:
        return await body(proxy, tap)
    finally:
        await proxy.stop(drain_seconds=0.2)
        if upstream is not None:
            upstream.close()


async def wait_for(cond: Callable[[], bool], timeout: float = 3.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError("condition not reached")
        await asyncio.sleep(0.01)


def test_parse_helpers() -> None:
    assert parse_hostport("127.0.0.1:5000") == ("127.0.0.1", 5000)
    assert parse_hostport("[::1]:80") == ("::1", 80)
    with pytest.raises(ValueError):
        parse_hostport("localhost")
    with pytest.raises(ValueError):
        parse_allow(["not-a-cidr"])


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_byte_exact_random_chunks_and_garbage(seed: int) -> None:
    rng = random.Random(seed)
    to_controller = bytes(rng.randrange(256) for _ in range(20_000)) + b"\r\n\r\r\n\n{topic: Move}\r"
    to_client = bytes(rng.randrange(256) for _ in range(20_000)) + b"\r"
    received_up = bytearray()

    async def upstream(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        async def send() -> None:
            pos = 0
            while pos < len(to_client):
                n = rng.randrange(1, 3000)
                writer.write(to_client[pos : pos + n])
                pos += n
                await asyncio.sleep(rng.random() * 0.002)
            writer.write_eof()

        task = asyncio.create_task(send())
        while data := await reader.read(rng.randrange(1, 5000)):
            received_up.extend(data)
        await task
        writer.close()

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        pos = 0
        while pos < len(to_controller):
            n = rng.randrange(1, 3000)
            writer.write(to_controller[pos : pos + n])
            pos += n
            await asyncio.sleep(rng.random() * 0.002)
        writer.write_eof()
        got = await reader.read()
        writer.close()
        assert got == to_client
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        assert bytes(received_up) == to_controller
        assert tap.wire(1, Direction.CLIENT) == to_controller
        assert tap.wire(1, Direction.CONTROLLER) == to_client

    run_async(with_proxy(upstream, body))


def test_long_request_passes_and_close_is_recorded() -> None:
    request = b"{topic: Move, id: 1, data: {pose: [" + b"1.0, " * 600 + b"]}}\r\n"
    assert len(request) > 2048

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(request)
        assert await reader.readexactly(len(request)) == request
        writer.write_eof()
        assert await reader.read() == b""
        writer.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        lines = [r for r in tap.lines if r.direction is Direction.CLIENT]
        assert len(lines) == 1 and lines[0].line.oversize and lines[0].line.wire == request
        close = tap.events[-1]
        assert close.kind is ConnectionEventKind.CLOSE and close.closed_by is ClosedBy.CLIENT
        opened = tap.events[0]
        assert opened.kind is ConnectionEventKind.OPEN and opened.client.startswith("127.0.0.1:")

    run_async(with_proxy(echo, body))


def _rst(sock: socket.socket) -> None:
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
    sock.close()


def test_client_reset_mid_request_resets_upstream() -> None:
    seen: list[str] = []

    async def upstream(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        try:
            while await reader.read(100):
                pass
            seen.append("eof")
        except ConnectionResetError:
            seen.append("reset")
        writer.close()

    async def body(proxy: Proxy, tap: ListTap) -> None:
        loop = asyncio.get_running_loop()
        s = socket.create_connection(("127.0.0.1", proxy.port))
        s.sendall(b"{topic: Move, id: 1, data: {tar")
        await wait_for(lambda: len(tap.events) >= 1)
        await asyncio.sleep(0.05)
        await loop.run_in_executor(None, _rst, s)
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        await wait_for(lambda: bool(seen))
        assert seen == ["reset"]
        err = next(e for e in tap.events if e.kind is ConnectionEventKind.ERROR)
        assert err.closed_by is ClosedBy.CLIENT and err.reason == "reset"
        assert tap.wire(1, Direction.CLIENT) == b"{topic: Move, id: 1, data: {tar"  # the unfinished line too

    run_async(with_proxy(upstream, body))


def test_upstream_dies_mid_conversation() -> None:
    async def upstream(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        await reader.readline()
        writer.write(b"Move,0,1\r\n")
        await writer.drain()
        sock = writer.get_extra_info("socket")
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))
        writer.transport.abort()

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(b"{topic: Move, id: 1}\r\n")
        assert await reader.readline() == b"Move,0,1\r\n"
        with pytest.raises(ConnectionResetError):
            await reader.read()
        writer.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        close = tap.events[-1]
        assert close.closed_by is ClosedBy.CONTROLLER and close.reason == "reset"

    run_async(with_proxy(upstream, body))


def test_upstream_refuses() -> None:
    async def body(proxy: Proxy, tap: ListTap) -> None:
        t0 = time.monotonic()
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(b"{topic: GetMode}\r\n")
        with pytest.raises(ConnectionResetError):
            await reader.read()
        assert time.monotonic() - t0 < 1.0
        writer.close()
        await wait_for(lambda: bool(tap.events))
        assert tap.events[0].kind is ConnectionEventKind.REFUSED and tap.events[0].reason
        assert proxy.stats.refused == 1

    run_async(with_proxy(None, body))


def test_half_close_is_passed_on() -> None:
    async def upstream(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        data = await reader.read()  # until the client's FIN
        await asyncio.sleep(0.05)
        writer.write(b"got " + str(len(data)).encode() + b"\r\n")  # reply after the client's half-close
        writer.write_eof()
        writer.close()

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(b"12345")
        writer.write_eof()
        assert await reader.read() == b"got 5\r\n"
        writer.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        assert tap.events[-1].closed_by is ClosedBy.CLIENT and tap.events[-1].reason == "eof"

    run_async(with_proxy(upstream, body))


def test_slow_client_bounded_memory_then_everything_arrives() -> None:
    payload = bytes(random.Random(5).randrange(256) for _ in range(1 << 16)) * 256  # 16 MiB

    async def upstream(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        writer.write(payload)
        await writer.drain()
        writer.write_eof()
        writer.close()

    async def body(proxy: Proxy, tap: ListTap) -> None:
        s = socket.create_connection(("127.0.0.1", proxy.port))
        s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 65536)
        peak = 0
        for _ in range(50):  # 0.5 s of not reading
            await asyncio.sleep(0.01)
            for p in proxy.connections():
                peak = max(peak, p.write_buffered())
        assert 0 < peak <= HIGH_WATER + 512 * 1024
        loop = asyncio.get_running_loop()

        def read_all() -> bytes:
            chunks = []
            while data := s.recv(1 << 20):
                chunks.append(data)
            s.close()
            return b"".join(chunks)

        got = await loop.run_in_executor(None, read_all)
        assert got == payload

    run_async(with_proxy(upstream, body), timeout=20)


def test_hundred_concurrent_connections() -> None:
    async def body(proxy: Proxy, tap: ListTap) -> None:
        async def client(i: int) -> None:
            reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
            msgs = [f"{{topic: GetMode, id: {i}-{k}}}\r\n".encode() for k in range(20)]
            for m in msgs:
                writer.write(m)
                assert await reader.readexactly(len(m)) == m
            writer.write_eof()
            assert await reader.read() == b""
            writer.close()

        await asyncio.gather(*(client(i) for i in range(100)))
        await wait_for(lambda: sum(e.kind is ConnectionEventKind.CLOSE for e in tap.events) == 100)
        assert sum(r.direction is Direction.CLIENT for r in tap.lines) == 2000
        assert sum(r.direction is Direction.CONTROLLER for r in tap.lines) == 2000
        assert len({e.connection for e in tap.events}) == 100

    run_async(with_proxy(echo, body, max_connections=100), timeout=20)


def test_allow_list_rejects_others() -> None:
    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        with pytest.raises(ConnectionResetError):
            writer.write(b"x\r\n")
            await reader.read()
        writer.close()
        await wait_for(lambda: bool(tap.events))
        assert tap.events[0].kind is ConnectionEventKind.REJECTED

    run_async(with_proxy(echo, body, allow=parse_allow(["10.0.0.0/8"])))


def test_stop_closes_open_connections_and_tells_taps() -> None:
    async def main() -> None:
        upstream = await asyncio.start_server(echo, "127.0.0.1", 0)
        tap = ListTap()
        proxy = Proxy(("127.0.0.1", 0), ("127.0.0.1", upstream.sockets[0].getsockname()[1]), [tap])
        await proxy.start()
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(b"{topic: GetMode}\r\n")
        await reader.readline()
        await proxy.stop(drain_seconds=0.2)
        assert await reader.read() == b""
        assert tap.finished and tap.events[-1].closed_by is ClosedBy.PROXY
        writer.close()
        upstream.close()

    run_async(main())


# -- admission (probe 2) ---------------------------------------------------------------------------------


def test_connection_limit_refuses_newcomers_and_keeps_the_working_client() -> None:
    """700 idle connections used to take every descriptor and reset the real client: now the first client keeps
    working while the extra ones are refused at once and counted."""
    async def body(proxy: Proxy, tap: ListTap) -> None:
        r, w = await asyncio.open_connection("127.0.0.1", proxy.port)
        w.write(b"{topic: GetMode, id: 0}\r\n")
        assert await r.readline() == b"{topic: GetMode, id: 0}\r\n"
        idle = [await asyncio.open_connection("127.0.0.1", proxy.port) for _ in range(3)]  # fill the limit
        await wait_for(lambda: proxy.stats.open == 4)
        refused = 0
        for _ in range(50):
            r2, w2 = await asyncio.open_connection("127.0.0.1", proxy.port)
            try:
                got = await asyncio.wait_for(r2.read(), 2.0)
                refused += got == b""
            except ConnectionResetError:
                refused += 1
            w2.close()
        assert refused == 50 and proxy.stats.full == 50
        for k in range(1, 20):  # the working client was never touched
            w.write(b"{topic: GetMode, id: %d}\r\n" % k)
            assert await r.readline() == b"{topic: GetMode, id: %d}\r\n" % k
        reasons = {e.reason for e in tap.events if e.kind is ConnectionEventKind.REJECTED}
        assert reasons == {"connection limit (4) reached; no working connection is evicted"}
        assert len(proxy.connections()) == 4  # rejected ones are forgotten (no leak)
        for _, wi in idle:
            wi.close()
        w.close()

    run_async(with_proxy(echo, body, max_connections=4), timeout=30)


def test_idle_timeout_closes_quiet_connections_only() -> None:
    async def body(proxy: Proxy, tap: ListTap) -> None:
        quiet_r, quiet_w = await asyncio.open_connection("127.0.0.1", proxy.port)
        busy_r, busy_w = await asyncio.open_connection("127.0.0.1", proxy.port)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 1.5:
            busy_w.write(b"{topic: GetMode}\r\n")
            assert await busy_r.readline() == b"{topic: GetMode}\r\n"
            await asyncio.sleep(0.1)
        assert await asyncio.wait_for(quiet_r.read(), 2.0) == b""  # FIN after 0.5 s of silence
        busy_w.write(b"{topic: GetMode}\r\n")
        assert await busy_r.readline() == b"{topic: GetMode}\r\n"
        closes = [e for e in tap.events if e.kind is ConnectionEventKind.CLOSE]
        assert [(e.closed_by, e.reason) for e in closes] == [(ClosedBy.PROXY, "idle timeout")]
        assert proxy.stats.idle_closed == 1
        busy_w.close()
        quiet_w.close()

    run_async(with_proxy(echo, body, idle_timeout=0.5), timeout=20)


def test_upstream_that_is_the_proxy_itself_ends_at_the_first_turn() -> None:
    """An --upstream pointing back at the listen address used to loop 1,012 connections."""
    async def main() -> None:
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        s.close()
        tap = ListTap()
        proxy = Proxy(("127.0.0.1", port), ("127.0.0.1", port), [tap])
        await proxy.start()
        r, w = await asyncio.open_connection("127.0.0.1", port)
        with contextlib.suppress(ConnectionError):
            assert await asyncio.wait_for(r.read(), 3.0) == b""
        await asyncio.sleep(0.3)
        assert proxy.stats.connections <= 3, proxy.stats
        assert any("leads back to the listen address" in (e.reason or "") for e in tap.events)
        w.close()
        await proxy.stop(drain_seconds=0.1)

    run_async(main(), timeout=20)


def test_loops_back_and_default_allow() -> None:
    assert loops_back(("127.0.0.1", 9999), ("localhost", 9999))
    assert loops_back(("0.0.0.0", 9999), ("127.0.0.1", 9999))
    assert not loops_back(("127.0.0.1", 9999), ("127.0.0.1", 9998))
    assert not loops_back(("127.0.0.1", 0), ("127.0.0.1", 0))
    nets = default_allow(("10.20.30.40", 9999))
    assert [str(n) for n in nets] == ["127.0.0.0/8", "::1/128", "10.20.30.0/24"]
    assert [str(n) for n in default_allow(("127.0.0.1", 9999))] == ["127.0.0.0/8", "::1/128"]


def test_taps_hear_after_forwarding_in_arrival_order_with_our_own_records() -> None:
    """The reply is forwarded before any tap hears of the request (the taps' turn comes later, off the moment of
    forwarding); lines, the poller's own records (`observe`) and events reach the taps in arrival order, each
    line stamped with its arrival; `settled_ns` never claims a chunk the taps have not had."""
    from analyzer.proxy.server import OBSERVE_AFTER_S

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        t_sent = time.time_ns()
        writer.write(b"{topic: GetMode, id: 1}\r\n")
        assert await reader.readline() == b"{topic: GetMode, id: 1}\r\n"  # echoed through the proxy
        quick = time.time_ns() - t_sent < OBSERVE_AFTER_S * 1e9 / 2  # (a loaded machine may take longer)
        if quick:
            assert tap.lines == []  # forwarded both ways, the taps not yet told
        settled = proxy.settled_ns()  # checked below against the request's arrival, once the taps know it
        own = proxy.reserve_connection_number()
        proxy.observe(ConnectionEvent(own, time.time_ns(), ConnectionEventKind.OPEN, "observer:1", "c:2"))
        await wait_for(lambda: len(tap.lines) == 2)
        assert proxy.settled_ns() >= t_sent
        c, d = tap.lines
        assert (c.direction, d.direction) == (Direction.CLIENT, Direction.CONTROLLER)
        assert t_sent <= c.time_ns <= d.time_ns
        if quick:
            assert d.time_ns < c.time_ns + int(OBSERVE_AFTER_S * 1e9)  # stamped at arrival, not at our turn
        assert settled < c.time_ns
        assert [e.connection for e in tap.events] == [1, own]  # the open of 1, then ours, as they arrived
        writer.write(b"{topic: GetMode, id: 2}\r\n")
        writer.write_eof()
        assert await reader.read() == b"{topic: GetMode, id: 2}\r\n"
        writer.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        last = [r.line.data for r in tap.lines if r.connection == 1][-2:]
        assert last == [b"{topic: GetMode, id: 2}"] * 2  # both before the close event

    run_async(with_proxy(echo, body))


def test_the_relay_forwards_while_the_loop_stalls_and_its_taps_get_whole_lines_and_a_gap(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """With the C relay, forwarding does not wait for the event loop: a client's round trips complete while the
    loop is blocked (as by a stuck tap). The relay's copy for the taps is bounded; what did not fit is a gap,
    cut at line ends, so every line the taps frame is a line the client sent, at its index on the wire."""
    import threading

    from analyzer.protocol.records import GapRecord
    from analyzer.proxy import server

    if not server.relay_available():
        pytest.skip("the C relay is not in use here (RAPIDPLAN_PURE=1 or RAPIDPLAN_RELAY=0, an editable install, Windows)")
    monkeypatch.setattr(server, "RELAY_COPY_LIMIT", 16384)
    sent = [b"{topic: GetMode, id: %d, data: {pad: %s}}\r\n" % (i, b"x" * (i % 37)) for i in range(1, 801)]
    gaps: list[GapRecord] = []
    listener = socket.create_server(("127.0.0.1", 0))

    def threaded_echo() -> None:  # not on the loop, which the test blocks
        conn, _ = listener.accept()
        while data := conn.recv(65536):
            conn.sendall(data)
        conn.shutdown(socket.SHUT_WR)
        conn.close()

    echo_thread = threading.Thread(target=threaded_echo, daemon=True)
    echo_thread.start()

    def exchange(s: socket.socket, lines: list[bytes], got: bytearray, batch: int = 50, pause: float = 0.0) -> None:
        for i in range(0, len(lines), batch):
            s.sendall(b"".join(lines[i:i + batch]))
            while got.count(b"\n") < i + len(lines[i:i + batch]):
                got.extend(s.recv(65536))
            time.sleep(pause)

    async def main() -> None:
        tap = ListTap()

        def gap(record: GapRecord) -> None:
            gaps.append(record)
            tap.lines.extend(r for r in tap.framer.feed(record) if type(r) is LineRecord)

        tap.gap = gap  # type: ignore[method-assign]
        proxy = Proxy(("127.0.0.1", 0), ("127.0.0.1", listener.getsockname()[1]), [tap])
        await proxy.start()
        s = socket.create_connection(("127.0.0.1", proxy.port), timeout=5)
        s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        await wait_for(lambda: ConnectionEventKind.OPEN in tap.kinds(1))
        first = bytearray()
        exchange(s, sent[:600], first)  # the loop is blocked all along: only the relay can answer
        time.sleep(0.2)
        assert bytes(first) == b"".join(sent[:600])
        await asyncio.sleep(0.3)  # the loop takes what the relay kept, and the gap
        rest = bytearray()
        await asyncio.get_running_loop().run_in_executor(None, exchange, s, sent[600:], rest, 10, 0.02)
        assert bytes(rest) == b"".join(sent[600:])
        s.shutdown(socket.SHUT_WR)
        assert s.recv(10) == b""
        s.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        await proxy.stop(drain_seconds=0.2)
        for direction in (Direction.CLIENT, Direction.CONTROLLER):
            lines = [r.line for r in tap.lines if r.connection == 1 and r.direction is direction]
            lost = sum(g.lines_lost for g in gaps if g.direction is direction)
            assert lost > 0 and lines[-1].index == len(sent)  # a gap, and the lines after it numbered past it
            for line in lines:
                assert line.wire == sent[line.index - 1]
            assert len(lines) + lost == len(sent)
            assert sum(len(x.wire) for x in lines) + sum(g.bytes_lost for g in gaps if g.direction is direction) \
                == len(b"".join(sent))

    try:
        run_async(main(), timeout=30)
    finally:
        listener.close()


def test_a_relay_thread_that_cannot_start_resets_the_client_and_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    """No thread for the relay (a container's pids limit): the client is reset, the connection's events say the
    proxy ended it, and nothing is left open."""
    import threading

    from analyzer.proxy import server

    if not server.relay_available():
        pytest.skip("the C relay is not in use here (RAPIDPLAN_PURE=1 or RAPIDPLAN_RELAY=0, an editable install, Windows)")
    start = threading.Thread.start

    def no_relay_threads(self: threading.Thread) -> None:
        if self.name.startswith("relay-"):
            raise RuntimeError("can't start new thread")
        start(self)

    monkeypatch.setattr(threading.Thread, "start", no_relay_threads)

    async def body(proxy: Proxy, tap: ListTap) -> None:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy.port)
        writer.write(b"{topic: GetMode, id: 1}\r\n")
        with contextlib.suppress(ConnectionError):
            assert await reader.read() == b""
        writer.close()
        await wait_for(lambda: ConnectionEventKind.CLOSE in tap.kinds(1))
        assert tap.kinds(1) == [ConnectionEventKind.OPEN, ConnectionEventKind.ERROR, ConnectionEventKind.CLOSE]
        assert tap.events[-1].closed_by is ClosedBy.PROXY and "relay" in (tap.events[-1].reason or "")
        assert proxy.stats.errors == 1 and proxy.stats.open == 0 and proxy.connections() == []

    run_async(with_proxy(echo, body))
