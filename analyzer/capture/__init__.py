"""The one place that knows MCAP: capture records, the writer, and the reader (see docs/capture-format.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from analyzer.capture.format import FORMAT_VERSION, CaptureError
from analyzer.capture.reader import ReadReport, read_metadata, read_records, resolve_capture_paths
from analyzer.protocol.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)

if TYPE_CHECKING:
    from analyzer.capture.writer import CaptureWriter, check_writable, metadata_for


def __getattr__(name: str) -> Any:
    """The writer's names on first use (PEP 562): a command that only reads (check) does not load the MCAP
    writer."""
    if name in ("CaptureWriter", "check_writable", "metadata_for"):
        from analyzer.capture import writer

        value = getattr(writer, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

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
