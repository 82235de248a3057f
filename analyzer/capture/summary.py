"""Progress over a capture: how many records it holds, read from the MCAP summary alone (the end of each file).

None when a file has no summary (a recording that did not finish) or cannot be read: the caller then shows a
count without a total. Never raises: an estimate must not stop the work it describes.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from pathlib import Path

from analyzer.capture.format import TOPIC_CONNECTIONS, TOPIC_GAPS, TOPIC_LINES
from analyzer.protocol.records import Record

RECORD_TOPICS = frozenset({TOPIC_LINES, TOPIC_CONNECTIONS, TOPIC_GAPS})  # what read_records yields

# Wraps the record stream of a capture, given its paths: how a command shows progress (check_capture,
# load_capture) while the code that reads knows nothing of terminals.
Progress = Callable[[Sequence[Path], Iterable[Record]], Iterable[Record]]


def record_count(paths: Iterable[Path | str]) -> int | None:
    from mcap.reader import make_reader

    total = 0
    for path in paths:
        try:
            with open(path, "rb") as fh:
                summary = make_reader(fh).get_summary()
        except Exception:  # damaged or truncated: no estimate, the reader itself will say what is wrong
            return None
        if summary is None or summary.statistics is None:
            return None
        counts = summary.statistics.channel_message_counts
        total += sum(n for cid, n in counts.items()
                     if cid in summary.channels and summary.channels[cid].topic in RECORD_TOPICS)
    return total
