"""Records <-> the JSON bytes of MCAP messages (format version 1). Hand-written encoders: they run on the
recorder thread for every line, and `json.dumps` of a dict is about three times slower.

Also the binary packing of records for the pipes from the proxy's process to its children (`pack`, `unpack`):
the one codec of records, in the compiled core, since the forwarding process packs every chunk it reads."""

from __future__ import annotations

import json
import struct
from collections.abc import Callable
from json.encoder import encode_basestring_ascii as _quote  # the C function when available
from typing import Any

from analyzer.capture.format import LOG_ERROR, LOG_INFO, LOG_WARNING
from analyzer.protocol.framer import Terminator, new_line
from analyzer.protocol.records import (
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    new_chunk,
    new_line_record,
)

_loads: Callable[[bytes], Any]
try:  # orjson decodes these small objects ~4x faster than the stdlib; it is a dependency, the stdlib a fallback
    from orjson import loads as _loads
except ImportError:  # pragma: no cover
    _loads = json.loads

_BOOL = ("false", "true")
_ARROW = {Direction.CLIENT: ">", Direction.CONTROLLER: "<"}


def encode_line(r: LineRecord) -> bytes:
    line = r.line
    return (
        f'{{"connection":{r.connection},"direction":"{r.direction.value}","index":{line.index},'
        f'"text":{_quote(line.data.decode("latin-1"))},"terminator":"{line.terminator.label}",'
        f'"oversize":{_BOOL[line.oversize]},"complete":{_BOOL[line.complete]},"offset":{line.offset}}}'
    ).encode()


def encode_event(e: ConnectionEvent) -> bytes:
    return json.dumps(
        {
            "connection": e.connection,
            "kind": e.kind.value,
            "client": e.client,
            "upstream": e.upstream,
            "closed_by": e.closed_by.value if e.closed_by else None,
            "reason": e.reason,
        },
        separators=(",", ":"),
    ).encode()


def encode_gap(g: GapRecord) -> bytes:
    return json.dumps(
        {
            "connection": g.connection,
            "direction": g.direction.value if g.direction else None,
            "lines_lost": g.lines_lost,
            "bytes_lost": g.bytes_lost,
            "reason": g.reason,
        },
        separators=(",", ":"),
    ).encode()


def _log(time_ns: int, level: int, message: str) -> bytes:
    sec, nsec = divmod(time_ns, 1_000_000_000)
    return (
        f'{{"timestamp":{{"sec":{sec},"nsec":{nsec}}},"level":{level},"message":{_quote(message)},'
        f'"name":"rapidplan","file":"","line":0}}'
    ).encode()


def log_line(r: LineRecord) -> bytes:
    line = r.line
    more = "" if line.complete else " …"
    return _log(
        r.time_ns, LOG_INFO, f"#{r.connection} {_ARROW[r.direction]} {line.data.decode('latin-1')}{more}"
    )


def log_event(e: ConnectionEvent) -> bytes:
    level = LOG_INFO if e.kind in (ConnectionEventKind.OPEN, ConnectionEventKind.CLOSE) else LOG_WARNING
    text = f"#{e.connection} {e.kind.value} client={e.client} upstream={e.upstream}"
    if e.closed_by:
        text += f" closed_by={e.closed_by.value}"
    if e.reason:
        text += f" reason={e.reason}"
    return _log(e.time_ns, level, text)


def log_gap(g: GapRecord) -> bytes:
    where = f" {g.direction.value}" if g.direction else ""
    return _log(
        g.time_ns,
        LOG_ERROR,
        f"#{g.connection}{where} GAP: {g.lines_lost} lines / {g.bytes_lost} bytes not recorded ({g.reason})",
    )


_TERMINATORS = {t.label: t for t in Terminator}
_DIRECTIONS = {d.value: d for d in Direction}
_KINDS = {k.value: k for k in ConnectionEventKind}
_CLOSERS = {c.value: c for c in ClosedBy}


# The ranges the tables hold (connection is an int32 column, counts int64): a damaged or hostile file can hold
# 2**62 where a connection number belongs, and must not get past decoding.
_CONN_MAX = (1 << 31) - 1
_COUNT_MAX = (1 << 63) - 1


def _in_range(v: object, top: int) -> bool:
    return type(v) is int and 0 <= v <= top


def decode_line(data: bytes, time_ns: int) -> LineRecord:
    d: dict[str, Any] = _loads(data)
    conn, index, text, offset = d["connection"], d["index"], d["text"], d["offset"]
    # A damaged file can hold valid JSON of the wrong shape: refuse it here (ValueError: a damaged message)
    # rather than let a wrong type travel into the checker or the tables.
    if not (_in_range(conn, _CONN_MAX) and _in_range(index, _COUNT_MAX) and type(text) is str
            and _in_range(offset, _COUNT_MAX)):
        raise ValueError("line message with fields of the wrong type or out of range")
    return new_line_record(
        conn,
        _DIRECTIONS[d["direction"]],
        time_ns,
        new_line(
            index,
            text.encode("latin-1"),
            _TERMINATORS[d["terminator"]],
            d["oversize"] is True,
            d["complete"] is True,
            offset,
        ),
    )


def decode_event(data: bytes, time_ns: int) -> ConnectionEvent:
    d = _loads(data)
    closed_by = d.get("closed_by")
    reason = d.get("reason")
    if (not _in_range(d["connection"], _CONN_MAX) or type(d["client"]) is not str or type(d["upstream"]) is not str
            or not (reason is None or type(reason) is str)):
        raise ValueError("connection message with fields of the wrong type or out of range")
    return ConnectionEvent(
        d["connection"],
        time_ns,
        _KINDS[d["kind"]],
        d["client"],
        d["upstream"],
        _CLOSERS[closed_by] if closed_by else None,
        reason,
    )


def decode_gap(data: bytes, time_ns: int) -> GapRecord:
    d = _loads(data)
    direction = d.get("direction")
    if not (_in_range(d["connection"], _CONN_MAX) and _in_range(d["lines_lost"], _COUNT_MAX)
            and _in_range(d["bytes_lost"], _COUNT_MAX) and type(d["reason"]) is str):
        raise ValueError("gap message with fields of the wrong type or out of range")
    return GapRecord(
        d["connection"],
        _DIRECTIONS[direction] if direction else None,
        time_ns,
        d["lines_lost"],
        d["bytes_lost"],
        d["reason"],
    )


# -- the pipe packing: records as the proxy's process hands them to its children (the recorder, the live checker) --
# Compiled with the core: the senders pack every chunk the proxy reads, in the forwarding process.
# A line: tag 1 (client) or 2 (controller), connection, time_ns, index, offset, flags (terminator | oversize<<4 |
# complete<<5), length; then the bytes. A connection event (tag 3) or gap (tag 4): time_ns, length, then the
# capture's own JSON of it (codec). An attachment (tag 5): the lengths of name, media type and data, then them.
# A chunk (what the proxy sends): tag 6 (client) or 7 (controller), connection, time_ns, length, then the bytes.
_LINE = struct.Struct("<BIqQQBI")
_CHUNK = struct.Struct("<BIqI")
_OTHER = struct.Struct("<BqI")
_ATTACHMENT = struct.Struct("<BIII")
_TERMINATOR_CODES = list(Terminator)


class Attachment:
    """In the recorder's queue: a file to store in the capture (`add_attachment`), sent in order with the
    records."""

    __slots__ = ("data", "media_type", "name")

    def __init__(self, name: str, media_type: str, data: bytes) -> None:
        self.name = name
        self.media_type = media_type
        self.data = data


def pack(items: list[object]) -> bytes:
    """Records, chunks (and attachments) as one message for the child."""
    out: list[bytes] = []
    append = out.append
    line_pack = _LINE.pack
    client = Direction.CLIENT
    terms = _TERMINATOR_CODES
    chunk_pack = _CHUNK.pack
    for r in items:
        if type(r) is ChunkRecord:
            data = r.data  # type: ignore[attr-defined]
            append(chunk_pack(6 if r.direction is client else 7, r.connection, r.time_ns, len(data)))  # type: ignore[attr-defined]
            append(data)
        elif type(r) is LineRecord:
            ln = r.line  # type: ignore[attr-defined]
            data = ln.data
            append(line_pack(1 if r.direction is client else 2, r.connection, r.time_ns,  # type: ignore[attr-defined]
                             ln.index, ln.offset, terms.index(ln.terminator) | ln.oversize << 4 | ln.complete << 5,
                             len(data)))
            append(data)
        elif type(r) is Attachment:
            name, media = r.name.encode(), r.media_type.encode()  # type: ignore[attr-defined]
            append(_ATTACHMENT.pack(5, len(name), len(media), len(r.data)))  # type: ignore[attr-defined]
            append(name + media + r.data)  # type: ignore[attr-defined]
        else:
            blob = encode_event(r) if type(r) is ConnectionEvent else encode_gap(r)  # type: ignore[arg-type]
            append(_OTHER.pack(3 if type(r) is ConnectionEvent else 4, r.time_ns, len(blob)))  # type: ignore[attr-defined]
            append(blob)
    return b"".join(out)


def unpack(message: bytes) -> list[object]:
    out: list[object] = []
    pos, end = 0, len(message)
    line_size = _LINE.size
    chunk_size = _CHUNK.size
    while pos < end:
        tag = message[pos]
        if tag == 6 or tag == 7:
            _, conn, t, n = _CHUNK.unpack_from(message, pos)
            pos += chunk_size
            out.append(new_chunk(conn, Direction.CLIENT if tag == 6 else Direction.CONTROLLER, t,
                                 message[pos:pos + n]))
            pos += n
            continue
        if tag == 3 or tag == 4:
            _, t, n = _OTHER.unpack_from(message, pos)
            pos += _OTHER.size
            blob = message[pos:pos + n]
            out.append(decode_event(blob, t) if tag == 3 else decode_gap(blob, t))
            pos += n
            continue
        if tag == 5:
            _, a, b, n = _ATTACHMENT.unpack_from(message, pos)
            pos += _ATTACHMENT.size
            out.append(Attachment(message[pos:pos + a].decode(), message[pos + a:pos + a + b].decode(),
                                   message[pos + a + b:pos + a + b + n]))
            pos += a + b + n
            continue
        _, conn, t, index, offset, flags, n = _LINE.unpack_from(message, pos)
        pos += line_size
        line = new_line(index, message[pos:pos + n], _TERMINATOR_CODES[flags & 15], bool(flags & 16), bool(flags & 32),
                        offset)
        pos += n
        out.append(new_line_record(conn, Direction.CLIENT if tag == 1 else Direction.CONTROLLER, t, line))
    return out
