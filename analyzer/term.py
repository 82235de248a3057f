"""The terminal conventions every command follows: colour, live views, progress bars, plurals, and text from a
capture made safe to print.

- Colour: `NO_COLOR` (any non-empty value) turns it off, `FORCE_COLOR` (non-empty) turns it on, `TERM=dumb` turns
  it off, and otherwise a stream is coloured only when it is a terminal (no-color.org, force-color.org).
- Live views (`record`, `replay`) redraw in place only when stdout is an interactive terminal; anywhere else
  (a pipe, a file, a CI log, `TERM=dumb`) they print one plain line per event.
- Progress bars go to stderr, only when stderr is an interactive terminal, and only once the work has taken
  longer than a second, so quick runs and logs stay clean.

- Safe text: a controller reply (or a hostile capture) can hold ESC sequences that recolour, retitle or clear
  the screen, move the cursor over earlier findings, or write to the clipboard (OSC 52). Everything the offline
  tools print from a capture goes through `printable`: C0 controls other than newline and tab, DEL, the C1 range
  and the Unicode bidirectional overrides (which reorder what is shown) become visible escapes such as `\\x1b`.

Only the standard library at import: rich is loaded when a bar is actually drawn.
"""

from __future__ import annotations

import os
import re
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from typing import IO, Any, TypeVar

T = TypeVar("T")

_UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u202a-\u202e\u2066-\u2069]")


def _escape(m: re.Match[str]) -> str:
    c = ord(m.group())
    return f"\\x{c:02x}" if c < 0x100 else f"\\u{c:04x}"


def printable(text: str, newlines: bool = True) -> str:
    """`text` with every control character escaped; newlines (and tabs) kept unless `newlines` is false."""
    out = _UNSAFE.sub(_escape, text)
    if not newlines:
        out = out.replace("\n", "\\n").replace("\t", "\\t")
    return out


def _dumb() -> bool:
    return os.environ.get("TERM", "") == "dumb"


def is_interactive(stream: IO[Any] | None = None) -> bool:
    """Whether `stream` (default stdout) is a terminal that can redraw: a tty, and TERM is not dumb."""
    stream = sys.stdout if stream is None else stream
    try:
        return bool(stream.isatty()) and not _dumb()
    except (AttributeError, ValueError):  # closed, or not a real stream
        return False


def use_color(stream: IO[Any] | None = None) -> bool:
    """Whether to colour what goes to `stream` (default stdout)."""
    if os.environ.get("NO_COLOR"):
        return False
    if os.environ.get("FORCE_COLOR"):
        return True
    return is_interactive(stream)


def plural(n: int, noun: str, many: str | None = None) -> str:
    """`1 error`, `2 errors`, `1 info`: the count and the noun in the right number."""
    return f"{n} {noun if n == 1 else (many or noun + 's')}"


class Progress:
    """A rich progress bar on stderr for `items` of a long batch run: count, items/s and, given a total, ETA.

    Appears only after `delay` seconds and only on an interactive stderr; it is removed when the work ends.
    Counting costs one integer step per item; the clock is read every `every` items. A callable `total` is
    asked only when the bar appears (a quick run never pays for the estimate).
    """

    def __init__(self, description: str, total: int | Callable[[], int | None] | None = None, unit: str = "lines",
                 delay: float = 1.0, every: int = 2048) -> None:
        self.description = description
        self.total = total
        self.unit = unit
        self.delay = delay
        self.every = every
        self.enabled = is_interactive(sys.stderr)
        self._start = time.monotonic()
        self._bar: Any = None
        self._task: Any = None
        self.count = 0

    def track(self, items: Iterable[T]) -> Iterator[T]:
        if not self.enabled:
            yield from items
            return
        every = self.every
        n = 0
        try:
            for item in items:
                n += 1
                if n % every == 0:
                    self.update(n)
                yield item
        finally:
            self.count = n
            self.close()

    def update(self, count: int) -> None:
        if not self.enabled:
            return
        if self._bar is None:
            if time.monotonic() - self._start < self.delay:
                return
            self._open()
        self._bar.update(self._task, completed=count)

    def _open(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            ProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )
        from rich.progress import Progress as Bar
        from rich.text import Text

        unit = self.unit
        if callable(self.total):
            self.total = self.total()

        class Rate(ProgressColumn):  # rich's own speed column says `it/s` or bytes
            def render(self, task: Any) -> Text:
                return Text(f"{task.speed:,.0f} {unit}/s" if task.speed else "")

        columns: list[Any] = [TextColumn("{task.description}")]
        columns += [BarColumn(), MofNCompleteColumn()] if self.total else [TextColumn("{task.completed:,} " + unit)]
        columns += [Rate(), TimeElapsedColumn()]
        if self.total:
            columns += [TextColumn("ETA"), TimeRemainingColumn()]
        self._bar = Bar(*columns, console=Console(stderr=True), transient=True, refresh_per_second=4)
        self._task = self._bar.add_task(self.description, total=self.total)
        self._bar.start()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.stop()
            self._bar = None

