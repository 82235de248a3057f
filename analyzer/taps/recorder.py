"""The recorder tap: hands lines and connection events to the capture writer (which owns the file and thread)."""

from __future__ import annotations

from analyzer.capture.writer import Recording
from analyzer.protocol.records import ConnectionEvent, LineRecord
from analyzer.proxy.tap import Tap


class RecorderTap(Tap):
    def __init__(self, writer: Recording) -> None:
        self.writer = writer
        self._submit = writer.submit

    def connection(self, event: ConnectionEvent) -> None:
        self._submit(event)

    def line(self, record: LineRecord) -> None:
        self._submit(record)

    def done(self) -> None:
        self.writer.close()
