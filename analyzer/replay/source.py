"""Loading a capture as a `Conversation` through the one capture reader (the replay package's only file IO)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from analyzer.capture.reader import ReadReport, read_metadata, read_records, resolve_capture_paths
from analyzer.capture.writer import CaptureError
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.pairing import Conversation, pair_records


@dataclass(frozen=True, slots=True)
class LoadedCapture:
    name: str  # as given on the command line
    paths: tuple[Path, ...]
    conversation: Conversation
    metadata: dict[str, str]  # the first file's metadata record
    notes: tuple[str, ...]  # damage the reader survived (the capture is read up to it)


def load_capture(arg: str, spec: ApiSpec) -> LoadedCapture:
    """Raises CaptureError (one line) when `arg` names nothing readable as a capture."""
    paths = resolve_capture_paths(arg)
    metas = read_metadata(paths)
    report = ReadReport()
    conversation = pair_records(read_records(paths, report), spec)
    if report.records == 0 and report.problems:
        raise CaptureError(report.problems[0])
    notes = tuple(f"incomplete capture: {p}" for p in report.problems)
    return LoadedCapture(arg, tuple(paths), conversation, metas[0] if metas else {}, notes)
