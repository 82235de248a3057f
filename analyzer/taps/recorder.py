"""The recorder tap: hands chunks and connection events to the capture writer (which owns the file and thread,
and frames the chunks into lines there)."""

from __future__ import annotations

from analyzer.capture.writer import Recording
from analyzer.protocol.records import ChunkRecord, ConnectionEvent, GapRecord
from analyzer.proxy.tap import Tap


class RecorderTap(Tap):
    def __init__(self, writer: Recording) -> None:
        self.writer = writer
        self._submit = writer.submit

    def connection(self, event: ConnectionEvent) -> None:
        self._submit(event)

    def chunk(self, record: ChunkRecord) -> None:
        self._submit(record)

    def gap(self, record: GapRecord) -> None:
        self._submit(record)

    def done(self) -> None:
        self.writer.close()
