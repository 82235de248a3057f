"""The recorder's queue between the event loop and whatever writes the capture (a thread or a process)."""

from __future__ import annotations

from collections import deque
from typing import Any

from analyzer.protocol.records import Direction, GapRecord, LineRecord, Record


class RecordQueue:
    """The recorder's queue between the event loop and whatever writes: a deque bounded by a record count and a
    byte budget. `submit` (one producer thread) never blocks: a record that does not fit is counted per
    (connection, direction), and the next `submit` that finds room first enqueues a `GapRecord` with the totals,
    so a capture never silently lacks data. The consumer pops `items` and calls `consumed` for each record."""

    __slots__ = ("_consumed_bytes", "_lost", "_size", "_submitted_bytes", "closing", "items", "nbytes")

    def __init__(self, size: int, nbytes: int) -> None:
        self.items: deque[Any] = deque()
        self._size = size
        self.nbytes = nbytes
        self._submitted_bytes = 0  # written only by the producer
        self._consumed_bytes = 0  # written only by the consumer
        self._lost: dict[tuple[int, Direction | None], list[int]] = {}  # key -> [lines, bytes, first time, events]
        self.closing = False

    def submit(self, record: Record) -> None:
        if self._lost and not self.closing:
            self.flush_lost()
        size = len(record.line.data) + 64 if type(record) is LineRecord else 128
        if len(self.items) >= self._size or self._submitted_bytes - self._consumed_bytes + size > self.nbytes \
                or self.closing:
            self._count_lost(record)
            return
        self._submitted_bytes += size
        self.items.append(record)

    def put(self, item: object) -> None:
        """Enqueue a marker outside the bounds (an attachment, the end)."""
        self.items.append(item)

    def consumed(self, record: object) -> None:
        self._consumed_bytes += len(record.line.data) + 64 if type(record) is LineRecord else 128  # type: ignore[attr-defined]

    @property
    def losing(self) -> bool:
        """Records were dropped and the gap record that counts them is not queued yet."""
        return bool(self._lost)

    @property
    def below_half(self) -> bool:
        """Under half of both bounds: a writer that was behind has caught up."""
        return len(self.items) < self._size // 2 and (self._submitted_bytes - self._consumed_bytes) < self.nbytes // 2

    def backlog(self) -> tuple[int, int]:
        return len(self.items), self._submitted_bytes - self._consumed_bytes

    @property
    def progress(self) -> int:
        return self._consumed_bytes

    def _count_lost(self, record: Record) -> None:
        if isinstance(record, LineRecord):
            key: tuple[int, Direction | None] = (record.connection, record.direction)
            lines, nbytes = 1, len(record.line.data) + len(record.line.terminator.value)
        elif isinstance(record, GapRecord):
            key = (record.connection, record.direction)
            lines, nbytes = record.lines_lost, record.bytes_lost
        else:
            key = (record.connection, None)
            lines, nbytes = 0, 0
        entry = self._lost.get(key)
        if entry is None:
            self._lost[key] = [lines, nbytes, record.time_ns, 0 if lines or nbytes else 1]
        else:
            entry[0] += lines
            entry[1] += nbytes
            if not (lines or nbytes):
                entry[3] += 1

    def flush_lost(self, force: bool = False) -> None:
        for key in list(self._lost):
            if not force and (
                len(self.items) >= self._size or self._submitted_bytes - self._consumed_bytes + 128 > self.nbytes
            ):
                return
            lines, nbytes, first, events = self._lost.pop(key)
            reason = "recorder queue full"
            if events:
                reason += f"; {events} connection events lost"
            self._submitted_bytes += 128
            self.items.append(GapRecord(key[0], key[1], first, lines, nbytes, reason))
