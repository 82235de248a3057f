"""The bounded queue between the proxy's event loop and a consumer on another thread (the recorder's writer or
sender, the live checker's sender), and what it does when the consumer falls behind.

Why it cuts at line ends: the proxy queues the bytes it read (`ChunkRecord`s), and the consumer frames them into
lines. A chunk that does not fit is dropped, and the bytes after it would join the half line before it into a
line nobody sent, which the checker would call malformed. So a direction whose dropped bytes end inside a line
also drops what follows up to that line's end, and the gap record (after which the consumer's `ChunkFramer` drops
the line in progress and numbers the next line after the lost ones) counts the line ends lost: every line the
consumer frames is a line that was sent, with its index on the wire.
"""

from __future__ import annotations

import threading
from collections import deque
from typing import Any

from analyzer.protocol.records import (
    ChunkRecord,
    ConnectionEvent,
    Direction,
    GapRecord,
    LineRecord,
    TapRecord,
    new_chunk,
)

_Key = tuple[int, Direction | None]


def _size(record: object) -> int:
    """What a record counts against the byte budget: its bytes and about what Python holds around them."""
    if type(record) is ChunkRecord:
        return len(record.data) + 64  # type: ignore[attr-defined]
    if type(record) is LineRecord:
        return len(record.line.data) + 64  # type: ignore[attr-defined]
    return 128


class RecordQueue:
    """A deque bounded by a record count and a byte budget. `submit` (one producer thread) never blocks: a record
    that does not fit is counted per (connection, direction), and the next `submit` that finds room first
    enqueues a `GapRecord` with the totals (`reason`), so what is consumed never silently lacks data (see the
    module docstring for chunks cut inside a line). A direction's end (an empty chunk) is always queued, after its
    gap. The consumer pops `items` and calls `consumed` for each record, or `take`s slices and calls
    `consumed_all` once it has sent them; `pause` is its sleep between rounds."""

    __slots__ = ("_consumed_bytes", "_cut", "_interval", "_lost", "_size", "_submitted_bytes", "_wake", "closing",
                 "items", "lines_lost", "nbytes", "reason")

    def __init__(self, size: int, nbytes: int, reason: str = "recorder queue full") -> None:
        self.items: deque[Any] = deque()
        self._size = size
        self.nbytes = nbytes
        self.reason = reason
        self._submitted_bytes = 0  # written only by the producer
        self._consumed_bytes = 0  # written only by the consumer
        self._lost: dict[_Key, list[int]] = {}  # key -> [line ends, bytes, first time, events]
        self._cut: set[_Key] = set()  # directions whose dropped bytes end inside a line
        self.lines_lost = 0  # in the gap records queued so far
        self.closing = False
        self._wake = threading.Event()  # set by `put`: ends the consumer's pause
        self._interval = 0.0  # the consumer's current pause

    def submit(self, record: TapRecord) -> None:
        if type(record) is ChunkRecord and not record.data:
            self._end(record)
            return
        if self._lost and not self.closing:
            if self._cut and type(record) is ChunkRecord:
                key: _Key = (record.connection, record.direction)
                if key in self._cut:
                    rest = self._resync(key, record)
                    if rest is None:
                        return
                    record = rest
            self.flush_lost()
        size = _size(record)
        if len(self.items) >= self._size or self._submitted_bytes - self._consumed_bytes + size > self.nbytes \
                or self.closing:
            self._count_lost(record)
            return
        self._submitted_bytes += size
        self.items.append(record)

    def keep(self, record: TapRecord) -> None:
        """Enqueue a record outside the bounds (rare ones whose loss would mislead the consumer more than their
        size costs: a direction's end, a connection event), after the gaps of what was dropped before it, and
        counted in the byte budget like any other."""
        if self._lost:
            self.flush_lost(bounded=False)
        self._submitted_bytes += _size(record)
        self.items.append(record)

    def put(self, item: object) -> None:
        """Enqueue a marker outside the bounds and the budget (an attachment, the end); the consumer's pause ends."""
        self.items.append(item)
        self._wake.set()

    def pause(self, busy: bool, base: float, longest: float) -> None:
        """The consumer's sleep between rounds: `base` after a round that found records (a batch gathers) or when
        some are queued, doubling up to `longest` while the queue stays empty (an idle `record` must not wake
        hundreds of times a second), ended early by `put`. The producer never signals: that would cost the
        event loop a system call per turn."""
        self._wake.clear()
        if busy or self.items:
            self._interval = min(base, longest)
        else:
            self._interval = min(max(self._interval, base / 2) * 2, longest)
        self._wake.wait(self._interval)

    def consumed(self, record: object) -> None:
        self._consumed_bytes += _size(record)

    def take(self, limit: int, limit_bytes: int = 1 << 62) -> tuple[list[object], int, bool]:
        """For a sender to a child process: pop up to `limit` items, fewer once their chunks' bytes reach
        `limit_bytes`; with them those bytes, and True when the end marker (None, `put` at close) came, which is
        not returned. They count against the budget until `consumed_all` (sent: no longer held here)."""
        items = self.items
        out: list[object] = []
        taken = 0
        while items and len(out) < limit and taken < limit_bytes:
            item = items.popleft()
            if item is None:
                return out, taken, True
            if type(item) is ChunkRecord:
                taken += len(item.data)
            out.append(item)
        return out, taken, False

    def consumed_all(self, records: list[object]) -> None:
        n = 0
        for r in records:
            if type(r) is ChunkRecord or type(r) is LineRecord or type(r) is GapRecord or type(r) is ConnectionEvent:
                n += _size(r)
        self._consumed_bytes += n

    @property
    def losing(self) -> bool:
        """Records were dropped and the gap record that counts them is not queued yet."""
        return bool(self._lost)

    @property
    def below_half(self) -> bool:
        """Under half of both bounds: a consumer that was behind has caught up."""
        return len(self.items) < self._size // 2 and (self._submitted_bytes - self._consumed_bytes) < self.nbytes // 2

    def backlog(self) -> tuple[int, int]:
        return len(self.items), self._submitted_bytes - self._consumed_bytes

    @property
    def progress(self) -> int:
        return self._consumed_bytes

    def _end(self, end: ChunkRecord) -> None:
        if self.closing:
            return
        key: _Key = (end.connection, end.direction)
        if key in self._lost:
            if key in self._cut:  # the cut line never ended
                self._cut.discard(key)
                self._lost[key][0] += 1
            self._queue_gap(key)
        self.keep(end)

    def _resync(self, key: _Key, chunk: ChunkRecord) -> ChunkRecord | None:
        """The bytes after a drop that ended inside a line: that line's rest is lost too, up to its end."""
        entry = self._lost[key]
        data = chunk.data
        end = data.find(b"\n")
        if end < 0:
            entry[1] += len(data)
            return None
        self._cut.discard(key)
        entry[0] += 1
        entry[1] += end + 1
        rest = data[end + 1:]
        return new_chunk(chunk.connection, chunk.direction, chunk.time_ns, rest) if rest else None

    def _count_lost(self, record: TapRecord) -> None:
        events = 0
        if type(record) is ChunkRecord:
            key: _Key = (record.connection, record.direction)
            data = record.data
            lines, nbytes = data.count(b"\n"), len(data)
            if data.endswith(b"\n"):
                self._cut.discard(key)
            else:
                self._cut.add(key)
        elif type(record) is LineRecord:
            key = (record.connection, record.direction)
            lines, nbytes = 1, len(record.line.data) + len(record.line.terminator.value)
        elif type(record) is GapRecord:
            key = (record.connection, record.direction)
            lines, nbytes = record.lines_lost, record.bytes_lost
        else:
            key = (record.connection, None)
            lines, nbytes, events = 0, 0, 1
        entry = self._lost.get(key)
        if entry is None:
            self._lost[key] = [lines, nbytes, record.time_ns, events]
        else:
            entry[0] += lines
            entry[1] += nbytes
            entry[3] += events

    def flush_lost(self, bounded: bool = True, final: bool = False) -> None:
        """Queue the gap records of what was dropped: while there is room (`bounded`), and not yet for a direction
        cut inside a line, whose gap follows the rest of that line, unless `final` (the end: the line is lost)."""
        for key in list(self._lost):
            if key in self._cut:
                if not final:
                    continue
                self._cut.discard(key)
                self._lost[key][0] += 1
            if bounded and (
                len(self.items) >= self._size or self._submitted_bytes - self._consumed_bytes + 128 > self.nbytes
            ):
                return
            self._queue_gap(key)

    def _queue_gap(self, key: _Key) -> None:
        lines, nbytes, first, events = self._lost.pop(key)
        reason = self.reason
        if events:
            reason += f"; {events} connection events lost"
        self.lines_lost += lines
        self._submitted_bytes += 128
        self.items.append(GapRecord(key[0], key[1], first, lines, nbytes, reason))
