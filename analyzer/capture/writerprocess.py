"""The recorder's writer in a process of its own: `CaptureWriter`'s interface, the writing elsewhere.

Why: in the proxy's process the writer thread spends tens of microseconds of CPU per line holding the GIL
(JSON for the line and its foxglove.Log twin, mcap's message records, chunk building), and a reply that arrives
while it holds the GIL waits for the switch interval before the event loop can forward it: the proxy's latency
tail. Here the proxy's process only packs each chunk it read into a few bytes (0.2 us compiled) and hands
batches to a child process, which runs the one `CaptureWriter` (analyzer/capture/writer.py) with everything it
does: framing the chunks into lines, MCAP, compression, rotation, the disk reserve, fsync at close.

How this works: `submit` (event loop) appends to the same bounded `RecordQueue` the in-process writer uses, so
overflow becomes the same gap records. A sender thread wakes every `_SEND_SECONDS` while records come (backing off when idle), packs what is queued
(chunks and lines as a struct header plus their bytes; the rare connection events and gaps as the capture's JSON)
and writes
it to the child with one `send_bytes`, which releases the GIL while it writes. The child submits to its
`CaptureWriter` and stops reading while that writer's backlog is high, so a slow disk fills the pipe, then our
queue, and the drop happens here, counted, once. A reader thread receives the child's messages: write errors
(to `on_error`, as the in-process writer reports them) and, at close, the final statistics and file names.

The file is opened by the child before the constructor returns: an unwritable path is refused at start with the
writer's own one-line CaptureError. If the proxy's process dies, the child sees its pipe close and finishes the
file (summary and footer); if the child dies, that is said loudly once and forwarding goes on (what it wrote is
readable up to its last chunk). The child ignores SIGINT and SIGHUP, which reach the whole process group: the
proxy stops it through the pipe.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
import time
from collections.abc import Callable, Mapping
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from orjson import dumps, loads

from analyzer.capture.codec import Attachment, pack, unpack
from analyzer.capture.format import CaptureError
from analyzer.capture.queue import RecordQueue
from analyzer.capture.writer import CaptureWriter, QueueSide, Recording, WriterStats
from analyzer.protocol.records import Direction

PRIORITY_ENV = "RAPIDPLAN_CHILD_PRIORITY"  # "normal": record's children keep normal priority (below_forwarding)
RECORDER_ENV = "RAPIDPLAN_RECORDER"  # "thread": write from a thread of this process (to compare, or to rule it out)
_SEND_SECONDS = 0.01  # the sender wakes this often: about one pipe write per 10 ms, whatever the line rate
_IDLE_SECONDS = 0.1  # ... backing off to this while nothing comes (RecordQueue.pause)
MAX_BATCH = 4096  # records per pipe message at most (the recorder's and the live checker's)
_MAX_BATCH_BYTES = 1 << 20  # chunk bytes per pipe message (its join holds the GIL: ~0.1 ms a MiB)
_SLICE = 256  # records taken and packed between voluntary GIL releases of the sender (~50 us compiled)
_START_SECONDS = 60.0  # a slow laptop's spawn + imports; the child answers once the file is open
_CHILD_BACKLOG = 50_000  # records queued in the child's writer before it stops reading (the pipe then fills)
_CHILD_BACKLOG_BYTES = 16 * 1024 * 1024

_END = b""


def open_recording(path: Path | str, metadata: Mapping[str, str], *, process: bool = True,
                   on_fallback: Callable[[str], None] | None = None, **options: Any) -> Recording:
    """The capture writer: in a process of its own when `process` (and RAPIDPLAN_RECORDER is not "thread"),
    else, or where a process cannot start (`on_fallback` hears why), a thread of this one. Raises CaptureError
    (one line) when the output cannot be written."""
    if process and os.environ.get(RECORDER_ENV) != "thread":
        try:
            return WriterProcess(path, metadata, **options)
        except RecorderStartError as e:
            if on_fallback is not None:
                on_fallback(str(e))
    return CaptureWriter(path, metadata, **options)


class RecorderStartError(Exception):
    """The recorder process could not be started (the caller may write from a thread instead)."""


def take_packed(q: RecordQueue) -> tuple[bytes, list[object], bool]:
    """One pipe message's worth of the queue for a child (the recorder's, the live checker's): the packed bytes,
    the records in them (to count consumed once sent) and whether the end marker came. Takes and packs `_SLICE`
    records at a time with a GIL release between: compiled, take and pack never yield it."""
    parts: list[bytes] = []
    sent: list[object] = []
    end = False
    taken = 0
    while len(sent) < MAX_BATCH and taken < _MAX_BATCH_BYTES:
        batch, nbytes, end = q.take(_SLICE, _MAX_BATCH_BYTES - taken)
        taken += nbytes
        if batch:
            parts.append(pack(batch))
            sent += batch
        if end or len(batch) < _SLICE:
            break
        time.sleep(0)  # let the event loop have the GIL
    return b"".join(parts), sent, end


class WriterProcess(QueueSide):
    """A CaptureWriter in a child process (see the module docstring); the same interface for the recorder tap."""

    def __init__(self, path: Path | str, metadata: Mapping[str, str], *, queue_size: int = 200_000,
                 queue_bytes: int = 64 * 1024 * 1024, on_error: Callable[[str], None] | None = None,
                 stall_seconds: float = 30.0, **options: Any) -> None:
        self.path = Path(path)
        self.on_error = on_error
        self.stats = WriterStats()
        self.paths: list[Path] = []
        self.records_written = 0
        self._error: str | None = None
        self._queue = RecordQueue(queue_size, queue_bytes)
        self._stall_seconds = stall_seconds
        self._abandon = threading.Event()
        self._closed = threading.Event()  # the child's final message came, or the child is gone
        self._said_lost = False
        self._stopping = False
        ctx = multiprocessing.get_context("spawn")
        child_in, self._to_child = ctx.Pipe(duplex=False)
        self._from_child, child_out = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_child_main, name="rapidplan-recorder", daemon=True,
                                 args=(child_in, child_out, str(path), dict(metadata),
                                       dict(options, stall_seconds=stall_seconds)))
        try:
            self._proc.start()
        except Exception as e:
            raise RecorderStartError(f"the recorder process could not start ({e!r})") from None
        child_in.close()  # the child holds its own copies; ours would hide its death from us
        child_out.close()
        hello = self._hello()
        if "refused" in hello:
            self._proc.join(5.0)
            raise CaptureError(str(hello["refused"]))
        self.paths = [Path(p) for p in hello["opened"]]
        self._sender = threading.Thread(target=self._send_loop, name="capture-sender", daemon=True)
        self._reader = threading.Thread(target=self._read_loop, name="capture-reader", daemon=True)
        self._sender.start()
        self._reader.start()

    def _hello(self) -> dict[str, Any]:
        try:
            if self._from_child.poll(_START_SECONDS):
                msg: dict[str, Any] = loads(self._from_child.recv_bytes())
                return msg
        except (EOFError, OSError):
            pass
        with contextlib.suppress(Exception):
            self._proc.kill()
        raise RecorderStartError(f"the recorder process did not start (exit code {self._proc.exitcode})")

    # -- called from the event loop thread ---------------------------------------------------------------

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        self._queue.put(Attachment(name, media_type, bytes(data)))

    def abandon(self) -> None:
        self._abandon.set()

    def close(self, timeout: float | None = None) -> None:
        """Send everything queued, let the child finish the file, and take its statistics. Waits while the child
        is alive and not stalled (its own writer gives up after `stall_seconds` without progress), `timeout` in
        all (None: no limit), or until `abandon()`."""
        q = self._queue
        if q.closing:
            return
        q.flush_lost(bounded=False, final=True)
        q.closing = True
        q.put(None)
        start = last = time.monotonic()
        seen = -1
        limit = self._stall_seconds + 10.0  # the child's own writer gives up after stall_seconds without progress
        while not self._closed.wait(0.2):
            now = time.monotonic()
            if q.progress != seen:  # still sending our backlog
                seen, last = q.progress, now
            why = None
            if self._abandon.is_set():
                why = "gave up at a second signal"
            elif timeout is not None and now - start > timeout:
                why = f"still writing after {timeout:.0f} s"
            elif now - last > limit:
                why = f"no progress for {limit:.0f} s"
            if why is not None:
                self._fail(f"recorder: {why} at close; {self.paths[-1] if self.paths else self.path} is readable "
                           "up to its last chunk")
                return
        self._proc.join(5.0)

    # -- threads ---------------------------------------------------------------------------------------

    def _send_loop(self) -> None:
        q = self._queue
        conn = self._to_child
        busy = True
        try:
            while True:
                if len(q.items) < MAX_BATCH:
                    q.pause(busy, _SEND_SECONDS, _IDLE_SECONDS)
                packed, sent, end = take_packed(q)
                busy = bool(sent)
                if sent:
                    conn.send_bytes(packed)  # blocks (this thread only) while the child is behind
                    q.consumed_all(sent)
                if end:
                    conn.send_bytes(_END)
                    return
                if self._closed.is_set():
                    return
        except Exception as e:  # the child is gone (broken pipe) or a bug here: never reaches the proxy
            self._child_lost(f"cannot send to it: {e!r}")

    def _read_loop(self) -> None:
        try:
            while True:
                msg = loads(self._from_child.recv_bytes())
                if "error" in msg:
                    self._fail(str(msg["error"]))
                elif "closed" in msg:
                    self._final(msg["closed"])
                    return
        except Exception as e:  # EOF: the child ended without its final message
            self._child_lost("" if isinstance(e, EOFError) else repr(e))

    def _final(self, st: dict[str, Any]) -> None:
        s = self.stats
        s.lines = {Direction.CLIENT: int(st["client"]), Direction.CONTROLLER: int(st["controller"])}
        s.events, s.gaps = int(st["events"]), int(st["gaps"])
        s.lines_lost, s.bytes_lost = int(st["lines_lost"]), int(st["bytes_lost"])
        self.records_written = int(st["records"])
        self.paths = [Path(p) for p in st["paths"]]
        self._closed.set()

    def _child_lost(self, why: str) -> None:
        self._closed.set()
        if self._said_lost:
            return
        self._said_lost = True
        with contextlib.suppress(Exception):
            self._proc.join(1.0)
        detail = f"; {why}" if why else ""
        self._fail(f"the recorder process ended (exit code {self._proc.exitcode}{detail}); still forwarding, NOT "
                   f"recording from now on; {self.paths[-1] if self.paths else self.path} is readable up to its "
                   "last chunk")
        self._queue.closing = True  # from now on submit() only counts what is not recorded


def below_forwarding() -> None:
    """Called first in each child of `record` (the recorder, the live checker), so its threads inherit it: on
    Linux SCHED_IDLE, whose task any normal one that wakes (the proxy with a reply to forward) preempts at once.
    At normal priority, or at nice 10 or 19, a child that is writing or checking keeps its core for the rest of
    its slice: on 2 cores that was most of the recorder's share of the proxy's p99 (p99 added, bench/proxy.py's
    rtts, 7 rounds: recorder child at normal priority +0.65 ms, SCHED_IDLE +0.40, the proxy with no tap +0.27;
    nice 10 or 19 no better than normal). It still gets every idle cycle, so it keeps up unless both cores are
    saturated by other work; then forwarding wins, the recorder's queue holds minutes of traffic and its gap
    records say what did not fit. Irreversible for an unprivileged process (hence only in children).
    `RAPIDPLAN_CHILD_PRIORITY=normal` leaves the priority alone; macOS gets nice 19, Windows normal priority."""
    if os.environ.get(PRIORITY_ENV) == "normal":
        return
    try:
        os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))  # type: ignore[attr-defined]
        return
    except (AttributeError, OSError):  # not Linux
        pass
    with contextlib.suppress(AttributeError, OSError):
        os.nice(19)


def _child_main(inbox: Connection, outbox: Connection, path: str, metadata: dict[str, str],
                options: dict[str, Any]) -> None:
    """The recorder process: packed records in, one CaptureWriter, errors and the final statistics out."""
    for name in ("SIGINT", "SIGHUP"):  # they reach the whole process group: the proxy stops us through the pipe
        sig = getattr(signal, name, None)
        if sig is not None:
            with contextlib.suppress(ValueError, OSError):
                signal.signal(sig, signal.SIG_IGN)
    below_forwarding()  # before CaptureWriter starts its thread, which inherits it
    lock = threading.Lock()  # the writer thread reports errors while this thread may send

    def send(msg: dict[str, Any]) -> None:
        with lock, contextlib.suppress(Exception):
            outbox.send_bytes(dumps(msg))

    try:
        w = CaptureWriter(path, metadata, on_error=lambda m: send({"error": m}), **options)
    except CaptureError as e:
        send({"refused": str(e)})
        return
    except Exception as e:
        send({"refused": f"cannot write {path}: {e!r}"})
        return
    send({"opened": [str(p) for p in w.paths]})
    while True:
        try:
            msg = inbox.recv_bytes()
        except (EOFError, OSError):  # the proxy's process is gone: finish the file
            break
        if msg == _END:
            break
        for item in unpack(msg):
            if type(item) is Attachment:
                w.add_attachment(item.name, item.media_type, item.data)
            else:
                w.submit(item)  # type: ignore[arg-type]
        n, nbytes = w.backlog()
        while (n > _CHILD_BACKLOG or nbytes > _CHILD_BACKLOG_BYTES) and w.error is None:
            time.sleep(0.005)  # the disk is behind: stop reading, so the pipe and then the proxy's queue fill
            n, nbytes = w.backlog()
    w.close()
    st = w.stats
    send({"closed": {"client": st.lines[Direction.CLIENT], "controller": st.lines[Direction.CONTROLLER],
                     "events": st.events, "gaps": st.gaps, "lines_lost": st.lines_lost, "bytes_lost": st.bytes_lost,
                     "records": w.records_written, "paths": [str(p) for p in w.paths]}})
