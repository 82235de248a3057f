"""Running a `record` session: writer + taps + proxy on one event loop, until SIGINT, SIGTERM or SIGHUP.

SIGHUP (the terminal closed) is a clean stop like Ctrl-C: the file is finished. A second signal during the
stop tells the writer to give up waiting (what is written stays readable). Everything the run prints goes
through `ConsoleOut` queues (analyzer/proxy/console.py), so a closed or blocked terminal never holds up the loop;
errors the event loop itself reports (accept failures, transport errors) are one line each, rate-limited.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from analyzer.capture.writer import Recording, metadata_for
from analyzer.protocol.records import Direction
from analyzer.proxy.addresses import Network
from analyzer.proxy.console import ConsoleOut, LiveView, PlainLog, Repeats
from analyzer.proxy.server import Proxy, ProxyStats
from analyzer.proxy.tap import Console, NoteLevel, Tap
from analyzer.taps import build_taps
from analyzer.taps.recorder import RecorderTap


@dataclass(frozen=True, slots=True)
class RecordResult:
    stats: ProxyStats
    lines: dict[Direction, int]
    gaps: int
    lines_lost: int
    files: list[Path]
    error: str | None
    console_dropped: int = 0  # lines of console output dropped because the terminal blocked or broke


STOP_SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP") if hasattr(signal, n))


def _install_signals(loop: asyncio.AbstractEventLoop, stop: asyncio.Event) -> None:
    for sig in STOP_SIGNALS:
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError, ValueError):  # Windows, or not the main thread
            with contextlib.suppress(ValueError, OSError):
                signal.signal(sig, lambda *_: loop.call_soon_threadsafe(stop.set))


def _second_signal_abandons(loop: asyncio.AbstractEventLoop, writer: Recording) -> None:
    """During the stop the loop is busy closing the file: a plain handler runs even then."""
    for sig in STOP_SIGNALS:
        with contextlib.suppress(NotImplementedError, RuntimeError, ValueError, OSError):
            loop.remove_signal_handler(sig)
            signal.signal(sig, lambda *_: writer.abandon())


def _loop_errors(say: Callable[[str], None]) -> Callable[[asyncio.AbstractEventLoop, dict[str, Any]], None]:
    """asyncio's own error reports (e.g. accept() out of descriptors): one line, never a traceback each."""
    repeats = Repeats(say)

    def handler(loop: asyncio.AbstractEventLoop, context: dict[str, Any]) -> None:
        exc = context.get("exception")
        msg = str(context.get("message", "event loop error"))
        detail = f": {type(exc).__name__}: {exc}" if exc is not None else ""
        repeats.say((msg, type(exc).__name__), f"rapidplan-analyzer: {msg}{detail}")

    return handler


async def record_session(
    listen: tuple[str, int],
    upstream: tuple[str, int],
    writer: Recording,
    live: bool,
    allow: list[Network],
    stop: asyncio.Event | None = None,
    live_checker: Callable[[Console], Tap] | None = None,
    observe_hz: float | None = None,
    max_connections: int = 16,
    idle_timeout: float | None = None,
    per_client_source: bool = False,
    err: ConsoleOut | None = None,
    out: ConsoleOut | None = None,
) -> RecordResult:
    """`live_checker`: builds the live checking tap on the run's console (made by the command layer).
    `observe_hz`: also poll the moving robots' joints on a connection of our own (analyzer.taps.joints).
    `err`/`out`: the run's non-blocking stderr/stdout (made here when not given)."""
    err = err or ConsoleOut(sys.stderr, name="stderr")
    out = out or ConsoleOut(sys.stdout, name="stdout")
    console: LiveView | PlainLog = LiveView() if live else PlainLog(out)

    def loud(message: str) -> None:
        err.write(f"rapidplan-analyzer: RECORDING FAILED: {message}")
        console.note(f"RECORDING FAILED: {message}", NoteLevel.ERROR)

    writer.on_error = loud  # the writer reports from its own thread; both sinks accept that

    def behind(message: str, dropping: bool) -> None:
        err.write(f"rapidplan-analyzer: {message}")
        console.note(message, NoteLevel.ERROR if dropping else NoteLevel.WARNING)

    writer.on_behind = behind
    checker_tap = live_checker(console) if live_checker is not None else None
    poller = None
    if observe_hz:
        from analyzer.protocol.loader import load_spec
        from analyzer.taps.joints import JointPoller

        # its records go through the proxy's queue: to every tap (the live checker sees the robot move), in order
        poller = JointPoller(upstream, observe_hz, lambda r: proxy.observe(r), lambda: proxy.reserve_connection_number(),
                             load_spec())
    taps = build_taps(RecorderTap(writer), console, checker_tap, poller)
    proxy = Proxy(listen, upstream, taps, allow=allow, max_connections=max_connections, idle_timeout=idle_timeout,
                  per_client_source=per_client_source,
                  on_tap_error=lambda m: err.write(f"rapidplan-analyzer: {m}"))
    loop = asyncio.get_running_loop()
    loop.set_exception_handler(_loop_errors(err.write))
    stop = stop or asyncio.Event()
    _install_signals(loop, stop)
    start_checker = getattr(checker_tap, "start", None)
    if callable(start_checker):
        start_checker()  # the live checker's process is up before the proxy accepts (never raises)
    try:
        await proxy.start()
    except BaseException:
        if checker_tap is not None:
            checker_tap.done()  # e.g. cannot bind: stop the checker process too
        raise
    err.write(
        f"rapidplan-analyzer: listening on {proxy.bound}, forwarding to {proxy.upstream_label}, "
        f"recording to {writer.paths[0]}"
    )
    allowed = ", ".join(str(n) for n in allow) if allow else "any address"
    err.write(f"rapidplan-analyzer: clients allowed from {allowed} (--allow), at most {max_connections} at once "
              f"(--max-connections)")
    await stop.wait()
    _second_signal_abandons(loop, writer)
    if poller is not None:
        await poller.stop()  # before the proxy tells the recorder to close the file
    await proxy.stop()
    return RecordResult(
        proxy.stats, dict(writer.stats.lines), writer.stats.gaps, writer.stats.lines_lost, list(writer.paths),
        writer.error, out.dropped + err.dropped,
    )


def open_writer(
    out: Path, listen: str, upstream: str, rotate_bytes: int | None, rotate_seconds: float | None,
    reserve_bytes: int | None = None, overwrite: bool = False, unique: bool = False,
    per_client_source: bool = False, extra_metadata: Mapping[str, str] | None = None,
    say: Callable[[str], None] | None = None,
) -> Recording:
    """The capture writer of a `record` run, in a process of its own (analyzer.capture.writerprocess: the
    forwarding process then spends about a microsecond per line on recording), or a thread of this one where a
    process cannot start. Raises CaptureError (one line) when the output cannot be written: checked before
    anything listens."""
    from analyzer.capture.writer import RESERVE_BYTES

    # client_source: whether the controller saw each client's own address (RP218 reads it)
    meta = metadata_for(listen, upstream, client_source="per-client" if per_client_source else "shared",
                        **(extra_metadata or {}))
    from analyzer.capture.writerprocess import open_recording

    def fallback(why: str) -> None:
        (say or (lambda m: print(m, file=sys.stderr)))(
            f"rapidplan-analyzer: warning: {why}; recording from a thread of this process instead (forwarding "
            "latency is higher)")

    return open_recording(out, meta, on_fallback=fallback, rotate_bytes=rotate_bytes, rotate_seconds=rotate_seconds,
                          reserve_bytes=RESERVE_BYTES if reserve_bytes is None else reserve_bytes,
                          overwrite=overwrite, unique=unique)


def run_record(
    listen: tuple[str, int],
    upstream: tuple[str, int],
    writer: Recording,
    live: bool,
    allow: list[Network],
    live_checker: Callable[[Console], Tap] | None = None,
    observe_hz: float | None = None,
    **options: Any,
) -> RecordResult:
    """`options`: record_session's admission and console options."""
    # The writer and sender threads must not hold the GIL for the default 5 ms while a reply waits to be
    # forwarded: at 100 us the loop thread gets it back within that when it wakes with bytes to forward.
    sys.setswitchinterval(0.0001)
    session = record_session(listen, upstream, writer, live, allow, live_checker=live_checker,
                             observe_hz=observe_hz, **options)
    with asyncio.Runner(loop_factory=event_loop_factory()) as runner:
        return runner.run(session)


def event_loop_factory() -> Callable[[], asyncio.AbstractEventLoop] | None:
    """uvloop where it is installed (Linux, macOS: libuv's loop forwards with fewer Python calls per chunk),
    else asyncio's own. RAPIDPLAN_ASYNCIO=1 forces asyncio's (to compare, or to rule uvloop out)."""
    if os.environ.get("RAPIDPLAN_ASYNCIO") == "1" or sys.platform == "win32":
        return None
    try:
        import uvloop
    except ImportError:
        return None
    return uvloop.new_event_loop
