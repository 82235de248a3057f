"""The one place that knows MCAP: capture records, the writer thread, and the reader (see docs/capture-format.md)."""

from analyzer.capture.format import FORMAT_VERSION
from analyzer.capture.reader import ReadReport, read_metadata, read_records, resolve_capture_paths
from analyzer.capture.writer import CaptureError, CaptureWriter, check_writable, metadata_for
from analyzer.protocol.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)

__all__ = [
    "FORMAT_VERSION",
    "CaptureError",
    "CaptureWriter",
    "ClosedBy",
    "ConnectionEvent",
    "ConnectionEventKind",
    "Direction",
    "GapRecord",
    "LineRecord",
    "ReadReport",
    "Record",
    "check_writable",
    "metadata_for",
    "read_metadata",
    "read_records",
    "resolve_capture_paths",
]
