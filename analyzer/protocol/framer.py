"""Line framing of one direction of one TCP stream: bytes in, lines out.

How this works: `LineFramer.feed()` takes any chunk of the stream and returns the lines completed by it; `close()`
returns what was left when the stream ended (a line with no terminator). Each `Line` records its exact
terminator, so joining `data + terminator` over every emitted line gives back exactly the bytes fed, whatever
the chunking. A line that grows past `piece_limit` is emitted in pieces (`complete=False` for all but the last),
so a 10 MB line without a newline never holds more than `piece_limit` bytes here; all pieces of one line share
its `index`, and every piece of a line of `max_request_bytes` or more is flagged `oversize`.

A lone CR at the end of a chunk is held back until the next byte shows whether it starts a CRLF; at close it is a
CR terminator. No clock, no socket: the caller stamps times.
"""

from __future__ import annotations

from enum import Enum
from typing import NamedTuple

MAX_REQUEST_BYTES = 2048  # "less than 2KB" (seed 3.1); the exact boundary is an assumed fact in rules/
PIECE_LIMIT = 65536


class Terminator(Enum):
    """How a line ended on the wire."""

    CRLF = b"\r\n"
    LF = b"\n"
    CR = b"\r"
    NONE = b""  # the stream closed, or the line continues in the next piece

    @property
    def label(self) -> str:
        return {b"\r\n": "crlf", b"\n": "lf", b"\r": "cr", b"": "none"}[self.value]


class Line(NamedTuple):
    """One line (or one piece of a very long line) of one direction of a connection.

    A NamedTuple (immutable) rather than a frozen dataclass: one is built for every line framed or read back,
    and a frozen dataclass sets each field through object.__setattr__ (770 ns of a 1.9 us capture read)."""

    index: int  # type: ignore[assignment]  # 1-based index within its connection and direction (shadows tuple.index)
    data: bytes  # the line's bytes without its terminator
    terminator: Terminator
    oversize: bool = False  # the whole line is max_request_bytes or longer
    complete: bool = True  # False: a piece of a longer line; more pieces follow
    offset: int = 0  # byte offset of this piece within its line (0 unless a later piece)

    @property
    def wire(self) -> bytes:
        """The exact bytes this line occupied on the wire."""
        return self.data + self.terminator.value


# The hot paths build their NamedTuples through these: compiled, `Line(...)` calls the class's generated
# `__new__`, a Python function (an interpreted frame per line); `tuple.__new__` is one C call. Every field, in
# order: no defaults here.
def new_line(index: int, data: bytes, terminator: Terminator, oversize: bool, complete: bool, offset: int) -> Line:
    return tuple.__new__(Line, (index, data, terminator, oversize, complete, offset))


class LineFramer:
    """Frames one byte stream into lines; see the module docstring."""

    __slots__ = ("_buf", "_closed", "_index", "_line_len", "_pending_cr", "max_request_bytes", "piece_limit")

    def __init__(self, max_request_bytes: int = MAX_REQUEST_BYTES, piece_limit: int = PIECE_LIMIT) -> None:
        if piece_limit < max_request_bytes:
            raise ValueError("piece_limit must be at least max_request_bytes")
        self.max_request_bytes = max_request_bytes
        self.piece_limit = piece_limit
        self._buf = bytearray()
        self._line_len = 0  # bytes of the current line already emitted as pieces
        self._index = 1
        self._pending_cr = False
        self._closed = False

    @property
    def buffered(self) -> int:
        """Bytes held for the line in progress (bounded by piece_limit + 1)."""
        return len(self._buf) + self._pending_cr

    def feed(self, chunk: bytes) -> list[Line]:
        if self._closed:
            raise ValueError("feed() after close()")
        if not chunk:
            return []
        out: list[Line] = []
        if self._pending_cr:
            self._pending_cr = False
            if chunk[:1] == b"\n":
                self._emit(out, Terminator.CRLF)
                chunk = chunk[1:]
            else:
                self._emit(out, Terminator.CR)
        buf = self._buf
        start = 0
        end = len(chunk)
        find = chunk.find
        while start < end:
            lf = find(b"\n", start)
            cr = find(b"\r", start, lf if lf >= 0 else end)
            if cr < 0 and lf < 0:
                buf += chunk[start:]
                break
            if cr >= 0:
                buf += chunk[start:cr]
                if cr + 1 == end:  # CR at the chunk's end: wait for the next byte
                    self._pending_cr = True
                    start = end
                    break
                if chunk[cr + 1] == 0x0A:
                    self._emit(out, Terminator.CRLF)
                    start = cr + 2
                else:
                    self._emit(out, Terminator.CR)
                    start = cr + 1
            else:
                buf += chunk[start:lf]
                self._emit(out, Terminator.LF)
                start = lf + 1
            if len(buf) > self.piece_limit:
                self._emit_pieces(out)
        if len(buf) > self.piece_limit:
            self._emit_pieces(out)
        return out

    def close(self) -> list[Line]:
        """End of stream: the unterminated rest, if any, becomes a last line."""
        if self._closed:
            return []
        self._closed = True
        out: list[Line] = []
        if self._pending_cr:
            self._pending_cr = False
            self._emit(out, Terminator.CR)
        elif self._buf or self._line_len:
            self._emit(out, Terminator.NONE)
        return out

    def skip(self, lines: int) -> int:
        """`lines` line ends were lost from the stream here (a queue dropped bytes and cut at the next line end:
        analyzer.capture.queue), so the line in progress lost its end: drop what is held of it and number the next
        line as the one after them. Returns the bytes dropped."""
        dropped = len(self._buf) + self._pending_cr
        self._index += lines
        self._buf.clear()
        self._line_len = 0
        self._pending_cr = False
        return dropped

    def _emit(self, out: list[Line], terminator: Terminator) -> None:
        data = bytes(self._buf)
        total = self._line_len + len(data)
        out.append(
            new_line(self._index, data, terminator, total >= self.max_request_bytes, True, self._line_len)
        )
        self._buf.clear()
        self._line_len = 0
        self._index += 1

    def _emit_pieces(self, out: list[Line]) -> None:
        buf = self._buf
        limit = self.piece_limit
        while len(buf) > limit:
            piece = bytes(buf[:limit])
            del buf[:limit]
            out.append(new_line(self._index, piece, Terminator.NONE, True, False, self._line_len))
            self._line_len += len(piece)
