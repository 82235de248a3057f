"""Text from a capture made safe for a terminal: control characters shown, never obeyed.

A controller reply (or a hostile capture) can hold ESC sequences that recolour, retitle or clear the screen,
move the cursor over earlier findings, or write to the clipboard (OSC 52). Everything the offline tools print
from a capture goes through `printable`: C0 controls other than newline and tab, DEL, the C1 range and the
Unicode bidirectional overrides (which reorder what is shown) become visible escapes such as `\\x1b`.
"""

from __future__ import annotations

import re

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
