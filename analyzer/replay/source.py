"""Loading a capture as a `Conversation` through the one capture reader (the replay package's only file IO)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from analyzer.capture.format import CaptureError
from analyzer.capture.reader import ReadReport, read_metadata, read_records, resolve_capture_paths
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.conversation import Conversation, pair_records

if TYPE_CHECKING:
    from analyzer.capture.summary import Progress


@dataclass(frozen=True, slots=True)
class LoadedCapture:
    name: str  # as given on the command line
    paths: tuple[Path, ...]
    conversation: Conversation
    metadata: dict[str, str]  # the first file's metadata record
    notes: tuple[str, ...]  # damage the reader survived (the capture is read up to it)


def load_capture(arg: str, spec: ApiSpec, progress: Progress | None = None) -> LoadedCapture:
    """Raises CaptureError (one line) when `arg` names nothing readable as a capture. `progress(paths, records)`
    wraps the record stream (the CLI's progress bar)."""
    paths = resolve_capture_paths(arg)
    metas = read_metadata(paths)
    report = ReadReport()
    records = read_records(paths, report)
    conversation = pair_records(records if progress is None else progress(paths, records), spec)
    if report.records == 0 and report.problems:
        raise CaptureError(report.problems[0])
    notes = tuple(f"incomplete capture: {p}" for p in report.problems)
    return LoadedCapture(arg, tuple(paths), conversation, metas[0] if metas else {}, notes)
