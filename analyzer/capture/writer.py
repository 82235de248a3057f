"""The recorder's file side: records in, MCAP file(s) out, on a thread of its own.

How this works: `submit()` runs on the proxy's event loop and only appends to a `RecordQueue` (queue.py: a deque, lock-free
operation in CPython), so forwarding never waits on the disk. The queue is bounded by a record count and by a
byte budget; when either is exceeded the record is dropped and counted per (connection, direction), and the
next `submit()` that finds room first enqueues a `GapRecord` with the totals, so a capture never silently lacks
data. The writer thread wakes every few milliseconds while records come (less often when idle), drains the
deque into an `mcap.writer.Writer`, and at least every `flush_interval` seconds closes the chunk in progress
(`Writer.flush()`, which finalises the chunk and flushes the file object). A process killed with SIGKILL
therefore leaves a file whose last complete chunk is at most `flush_interval` old; the reader recovers it
without the summary section.

Rotation (size or time) finishes the current file and starts `<stem>-<NNN><suffix>` with its own metadata
record (`part` = NNN). With rotation enabled even the first file is numbered, so one glob takes the session.

A write failure (disk full, I/O error) is reported once through `on_error` and the `error` property; the thread
then keeps draining the queue, counting what it could not write, so the proxy goes on forwarding.

Disk reserve: about every half second (and every 4 MiB written) the thread looks at the free space; below
`reserve_bytes` it finishes the file cleanly (summary and footer: the reserve pays for them), says so through
`on_error`, and from then on counts what it does not write. The disk is never filled by us.

No overwrite: files are created with O_EXCL; an existing file is refused (`overwrite` replaces it). With
`unique` (the default names) an existing name gets a `-N` suffix instead, so two runs never share a file.

Close: `close()` waits as long as the thread makes progress (a slow laptop with a backlog finishes), gives up
when it stops making progress for `stall_seconds` or when `abandon()` is called (a second Ctrl-C), and then
says how much it wrote.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import sys
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import IO, Any, Protocol

from mcap.writer import CompressionType, Writer

import analyzer
from analyzer.capture import codec
from analyzer.capture.format import (
    CHANNELS,
    FORMAT_VERSION,
    MESSAGE_ENCODING,
    METADATA_NAME,
    PROFILE,
    SCHEMA_ENCODING,
    TOPIC_CONNECTIONS,
    TOPIC_GAPS,
    TOPIC_LINES,
    TOPIC_LOG,
    CaptureError,
    schema_bytes,
)
from analyzer.capture.queue import RecordQueue
from analyzer.protocol.records import (
    ChunkFramer,
    ConnectionEvent,
    Direction,
    GapRecord,
    LineRecord,
    Record,
    TapRecord,
)

MIN_FREE_BYTES = 16 * 1024 * 1024
RESERVE_BYTES = 64 * 1024 * 1024  # record's --disk-reserve default
_SPACE_SECONDS = 0.5
_SPACE_BYTES = 4 * 1024 * 1024
_POLL_SECONDS = 0.005  # the writer looks at its queue this often while records come,
_IDLE_SECONDS = 0.1  # backing off to this while none do (RecordQueue.pause)
_BATCH = 256  # records written between voluntary GIL releases, so the event loop is never held up long


def check_writable(path: Path, min_free_bytes: int = MIN_FREE_BYTES) -> None:
    """Raise CaptureError unless `path` can be created and its disk has `min_free_bytes` free."""
    path = Path(path)
    parent = path.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise CaptureError(f"cannot create directory {parent}: {e.strerror or e}") from None
    if path.is_dir():
        raise CaptureError(f"{path} is a directory, not a capture file")
    existed = path.exists()
    try:
        with open(path, "ab"):
            pass
    except OSError as e:
        raise CaptureError(f"cannot write {path}: {e.strerror or e}") from None
    if not existed:
        path.unlink(missing_ok=True)
    try:
        free = shutil.disk_usage(parent).free
    except OSError:
        return
    if free < min_free_bytes:
        raise CaptureError(f"disk full: only {free // 1024} KiB free for {path} (the recorder keeps "
                           f"{min_free_bytes // (1024 * 1024)} MiB free)")


def unique_path(path: Path, rotating: bool = False) -> Path:
    """`path`, or `<stem>-N<suffix>` for the first N whose file (first part, when rotating) does not exist yet.
    Only a hint: the file is then created with O_EXCL, and a name taken in between is retried."""
    for k in range(0, 10_000):
        cand = path if k == 0 else path.with_name(f"{path.stem}-{k}{path.suffix}")
        if not (part_path(cand, 1) if rotating else cand).exists():
            return cand
    raise CaptureError(f"no free file name like {path}")


def part_path(path: Path, part: int) -> Path:
    return path.with_name(f"{path.stem}-{part:03d}{path.suffix}")


@dataclass(slots=True)
class WriterStats:
    lines: dict[Direction, int] = field(default_factory=lambda: {d: 0 for d in Direction})
    events: int = 0
    gaps: int = 0  # gap records written
    lines_lost: int = 0  # lines reported lost in gap records (queue overflow) or lost after a write error
    bytes_lost: int = 0


class Recording(Protocol):
    """What a recorder writes through: `CaptureWriter` (a thread of this process) or
    `analyzer.capture.writerprocess.WriterProcess` (a process of its own, what `record` uses)."""

    paths: list[Path]
    stats: WriterStats
    on_error: Callable[[str], None] | None
    on_behind: Callable[[str, bool], None] | None  # (message, dropping): the queue started or stopped dropping

    @property
    def error(self) -> str | None: ...

    def submit(self, record: TapRecord) -> None: ...

    def backlog(self) -> tuple[int, int]: ...

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None: ...

    def abandon(self) -> None: ...

    def close(self, timeout: float | None = None) -> None: ...


class QueueSide:
    """What every capture writer does on the event loop's side: queue (never blocking, never raising), and say
    the first failure once (`on_error`, else stderr). CaptureWriter writes from a thread, WriterProcess from a
    process; both subclass this."""

    _queue: RecordQueue
    _error: str | None
    on_error: Callable[[str], None] | None
    # Told when the queue starts dropping (the writer is behind) and when it has caught up again (below half):
    # once per episode. `record` shows both; unset, they go to stderr.
    on_behind: Callable[[str, bool], None] | None = None
    _behind = False

    @property
    def error(self) -> str | None:
        """The first write failure, if any (forwarding goes on; the capture is incomplete from then on)."""
        return self._error

    def submit(self, record: TapRecord) -> None:
        """Queue a record for writing (the proxy's chunks are framed into lines by the writer). Never blocks, never
        raises; call from one thread only."""
        try:
            q = self._queue
            q.submit(record)
            if self._behind:
                if not q.losing and q.below_half:
                    self._say_behind(False)
            elif q.losing:
                self._say_behind(True)
        except Exception as e:  # a recorder bug must never reach the forwarding path
            self._fail(f"recorder: {e!r}")

    def _say_behind(self, behind: bool) -> None:
        self._behind = behind
        message = ("RECORDER BEHIND: its queue is full; lines are NOT recorded until it catches up (a gap record in "
                   "the capture counts them); still forwarding" if behind else
                   "recorder caught up: recording every line again (the capture's gap records count what it lacks)")
        if self.on_behind is None:
            print(f"rapidplan-analyzer: {message}", file=sys.stderr, flush=True)
            return
        with contextlib.suppress(Exception):
            self.on_behind(message, behind)

    def backlog(self) -> tuple[int, int]:
        """(records, bytes) queued and not yet written. A producer faster than the disk (the pcap importer, not
        the proxy) waits while it is high, so nothing it submits is dropped."""
        return self._queue.backlog()

    def _fail(self, message: str) -> None:
        if self._error is None:
            self._error = message
            if self.on_error is not None:
                with contextlib.suppress(Exception):
                    self.on_error(message)
            else:
                print(f"rapidplan-analyzer: RECORDING FAILED: {message}", file=sys.stderr, flush=True)


class CaptureWriter(QueueSide):
    """Writes records to an MCAP file (or a rotated set) from a background thread; see the module docstring."""

    def __init__(
        self,
        path: Path | str,
        metadata: Mapping[str, str],
        rotate_bytes: int | None = None,
        rotate_seconds: float | None = None,
        queue_size: int = 200_000,
        queue_bytes: int = 64 * 1024 * 1024,
        flush_interval: float = 0.5,
        on_error: Callable[[str], None] | None = None,
        foxglove_log: bool = True,
        chunk_size: int = 1024 * 1024,
        reserve_bytes: int = MIN_FREE_BYTES,
        overwrite: bool = False,
        unique: bool = False,
        stall_seconds: float = 30.0,
    ) -> None:
        self.path = Path(path)
        self._reserve = max(0, reserve_bytes)
        self._overwrite = overwrite
        self._stall_seconds = stall_seconds
        self._abandon = threading.Event()
        self.reserve_reached = False
        self.records_written = 0
        self.bytes_written = 0
        self._space_t = 0.0  # when the free space was last looked at (writer thread)
        self._space_pos = 0
        self._metadata = {k: str(v) for k, v in metadata.items()}
        self._metadata.setdefault("tool_version", analyzer.__version__)
        self._metadata.setdefault("api_version", analyzer.API_VERSION)
        self._metadata["format_version"] = FORMAT_VERSION
        self._metadata.setdefault("session_start", _utc_now())
        self._rotate_bytes = rotate_bytes
        self._rotate_seconds = rotate_seconds
        self._rotating = bool(rotate_bytes or rotate_seconds)
        self._flush_interval = flush_interval
        self.on_error = on_error
        self._foxglove_log = foxglove_log
        self._chunk_size = chunk_size

        self._queue = RecordQueue(queue_size, queue_bytes)
        self._q = self._queue.items
        self._framer = ChunkFramer()  # the writer thread's: the proxy queues chunks, the capture holds lines
        self._error: str | None = None
        self.stats = WriterStats()
        self.paths: list[Path] = []
        self._attachments: list[tuple[str, str, bytes]] = []
        self._attached: set[int] = set()  # indexes of _attachments written to the current file

        self._part = 0
        self._file: IO[bytes] | None = None
        self._mcap: Writer | None = None
        self._channels: dict[str, int] = {}
        for _ in range(100):
            if unique:
                self.path = unique_path(self.path, self._rotating)
            first = part_path(self.path, 1) if self._rotating else self.path
            check_writable(first, self._reserve)
            try:
                self._open(first)  # on the caller's thread: an unwritable path fails here, at start
                break
            except FileExistsError:
                if not unique:
                    raise CaptureError(f"{first} exists: refusing to overwrite a recording (give another --out, "
                                       "or --overwrite to replace it)") from None
            except OSError as e:
                raise CaptureError(f"cannot write {first}: {e.strerror or e}") from None
        else:
            raise CaptureError(f"no free file name like {self.path}")
        self._thread = threading.Thread(target=self._run, name="capture-writer", daemon=True)
        self._thread.start()

    # -- called from the event loop thread ---------------------------------------------------------------

    def add_attachment(self, name: str, media_type: str, data: bytes) -> None:
        """Store a file in the capture (an MCAP attachment), in this file and in every later rotated one.
        Called before traffic starts (record --cell); written by the writer thread like everything else."""
        self._attachments.append((name, media_type, bytes(data)))
        self._queue.put(_AttachmentMark(len(self._attachments) - 1))

    def abandon(self) -> None:
        """Stop waiting in `close()` (a second Ctrl-C): what is written stays readable; the rest is lost."""
        self._abandon.set()

    def close(self, timeout: float | None = None) -> None:
        """Write everything queued (and pending gap records), finish the MCAP summary, close the file. Waits as
        long as the writer makes progress; gives up after `stall_seconds` without progress, after `timeout`
        in all (None: no limit), or at `abandon()`."""
        if self._queue.closing:
            return
        self._queue.flush_lost(bounded=False, final=True)
        self._queue.closing = True
        self._queue.put(None)
        start = last_change = time.monotonic()
        seen = -1
        while self._thread.is_alive():
            self._thread.join(0.2)
            now = time.monotonic()
            progress = self.records_written + self._queue.progress
            if progress != seen:
                seen, last_change = progress, now
            why = None
            if self._abandon.is_set():
                why = "gave up at a second signal"
            elif now - last_change > self._stall_seconds:
                why = f"no progress for {self._stall_seconds:.0f} s"
            elif timeout is not None and now - start > timeout:
                why = f"still writing after {timeout:.0f} s"
            if why is not None and self._thread.is_alive():
                self._fail(f"recorder: {why} at close, after writing {self.records_written:,} records "
                           f"({self.bytes_written / 1e6:,.1f} MB) with {len(self._q):,} still queued; "
                           f"{self.paths[-1] if self.paths else self.path} is readable up to its last chunk")
                return

    # -- writer thread -----------------------------------------------------------------------------------

    def _open(self, path: Path) -> None:
        self._part += 1
        f = open(path, "wb" if self._overwrite else "xb")  # noqa: SIM115 - lives until rotation or close
        self._file = f
        self.paths.append(path)
        w = Writer(f, chunk_size=self._chunk_size, compression=CompressionType.ZSTD)
        w.start(profile=PROFILE, library=f"rapidplan-analyzer {analyzer.__version__}")
        meta = dict(self._metadata)
        meta["start_time"] = _utc_now()
        meta["part"] = str(self._part)
        w.add_metadata(METADATA_NAME, meta)
        self._channels = {}
        for topic, schema_name, schema in CHANNELS:
            if topic == TOPIC_LOG and not self._foxglove_log:
                continue
            sid = w.register_schema(schema_name, SCHEMA_ENCODING, schema_bytes(schema))
            self._channels[topic] = w.register_channel(topic, MESSAGE_ENCODING, sid)
        self._attached = set()
        for i in range(len(self._attachments)):  # a rotated file carries the cell model too
            self._attach(w, i)
        w.flush()
        self._mcap = w
        self._opened_at = time.monotonic()

    def _attach(self, w: Writer, i: int) -> None:
        if i in self._attached:
            return
        name, media, data = self._attachments[i]
        now = time.time_ns()
        w.add_attachment(now, now, name, media, data)
        self._attached.add(i)

    def _finish(self) -> None:
        w, f = self._mcap, self._file
        self._mcap = self._file = None
        if w is not None:
            w.finish()
        if f is not None:
            f.flush()
            os.fsync(f.fileno())
            f.close()

    def _space_left(self, now: float) -> None:
        """Below the reserve: finish the file while there is room for its summary, then record no more."""
        f = self._file
        if f is None or not self._reserve:
            return
        pos = f.tell()
        if now - self._space_t < _SPACE_SECONDS and pos - self._space_pos < _SPACE_BYTES:
            return
        self._space_t, self._space_pos = now, pos
        try:
            free = shutil.disk_usage(self.paths[-1].parent).free
        except OSError:
            return
        if free >= self._reserve:
            return
        where = self.paths[-1]
        self.reserve_reached = True
        self._finish()
        self._fail(f"disk reserve reached: {free / 1e6:,.0f} MB free on the disk of {where}, the reserve is "
                   f"{self._reserve / 1e6:,.0f} MB (--disk-reserve). {where} is finished and readable; still "
                   "forwarding, NOT recording from now on")

    def _run(self) -> None:
        q = self._q
        popleft = q.popleft
        last_flush = time.monotonic()
        dirty = False
        stop = False
        n = 1
        while not stop:
            if not q:
                longest = _IDLE_SECONDS
                if dirty:  # the flush is due then
                    longest = min(longest, max(0.001, last_flush + self._flush_interval - time.monotonic()))
                self._queue.pause(n > 0, _POLL_SECONDS, longest)
            n = 0
            while q and n < _BATCH:
                record = popleft()
                if record is None:
                    stop = True
                    break
                n += 1
                self._write(record)
            dirty = dirty or n > 0
            now = time.monotonic()
            if self._mcap is None:  # the file failed or reached the reserve: no flush is ever due again
                dirty = False
                continue
            try:
                if dirty and (stop or now - last_flush >= self._flush_interval):
                    self._mcap.flush()
                    last_flush = now
                    dirty = False
                if not stop and self._rotating and self._should_rotate(now):
                    self._finish()
                    self._open(part_path(self.path, self._part + 1))
                if not stop:
                    self._space_left(now)
            except Exception as e:
                self._write_failed(e)
            if n >= _BATCH:
                time.sleep(0)  # let the event loop have the GIL between batches
        try:
            if self._mcap is not None:
                self._finish()
        except Exception as e:
            self._write_failed(e)

    def _should_rotate(self, now: float) -> bool:
        if self._rotate_seconds and now - self._opened_at >= self._rotate_seconds:
            return True
        return bool(self._rotate_bytes and self._file is not None and self._file.tell() >= self._rotate_bytes)

    def _write_failed(self, e: BaseException) -> None:
        where = self.paths[-1] if self.paths else self.path
        msg = e.strerror if isinstance(e, OSError) and e.strerror else repr(e)
        self._fail(f"cannot write {where}: {msg}; still forwarding, NOT recording from now on")
        self._mcap = None
        if self._file is not None:
            with contextlib.suppress(OSError):
                self._file.close()
            self._file = None

    def _write(self, record: TapRecord | _AttachmentMark) -> None:
        if type(record) is _AttachmentMark:  # not counted in the queue's byte budget: submit() never saw it
            if self._mcap is not None:
                try:
                    self._attach(self._mcap, record.index)
                except Exception as e:
                    self._write_failed(e)
            return
        self._queue.consumed(record)
        if type(record) is LineRecord:  # already framed (the pcap importer's, a test's): the common case there
            self._write_one(record)
            return
        for framed in self._framer.feed(record):  # type: ignore[arg-type]
            self._write_one(framed)

    def _write_one(self, record: Record) -> None:
        stats = self.stats
        w = self._mcap
        if w is None:  # after a write failure: count what is not recorded
            if type(record) is LineRecord:
                stats.lines_lost += 1
                stats.bytes_lost += len(record.line.data) + len(record.line.terminator.value)
            return
        try:
            t = record.time_ns
            ch = self._channels
            self.records_written += 1
            if type(record) is LineRecord:
                self.bytes_written += len(record.line.data) + 2
                w.add_message(ch[TOPIC_LINES], t, codec.encode_line(record), t)
                if self._foxglove_log:
                    w.add_message(ch[TOPIC_LOG], t, codec.log_line(record), t)
                stats.lines[record.direction] += 1
            elif type(record) is ConnectionEvent:
                w.add_message(ch[TOPIC_CONNECTIONS], t, codec.encode_event(record), t)
                if self._foxglove_log:
                    w.add_message(ch[TOPIC_LOG], t, codec.log_event(record), t)
                stats.events += 1
            elif type(record) is GapRecord:
                w.add_message(ch[TOPIC_GAPS], t, codec.encode_gap(record), t)
                if self._foxglove_log:
                    w.add_message(ch[TOPIC_LOG], t, codec.log_gap(record), t)
                stats.gaps += 1
                stats.lines_lost += record.lines_lost
                stats.bytes_lost += record.bytes_lost
        except Exception as e:
            self._write_failed(e)


class _AttachmentMark:
    """In the queue: write attachment `index` now (the writer thread owns the file)."""

    __slots__ = ("index", "time_ns")

    def __init__(self, index: int) -> None:
        self.index = index
        self.time_ns = 0


def _utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def metadata_for(listen: str, upstream: str, **extra: Any) -> dict[str, str]:
    """The metadata record of a proxy capture."""
    meta = {"listen": listen, "upstream": upstream}
    meta.update({k: str(v) for k, v in extra.items()})
    return meta
