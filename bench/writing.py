"""Writing a benchmark's corpus with the real CaptureWriter, at the pace its writer thread sustains.

A corpus is set-up, not the measurement, and must be written whole on any machine. Queuing a million records
at once leaves the writer thread minutes behind on a slow machine, and CaptureWriter.close gives up after its
timeout with the rest unwritten. Here the submitter waits whenever the thread is more than `backlog` records
behind, so close only ever waits for that tail; a corpus that is not written whole raises instead of being
timed. The file appears under its name only once complete (a killed run leaves no half corpus to reuse).
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from analyzer.capture.writer import CaptureWriter


class PacedWriter:
    def __init__(self, path: Path, metadata: Mapping[str, str], backlog: int = 20_000, **kw: Any) -> None:
        self.path = path
        self._partial = path.with_name(path.name + ".partial")
        self._w = CaptureWriter(self._partial, metadata, queue_size=4 * backlog, queue_bytes=1 << 30, **kw)
        self.backlog = backlog
        self.submitted = 0
        self.waited = 0.0  # seconds spent waiting for the writer thread

    def _written(self) -> int:
        s = self._w.stats
        return sum(s.lines.values()) + s.events + s.gaps

    def submit(self, record: Any) -> None:
        self._w.submit(record)
        self.submitted += 1
        if self.submitted - self._written() > self.backlog:
            t = time.perf_counter()
            while self.submitted - self._written() > self.backlog // 2 and self._w.error is None:
                time.sleep(0.005)
            self.waited += time.perf_counter() - t

    def close(self) -> None:
        self._w.close(timeout=3600.0)  # only the bounded tail is left to write
        s = self._w.stats
        if self._w.error or s.lines_lost or self._written() != self.submitted:
            self._partial.unlink(missing_ok=True)
            raise RuntimeError(f"benchmark corpus {self.path} not written whole: "
                               f"{self._w.error or f'{self._written()} of {self.submitted} records'}")
        os.replace(self._partial, self.path)
