"""Running a `record` session: writer + taps + proxy on one event loop, until SIGINT/SIGTERM."""

from __future__ import annotations

import asyncio
import contextlib
import signal
import sys
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from analyzer.capture.records import Direction
from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.proxy.live import LiveView, PlainLog
from analyzer.proxy.recorder import RecorderTap
from analyzer.proxy.server import Network, Proxy, ProxyStats
from analyzer.proxy.taps import Console, NoteLevel, Tap, build_taps


@dataclass(frozen=True, slots=True)
class RecordResult:
    stats: ProxyStats
    lines: dict[Direction, int]
    gaps: int
    lines_lost: int
    files: list[Path]
    error: str | None


def _install_signals(loop: asyncio.AbstractEventLoop, stop: asyncio.Event) -> None:
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError, ValueError):  # Windows, or not the main thread
            with contextlib.suppress(ValueError, OSError):
                signal.signal(sig, lambda *_: loop.call_soon_threadsafe(stop.set))


async def record_session(
    listen: tuple[str, int],
    upstream: tuple[str, int],
    writer: CaptureWriter,
    live: bool,
    allow: list[Network],
    stop: asyncio.Event | None = None,
    live_checker: Callable[[Console], Tap] | None = None,
    observe_hz: float | None = None,
) -> RecordResult:
    """`live_checker`: builds the live checking tap on the run's console (made by the command layer).
    `observe_hz`: also poll the moving robots' joints on a connection of our own (analyzer.proxy.observer)."""
    console: LiveView | PlainLog = LiveView() if live else PlainLog()

    def loud(message: str) -> None:
        print(f"rapidplan-analyzer: RECORDING FAILED: {message}", file=sys.stderr, flush=True)
        console.note(f"RECORDING FAILED: {message}", NoteLevel.ERROR)

    writer.on_error = loud  # the writer reports from its own thread; both sinks accept that
    checker_tap = live_checker(console) if live_checker is not None else None
    taps = build_taps(RecorderTap(writer), console, checker_tap)
    observer = None
    if observe_hz:
        from analyzer.protocol.spec import load_spec
        from analyzer.proxy.observer import JointObserver

        observer = JointObserver(upstream, observe_hz, writer.submit, lambda: proxy.reserve_connection_number(),
                                 load_spec())
        taps.insert(1, observer)
    proxy = Proxy(listen, upstream, taps, allow=allow)
    loop = asyncio.get_running_loop()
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
    print(
        f"rapidplan-analyzer: listening on {proxy.bound}, forwarding to {proxy.upstream_label}, "
        f"recording to {writer.paths[0]}",
        file=sys.stderr,
        flush=True,
    )
    await stop.wait()
    if observer is not None:
        await observer.stop()  # before the proxy tells the recorder to close the file
    await proxy.stop()
    return RecordResult(
        proxy.stats, dict(writer.stats.lines), writer.stats.gaps, writer.stats.lines_lost, list(writer.paths),
        writer.error,
    )


def open_writer(
    out: Path, listen: str, upstream: str, rotate_bytes: int | None, rotate_seconds: float | None,
    extra_metadata: Mapping[str, str] | None = None,
) -> CaptureWriter:
    """Raises CaptureError (one line) when the output cannot be written: checked before anything listens."""
    return CaptureWriter(
        out, metadata_for(listen, upstream, **(extra_metadata or {})), rotate_bytes=rotate_bytes,
        rotate_seconds=rotate_seconds,
    )


def run_record(
    listen: tuple[str, int],
    upstream: tuple[str, int],
    writer: CaptureWriter,
    live: bool,
    allow: list[Network],
    live_checker: Callable[[Console], Tap] | None = None,
    observe_hz: float | None = None,
) -> RecordResult:
    # The writer thread must not hold the GIL for the default 5 ms while a reply waits to be forwarded.
    sys.setswitchinterval(0.0005)
    return asyncio.run(record_session(listen, upstream, writer, live, allow, live_checker=live_checker,
                                      observe_hz=observe_hz))
