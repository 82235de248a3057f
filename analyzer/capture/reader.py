"""Reading captures back: records in capture order across a rotated set, surviving damaged files.

How this works: a small MCAP record walker of our own rather than `mcap.reader`, for two reasons. It is about
three times faster (no Record objects, no summary lookups; messages are sliced out of each decompressed chunk
with `struct.unpack_from`), and it decides for itself what to do at damage: a file without summary (the
recorder was killed) or cut off mid-chunk is read up to the last intact record, and `ReadReport.incomplete`
says so (the checker raises RP503 from it). Files are memory-mapped, so reading streams.

Records come in the order they were written, which is log-time order (one event loop stamps and submits them),
except that a gap record sits where the recorder could write it, after lines newer than its `time_ns`.
"""

from __future__ import annotations

import glob
import mmap
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import zstandard

from analyzer.capture import codec
from analyzer.capture.format import METADATA_NAME, TOPIC_CONNECTIONS, TOPIC_GAPS, TOPIC_LINES
from analyzer.capture.records import Record
from analyzer.capture.writer import CaptureError

MAGIC = b"\x89MCAP0\r\n"
_OP_HEADER, _OP_FOOTER, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK, _OP_METADATA, _OP_DATA_END = (
    0x01, 0x02, 0x04, 0x05, 0x06, 0x0C, 0x0F,
)
_REC = struct.Struct("<BQ")
_MSG = struct.Struct("<HIQ")  # channel id, sequence, log time (publish time follows)
_CHUNK = struct.Struct("<QQQI")
_U16 = struct.Struct("<H")
_U32 = struct.Struct("<I")
_U64 = struct.Struct("<Q")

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


def resolve_capture_paths(arg: str) -> list[Path]:
    """A capture file, a directory of .mcap files, or a glob -> the files of one session, in order."""
    p = Path(arg)
    if p.is_file():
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


def _string(buf: bytes | mmap.mmap, pos: int) -> tuple[str, int]:
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    return bytes(buf[pos : pos + n]).decode(), pos + n


def _parse_metadata(buf: bytes | mmap.mmap, pos: int, end: int) -> tuple[str, dict[str, str]]:
    name, pos = _string(buf, pos)
    (n,) = _U32.unpack_from(buf, pos)
    pos += 4
    stop = pos + n
    out: dict[str, str] = {}
    while pos < stop:
        k, pos = _string(buf, pos)
        v, pos = _string(buf, pos)
        out[k] = v
    return name, out


class _File:
    """Walks one MCAP file; yields (topic, log_time, data) and notes damage."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.complete = False  # DataEnd/Footer seen
        self.problem: str | None = None
        self.metadata: dict[str, str] = {}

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
            if bytes(buf[:8]) != MAGIC:
                self.problem = "not an MCAP file" if len(buf) >= 8 else "empty or truncated file"
                return
            topics: dict[int, str] = {}
            yield from self._walk(buf, 8, len(buf), topics, metadata_only, True, wanted)
            if not self.complete and self.problem is None:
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
        while pos < n:
            if pos + 9 > n:
                self.problem = f"cut off at byte {pos}"
                return
            op, length = unpack_rec(buf, pos)
            body = pos + 9
            end = body + length
            if end > n:
                self.problem = f"cut off inside a record at byte {pos}"
                return
            if op == _OP_MESSAGE:
                chan, _seq, log_time = unpack_msg(buf, body)
                topic = topics.get(chan)
                if topic is not None and (wanted is None or topic in wanted):
                    yield topic, log_time, bytes(buf[body + 22 : end])
            elif op == _OP_CHUNK and top:
                if metadata_only:
                    return
                try:
                    _s, _e, usize, _crc = _CHUNK.unpack_from(buf, body)
                    comp, p = _string(buf, body + 28)
                    (rlen,) = _U64.unpack_from(buf, p)
                    raw = buf[p + 8 : p + 8 + rlen]
                    if comp == "zstd":
                        data = zstandard.ZstdDecompressor().decompress(raw, max_output_size=usize)
                    elif comp == "lz4":
                        import lz4.frame

                        data = lz4.frame.decompress(raw)
                    elif comp == "":
                        data = bytes(raw)
                    else:
                        self.problem = f"unsupported chunk compression {comp!r}"
                        return
                except Exception as e:
                    self.problem = f"damaged chunk at byte {pos}: {e}"
                    return
                yield from self._walk(data, 0, len(data), topics, metadata_only, False, wanted)
                if self.problem:
                    return
            elif op == _OP_CHANNEL:
                try:
                    (cid,) = _U16.unpack_from(buf, body)
                    topic, _ = _string(buf, body + 4)
                except (struct.error, UnicodeDecodeError):
                    self.problem = f"damaged channel record at byte {pos}"
                    return
                topics[cid] = topic
            elif op == _OP_METADATA:
                try:
                    name, meta = _parse_metadata(buf, body, end)
                except (struct.error, UnicodeDecodeError):
                    self.problem = f"damaged metadata record at byte {pos}"
                    return
                if name == METADATA_NAME:
                    self.metadata = meta
            elif op in (_OP_DATA_END, _OP_FOOTER) and top:
                self.complete = True
                return
            pos = end


def read_records(paths: Iterable[Path | str], report: ReadReport | None = None) -> Iterator[Record]:
    """Every line, connection event and gap of a capture (one file or a rotated set), in capture order."""
    decoders = _DECODERS
    wanted = frozenset(decoders)
    for path in paths:
        f = _File(Path(path))
        if report is not None:
            report.files.append(f.path)
        try:
            damaged = 0
            for topic, log_time, data in f.messages(wanted=wanted):
                decode = decoders.get(topic)
                if decode is not None:
                    try:
                        record = decode(data, log_time)
                    except (ValueError, KeyError, TypeError, UnicodeError, AttributeError):
                        damaged += 1  # one bad message: skip it, keep what follows
                        continue
                    yield record
                    if report is not None:
                        report.records += 1
            if damaged and not f.problem:
                f.problem = f"{damaged} damaged message(s) skipped"
        except OSError as e:
            f.problem = f"cannot read: {e.strerror or e}"
        if f.problem and report is not None:
            report.incomplete = True
            report.problems.append(f"{f.path}: {f.problem}")


def read_metadata(paths: Iterable[Path | str]) -> list[dict[str, str]]:
    """The `rapidplan-analyzer` metadata record of each file (an empty dict where there is none)."""
    out = []
    for path in paths:
        f = _File(Path(path))
        try:
            for _ in f.messages(metadata_only=True):
                pass
        except OSError as e:
            raise CaptureError(f"{path}: cannot read: {e.strerror or e}") from None
        if f.problem and f.problem.startswith(("not an MCAP", "empty")):
            raise CaptureError(f"{path}: {f.problem}")
        out.append(f.metadata)
    return out
