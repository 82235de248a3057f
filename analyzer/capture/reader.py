"""Reading captures back: records in capture order across a rotated set, surviving damaged files.

How this works: a small MCAP record walker of our own rather than `mcap.reader`, for two reasons. It is about
three times faster (no Record objects, no summary lookups; messages are sliced out of each decompressed chunk
with `struct.unpack_from`), and it decides for itself what to do at damage. Files are memory-mapped, so
reading streams.

What it promises (docs/reliability.md, "Offline tools"): every byte is either read and checked or counted as
unread, and nothing raises. A file that is not MCAP, or an MCAP written by another tool, is refused by
`read_metadata` (`CaptureError`). Chunk CRCs are verified (and the data-section CRC where the writer filled it
in); a chunk that fails its CRC, does not decompress or decompresses beyond the caps below is skipped and
counted. A file without summary (the recorder was killed) or cut off mid-record is read up to the last intact
record, and `ReadReport` says what was lost: the bytes unread and the time span of the lost tail. The checker
raises RP503 from it.

Records come in the order they were written, which is log-time order (one event loop stamps and submits them),
except that a gap record sits where the recorder could write it, after lines newer than its `time_ns`.
"""

from __future__ import annotations

import glob
import mmap
import struct
import zlib
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

import zstandard

from analyzer.capture import codec
from analyzer.capture.format import (
    METADATA_NAME,
    PROFILE,
    TOPIC_CONNECTIONS,
    TOPIC_GAPS,
    TOPIC_LINES,
    CaptureError,
    is_pcap_path,
)
from analyzer.protocol.records import Record

MAGIC = b"\x89MCAP0\r\n"
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_MESSAGE_INDEX = (
    0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07,
)
_OP_ATTACHMENT, _OP_METADATA, _OP_DATA_END = 0x09, 0x0C, 0x0F
# Records the MCAP spec allows in the data section; anything else there (a summary record, an unknown opcode)
# means the walker has lost the record framing: a flipped opcode or length.
_DATA_OPS = frozenset({_OP_HEADER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_MESSAGE_INDEX,
                       _OP_ATTACHMENT, _OP_METADATA, _OP_DATA_END})
_CHUNK_OPS = frozenset({_OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE})  # all a chunk may hold
_REC = struct.Struct("<BQ")
_MSG = struct.Struct("<HIQ")  # channel id, sequence, log time (publish time follows)
_CHUNK = struct.Struct("<QQQI")
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")
_I64_MAX = (1 << 63) - 1

# Decompression caps. The writer closes a chunk at 1 MiB (plus one message: a 64 KiB piece, at most ~400 KiB
# as JSON), and zstd compresses our JSON 5-20x; a chunk may declare at most MAX_CHUNK_BYTES, and a file may
# decompress to at most MAX_TOTAL_RATIO times its size plus MAX_CHUNK_BYTES. A 32 KB "zstd bomb" so costs at
# most ~40 MB and a fraction of a second, where it took 1.2 GB and 72 s before.
MAX_CHUNK_BYTES = 32 * 1024 * 1024
MAX_TOTAL_RATIO = 200
FLUSH_SECONDS = 0.5  # the writer's flush interval: what a killed recorder can lose (capture/writer.py)

_DECODERS: dict[str, Callable[[bytes, int], Record]] = {
    TOPIC_LINES: codec.decode_line,
    TOPIC_CONNECTIONS: codec.decode_event,
    TOPIC_GAPS: codec.decode_gap,
}


@dataclass(slots=True)
class ReadReport:
    """Filled in while `read_records` streams; look at it after the iterator is exhausted."""

    files: list[Path] = field(default_factory=list)
    incomplete: bool = False  # some file lacked its summary or was cut off / damaged
    problems: list[str] = field(default_factory=list)  # one line per damaged file
    records: int = 0
    damaged: bool = False  # more than the tail was lost: a CRC failure, a bad record, bytes unread mid-file
    bytes_unread: int = 0  # bytes of the files that could not be read (skipped chunks, a cut-off tail)
    last_time_ns: int | None = None  # the newest record read

    def nothing_read(self) -> str | None:
        """One line when the files were damaged and not one record could be read from them: there is nothing to
        give a verdict on (exit 2), as opposed to a clean capture that recorded no traffic."""
        if self.records == 0 and self.incomplete:
            return (self.problems[0] if self.problems else "capture damaged") + "; no record could be read"
        return None


def resolve_capture_paths(arg: str) -> list[Path]:
    """A capture file, a directory of .mcap files, or a glob -> the files of one session, in order. A .pcap or
    .pcapng file is imported on the fly (analyzer.capture.pcapimport)."""
    p = Path(arg)
    if p.is_file():

        if is_pcap_path(p):  # a passive capture: imported into a temporary MCAP capture, removed at exit
            from analyzer.capture.pcapimport import imported_on_the_fly

            return [imported_on_the_fly(p)]
        return [p]
    if p.is_dir():
        found = sorted(x for x in p.glob("*.mcap") if x.is_file())
        if not found:
            raise CaptureError(f"{arg}: directory holds no .mcap file")
        return found
    if glob.has_magic(arg):
        found = sorted(Path(x) for x in glob.glob(arg) if Path(x).is_file())
        if not found:
            raise CaptureError(f"{arg}: no capture file matches")
        return found
    raise CaptureError(f"{arg}: no such capture file, directory or glob")


def utc(ns: int) -> str:
    """A log time as the tools print it: UTC to the millisecond."""
    try:
        return datetime.fromtimestamp(ns / 1e9, UTC).strftime("%Y-%m-%d %H:%M:%S.%f")[:-3] + " UTC"
    except (ValueError, OverflowError, OSError):
        return f"{ns} ns"


def _string(buf: bytes | mmap.mmap, pos: int, end: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    if pos + n > end:
        raise ValueError("string runs past its record")
    return bytes(buf[pos : pos + n]).decode(), pos + n


def _parse_metadata(buf: bytes | mmap.mmap, pos: int, end: int) -> tuple[str, dict[str, str]]:
    name, pos = _string(buf, pos, end)
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    stop = pos + n
    if stop > end:
        raise ValueError("metadata map runs past its record")
    out: dict[str, str] = {}
    while pos < stop:
        k, pos = _string(buf, pos, stop)
        v, pos = _string(buf, pos, stop)
        out[k] = v
    return name, out


def _crc(buf: bytes | mmap.mmap, end: int) -> int:
    """CRC-32 of buf[:end] without copying a memory map (the views are released before the map closes)."""
    view = memoryview(buf)
    try:
        part = view[:end]
        try:
            return zlib.crc32(part)
        finally:
            part.release()
    finally:
        view.release()


class _Damage(Exception):
    """Raised inside the walker: the record framing is lost at `pos`; nothing after it can be trusted."""

    def __init__(self, pos: int, what: str) -> None:
        super().__init__(what)
        self.pos = pos
        self.what = what


class _File:
    """Walks one MCAP file; yields (topic, log_time, data) and notes damage."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.complete = False  # DataEnd/Footer seen
        self.problem: str | None = None
        self.damaged = False  # more than a cut-off tail
        self.unread = 0  # bytes not read
        self.size = 0
        self.metadata: dict[str, str] = {}
        self.has_metadata = False
        self.profile: str | None = None  # None: no header record could be read
        self.library = ""
        self.lost_span: tuple[int, int] | None = None  # message times of a chunk cut off at the end
        self.skipped: list[str] = []  # one entry per chunk skipped mid-file
        self.decompressed = 0
        self.unknown_channel = 0  # messages on a channel never declared

    def _open(self) -> mmap.mmap | bytes:
        with open(self.path, "rb") as f:
            try:
                return mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ)
            except ValueError:  # empty file
                return b""

    def messages(
        self, metadata_only: bool = False, wanted: frozenset[str] | None = None
    ) -> Iterator[tuple[str, int, bytes]]:
        """(topic, log_time, payload) of every message; with `wanted`, only of those topics (the others are
        skipped without copying their payload: the foxglove.Log twin of every line, for instance)."""
        buf = self._open()
        try:
            self.size = n = len(buf)
            if bytes(buf[:8]) != MAGIC:
                self.problem = "not an MCAP file" if n >= 8 else "empty or truncated file"
                self.unread = n
                return
            topics: dict[int, str] = {}
            try:
                yield from self._walk(buf, 8, n, topics, metadata_only, True, wanted)
            except _Damage as d:
                self.unread += n - d.pos
                self.problem = d.what if "unread" in d.what else f"{d.what} ({n - d.pos} bytes unread)"
                # A file that ends in the MCAP magic was finished: a record running past its end is damage
                # (a flipped length), not the tail a killed recorder leaves.
                finished = n >= 16 and bytes(buf[n - 8 :]) == MAGIC
                if finished or not d.what.startswith("cut off"):
                    self.damaged = True
                    self.lost_span = None
                return
            if metadata_only:
                return
            if self.skipped:
                self.damaged = True
                self.problem = "; ".join(self.skipped[:3]) + (f"; {len(self.skipped) - 3} more" if
                                                              len(self.skipped) > 3 else "")
            elif self.unknown_channel:
                self.damaged = True
                self.problem = f"{self.unknown_channel} message(s) on an undeclared channel or with an impossible time skipped"
            elif not self.complete:
                self.problem = "no summary (the recorder did not finish: killed or crashed)"
        finally:
            if isinstance(buf, mmap.mmap):
                buf.close()

    def _walk(
        self, buf: bytes | mmap.mmap, pos: int, n: int, topics: dict[int, str], metadata_only: bool, top: bool,
        wanted: frozenset[str] | None = None,
    ) -> Iterator[tuple[str, int, bytes]]:
        unpack_rec = _REC.unpack_from
        unpack_msg = _MSG.unpack_from
        where = "" if top else " inside a chunk"
        previous = _OP_HEADER if not top else 0
        while pos < n:
            if pos + 9 > n:
                raise _Damage(pos, f"cut off at byte {pos}{where} ({n - pos} bytes unread)")
            op, length = unpack_rec(buf, pos)
            body = pos + 9
            end = body + length
            if top and previous == 0 and op != _OP_HEADER:
                raise _Damage(pos, "damaged: no MCAP header record after the magic")
            if end > n:
                if top and op == _OP_CHUNK and body + 16 <= n:
                    start_ns, end_ns = struct.unpack_from("<QQ", buf, body)
                    if start_ns <= end_ns <= _I64_MAX:
                        self.lost_span = (start_ns, end_ns)
                raise _Damage(pos, f"cut off inside a record at byte {pos}{where} ({n - pos} bytes unread)")
            if op not in (_DATA_OPS if top else _CHUNK_OPS):
                raise _Damage(pos, f"damaged: unexpected record (opcode 0x{op:02x}) at byte {pos}{where}")
            if op == _OP_MESSAGE:
                if length < 22:
                    raise _Damage(pos, f"damaged: message record of {length} bytes at byte {pos}{where}")
                chan, _seq, log_time = unpack_msg(buf, body)
                topic = topics.get(chan)
                if topic is None or log_time > _I64_MAX:  # an undeclared channel, a time no table holds
                    self.unknown_channel += 1
                elif wanted is None or topic in wanted:
                    yield topic, log_time, bytes(buf[body + 22 : end])
            elif op == _OP_CHUNK and top:
                if metadata_only:
                    return
                data = self._chunk(buf, pos, body, end)
                if data is not None:
                    try:
                        yield from self._walk(data, 0, len(data), topics, metadata_only, False, wanted)
                    except _Damage as d:  # the chunk passed its CRC (or has none): skip the rest of it
                        self.skipped.append(f"chunk at byte {pos}: {d.what}")
                        self.unread += len(data) - d.pos
            elif op == _OP_CHANNEL:
                try:
                    (cid,) = _U16.unpack_from(buf, body)
                    topic, _ = _string(buf, body + 4, end)
                except (struct.error, ValueError):
                    raise _Damage(pos, f"damaged channel record at byte {pos}{where}") from None
                topics[cid] = topic
            elif op == _OP_METADATA:
                try:
                    name, meta = _parse_metadata(buf, body, end)
                except (struct.error, ValueError):
                    raise _Damage(pos, f"damaged metadata record at byte {pos}") from None
                if name == METADATA_NAME:
                    self.metadata = meta
                    self.has_metadata = True
            elif op == _OP_HEADER and top:
                if previous != 0:
                    raise _Damage(pos, f"damaged: a second header record at byte {pos}")
                try:
                    self.profile, p = _string(buf, body, end)
                    self.library, _ = _string(buf, p, end)
                except (struct.error, ValueError):
                    raise _Damage(pos, "damaged: unreadable MCAP header record") from None
            elif op == _OP_MESSAGE_INDEX and top:
                if previous not in (_OP_CHUNK, _OP_MESSAGE_INDEX) or length < 6:
                    raise _Damage(pos, f"damaged: stray message index record at byte {pos}")
                (rlen,) = _U32.unpack_from(buf, body + 2)
                if rlen + 6 != length or rlen % 16:
                    raise _Damage(pos, f"damaged: message index record at byte {pos}")
            elif op == _OP_DATA_END and top:
                if length >= 4:
                    (crc,) = _U32.unpack_from(buf, body)
                    if crc and _crc(buf, pos) != crc:
                        self.skipped.append("the data section fails its CRC")
                self.complete = True
                return
            elif op == _OP_FOOTER and top:
                self.complete = True
                return
            previous = op
            pos = end

    def _chunk(self, buf: bytes | mmap.mmap, pos: int, body: int, end: int) -> bytes | None:
        """The decompressed, CRC-checked records of one chunk; None (and the chunk counted as skipped) when it is
        damaged. The outer record length is intact here, so reading goes on after it."""
        try:
            _s, _e, usize, crc = _CHUNK.unpack_from(buf, body)
            comp, p = _string(buf, body + 28, end)
            (rlen,) = _U64.unpack_from(buf, p)
            if p + 8 + rlen != end:
                raise ValueError("its lengths disagree")
            if usize > MAX_CHUNK_BYTES:
                raise ValueError(f"it declares {usize:,} bytes uncompressed (limit {MAX_CHUNK_BYTES:,})")
            if self.decompressed + usize > MAX_CHUNK_BYTES + MAX_TOTAL_RATIO * self.size:
                raise ValueError(f"the file decompresses to over {MAX_TOTAL_RATIO}x its size")
            raw = buf[p + 8 : end]
            if comp == "zstd":
                reader = zstandard.ZstdDecompressor().stream_reader(raw, read_across_frames=True)
                data = reader.read(usize + 1)
                while len(data) <= usize:
                    more = reader.read(usize + 1 - len(data))
                    if not more:
                        break
                    data += more
            elif comp == "lz4":
                import lz4.frame

                data = lz4.frame.LZ4FrameDecompressor().decompress(bytes(raw), max_length=usize + 1)
            elif comp == "":
                data = bytes(raw)
            else:
                raise ValueError(f"unsupported compression {comp!r}")
            if len(data) != usize:
                raise ValueError(f"it decompresses to {len(data):,} bytes, not the {usize:,} it declares")
            if crc and zlib.crc32(data) != crc:
                raise ValueError("it fails its CRC")
        except Exception as e:  # struct, zstd, lz4 and decode errors alike: this chunk is damaged
            self.skipped.append(f"chunk at byte {pos} skipped ({end - pos} bytes): {e}")
            self.unread += end - pos
            return None
        self.decompressed += usize
        return data


def read_records(paths: Iterable[Path | str], report: ReadReport | None = None) -> Iterator[Record]:
    """Every line, connection event and gap of a capture (one file or a rotated set), in capture order."""
    decoders = _DECODERS
    wanted = frozenset(decoders)
    last: int | None = None
    for path in paths:
        f = _File(Path(path))
        if report is not None:
            report.files.append(f.path)
        before = last
        try:
            damaged = 0
            for topic, log_time, data in f.messages(wanted=wanted):
                decode = decoders.get(topic)
                if decode is not None:
                    try:
                        record = decode(data, log_time)
                    except (ValueError, KeyError, TypeError, UnicodeError, AttributeError, OverflowError):
                        damaged += 1  # one bad message: skip it, keep what follows
                        continue
                    last = log_time
                    yield record
                    if report is not None:
                        report.records += 1
            if damaged:
                f.damaged = True
                f.problem = f"{damaged} damaged message(s) skipped" + (f"; {f.problem}" if f.problem else "")
        except OSError as e:
            f.problem = f"cannot read: {e.strerror or e}"
            f.damaged = True
        if f.problem and report is not None:
            report.incomplete = True
            report.damaged = report.damaged or f.damaged
            report.bytes_unread += f.unread
            report.problems.append(f"{f.path}: {f.problem}{_lost_tail(f, last if last != before else None)}")
    if report is not None:
        report.last_time_ns = last


def _lost_tail(f: _File, last: int | None) -> str:
    """What a file that ends early lost, in time: the span of a chunk cut off at the end, or the stretch after
    the last record that a killed recorder had not written yet."""
    if f.complete or f.profile is None:
        return ""
    if f.damaged:
        return f"; nothing after {utc(last)} could be read" if last is not None else ""
    if f.lost_span is not None:
        a, b = f.lost_span
        return f"; lost tail: the lines from {utc(a)} to {utc(b)} (a chunk cut off)"
    if last is None:
        return "; no record was written before the file ends"
    return (f"; lost tail: anything after {utc(last)} (the last record in the file); a killed recorder loses "
            f"at most its last {FLUSH_SECONDS:g} s")


def read_metadata(paths: Iterable[Path | str]) -> list[dict[str, str]]:
    """The `rapidplan-analyzer` metadata record of each file (an empty dict where there is none).

    Raises CaptureError (one line naming the file) for a file that is not a capture: not MCAP, empty, MCAP
    magic followed by garbage, or an MCAP written by another tool; and for files of more than one recording
    session given as one capture (a directory holding two sessions, say)."""
    out = []
    sessions: dict[str, list[str]] = {}
    for path in paths:
        f = _File(Path(path))
        try:
            for _ in f.messages(metadata_only=True):
                pass
        except OSError as e:
            raise CaptureError(f"{path}: cannot read: {e.strerror or e}") from None
        if f.problem and f.problem.startswith(("not an MCAP", "empty")):
            raise CaptureError(f"{path}: not a capture: {f.problem}")
        if f.profile is None:
            raise CaptureError(f"{path}: not a capture: {f.problem or 'no MCAP header record'}")
        if f.profile != PROFILE and not f.has_metadata:
            raise CaptureError(f"{path}: not a rapidplan-analyzer capture: an MCAP file with profile "
                               f"{f.profile!r} written by {f.library or 'an unnamed library'!r}")
        start = f.metadata.get("session_start")
        if start:
            sessions.setdefault(start, []).append(Path(path).name)
        out.append(f.metadata)
    if len(sessions) > 1:
        parts = "; ".join(f"started {s}: {', '.join(names[:3])}{' …' if len(names) > 3 else ''}"
                          for s, names in sorted(sessions.items()))
        raise CaptureError(f"these files hold {len(sessions)} recording sessions, not one ({parts}); "
                           "give one session's files (a file, or a glob such as DIR/NAME-*.mcap)")
    return out
