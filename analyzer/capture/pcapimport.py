"""Importing a pcap/pcapng: TCP segments -> reassembled streams -> the same records the proxy records -> MCAP.

How this works: `import_pcap()` scans the file once for the figures the metadata states up front (packets,
truncation, drops), then streams it: `pcap.segments()` -> `tcp.Reassembler` -> one `LineFramer` per direction
-> `LineRecord`/`ConnectionEvent`/`GapRecord` -> the proxy's `CaptureWriter`, so every later command reads an
imported capture exactly as a recorded one. The importer waits on the writer's backlog instead of letting its
bounded queue drop records (the proxy must never wait; a file can).

Connection events follow what the proxy records: `open` at the first packet (SYN, or the first data of a
connection already open when the capture started, with `reason` MIDSTREAM), `error` (`reset`) at an RST,
`close` when both directions ended, with `closed_by` the side that ended first. A connection still open when
the capture ends gets no `close`, as a proxy capture cut short gets none.

At a hole in a direction's bytes a `GapRecord` with the exact byte count is written, and framing goes on: the
next line of that direction holds what was seen of the line the hole cut (before and after it), and the
checker takes it as a fragment, not as a request or reply.
"""

from __future__ import annotations

import atexit
import ipaddress
import shutil
import tempfile
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

from analyzer.capture import pcap, tcp
from analyzer.capture.format import CaptureError
from analyzer.capture.writer import Recording
from analyzer.protocol.framer import LineFramer
from analyzer.protocol.records import (
    MIDSTREAM,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)

_PROCESS_BYTES = 16 * 1024 * 1024
WELL_KNOWN_PORT = 9999  # the RapidPlan controller's API port
_BACKLOG_RECORDS = 20_000
_BACKLOG_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True, slots=True)
class ControllerSide:
    """How to tell the controller's end of a connection: `--port`, `--controller HOST:PORT`, or neither."""

    port: int | None = None
    host: str | None = None  # with port: --controller

    @classmethod
    def parse(cls, port: int | None, controller: str | None) -> ControllerSide:
        if port is not None and controller is not None:
            raise ValueError("give --port or --controller, not both")
        if port is not None:
            if not 0 < port < 65536:
                raise ValueError(f"--port {port}: not a TCP port")
            return cls(port)
        if controller is None:
            return cls()
        host, sep, p = controller.rpartition(":")
        host = host.strip("[]")
        try:
            ipaddress.ip_address(host)
            n = int(p)
        except ValueError:
            raise ValueError(f"--controller {controller!r}: expected IP:PORT (e.g. 10.0.0.9:9999 or [::1]:9999)"
                             ) from None
        if not sep or not 0 < n < 65536:
            raise ValueError(f"--controller {controller!r}: expected IP:PORT")
        return cls(n, str(ipaddress.ip_address(host)))

    def describe(self) -> str:
        if self.host is not None:
            return f"controller {_hostport((self.host, self.port or 0))}"
        if self.port is not None:
            return f"port {self.port}"
        return "the side that accepted the SYN; for connections open before the capture: port 9999, else the lower port"

    def wants(self) -> Callable[[pcap.Segment], bool] | None:
        port = self.port
        if port is None:
            return None
        if self.host is None:
            return lambda s: s.sport == port or s.dport == port
        packed = ipaddress.ip_address(self.host).packed
        return lambda s: (s.sport == port and s.src == packed) or (s.dport == port and s.dst == packed)

    def controller_of(self, ev: tcp.Opened) -> tuple[int, str]:
        """(side of the controller, why) for a new flow."""
        for side, (host, port) in ((0, ev.a), (1, ev.b)):
            if self.port is not None and port == self.port and (self.host is None or host == self.host):
                other = ev.b if side == 0 else ev.a
                if self.host is not None or other[1] != self.port:
                    return side, self.describe()
        if ev.initiator is not None:
            return 1 - ev.initiator, "accepted the SYN"
        pa, pb = ev.a[1], ev.b[1]
        if (pa == WELL_KNOWN_PORT) != (pb == WELL_KNOWN_PORT):
            return (0 if pa == WELL_KNOWN_PORT else 1), f"already open when the capture started; port {WELL_KNOWN_PORT}"
        return (0 if pa < pb else 1), "already open when the capture started; the lower port"


def _hostport(ep: tuple[str, int]) -> str:
    host, port = ep
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


@dataclass(slots=True)
class _Conn:
    number: int
    client: str
    upstream: str
    dirs: tuple[Direction, Direction]  # the Direction of side 0's bytes, of side 1's bytes
    framers: list[LineFramer]
    closed_by: ClosedBy | None = None
    reason: str | None = None
    overlaps: int = 0
    lines: list[int] = field(default_factory=lambda: [0, 0])  # lines (and pieces) of side 0, side 1


@dataclass(slots=True)
class ImportResult:
    out: Path
    info: pcap.PcapInfo
    connections: int = 0
    lines: dict[Direction, int] = field(default_factory=lambda: {d: 0 for d in Direction})
    gaps: int = 0
    bytes_lost: int = 0
    overlaps: int = 0  # differing overlapping copies (the first copy was kept)
    overlap_bytes: int = 0
    unterminated_bytes: int = 0  # bytes of lines still in progress when the capture ended (not written)
    notes: list[str] = field(default_factory=list)


def import_pcap(
    path: Path | str,
    out: Path | str,
    side: ControllerSide | None = None,
    extra_metadata: Mapping[str, str] | None = None,
    max_buffer: int = tcp.MAX_BUFFER,
    on_note: Callable[[str], None] | None = None,
    writer_process: bool | None = None,
) -> ImportResult:
    """Import `path` into the MCAP capture `out`. Raises CaptureError (one line naming the file) on bad input.
    `writer_process`: write the MCAP from a process of its own (default: when the pcap is big)."""
    path = Path(path)
    side = side or ControllerSide()
    info = pcap.scan(path)
    meta = {**info.metadata(), "pcap_controller": side.describe()}
    meta["listen"] = "(pcap)"
    meta["upstream"] = _hostport((side.host, side.port)) if side.host and side.port else "(pcap)"
    # A passive capture sees each client's own address, as the controller did: no proxy in between (RP218)
    meta["client_source"] = "per-client"
    meta.update(extra_metadata or {})
    result = ImportResult(Path(out), info)

    def note(text: str) -> None:
        result.notes.append(text)
        if on_note is not None:
            on_note(text)

    from analyzer.capture.writerprocess import open_recording

    # A big pcap's MCAP is written by a process of its own: decoding and writing then share two cores. A small one
    # (`check x.pcap` imports on the fly) is not worth a process start.
    errors: list[str] = []
    if writer_process is None:
        writer_process = path.stat().st_size > _PROCESS_BYTES
    writer = open_recording(out, meta, process=writer_process, on_error=errors.append)
    imp = _Importer(writer, side, result, note)
    r = tcp.Reassembler(max_buffer=max_buffer)
    try:
        for seg in pcap.segments(path, info, side.wants()):
            evs = r.feed(seg)
            if evs:
                imp.handle(evs)
        imp.handle(r.end())
        imp.finish()
    finally:
        writer.close()
    if errors:
        raise CaptureError(errors[0])
    if info.unsupported_link:
        note(f"{info.unsupported_link} packets of an unsupported link type ({', '.join(info.link_types)}) skipped")
    if info.fragments:
        note(f"{info.fragments} IP fragments skipped (not reassembled): their bytes are gaps")
    return result


class _Importer:
    def __init__(self, writer: Recording, side: ControllerSide, result: ImportResult,
                 note: Callable[[str], None]) -> None:
        self.writer = writer
        self.side = side
        self.result = result
        self.note = note
        self.conns: dict[int, _Conn] = {}
        self._since_check = 0

    def submit(self, record: Record) -> None:
        w = self.writer
        w.submit(record)
        self._since_check += 1
        if self._since_check >= 512:
            self._since_check = 0
            n, b = w.backlog()
            while (n > _BACKLOG_RECORDS or b > _BACKLOG_BYTES) and w.error is None:
                time.sleep(0.002)
                n, b = w.backlog()

    def handle(self, events: list[tcp.Event]) -> None:
        conns = self.conns
        for ev in events:
            t = type(ev)
            if t is tcp.Data:
                assert isinstance(ev, tcp.Data)
                c = conns[ev.flow]
                self._lines(c, ev.side, ev.time_ns, c.framers[ev.side].feed(ev.data))
            elif t is tcp.Opened:
                assert isinstance(ev, tcp.Opened)
                self._open(ev)
            elif t is tcp.Gap:
                assert isinstance(ev, tcp.Gap)
                self._gap(conns[ev.flow], ev)
            elif t is tcp.Fin:
                assert isinstance(ev, tcp.Fin)
                c = conns[ev.flow]
                self._flush(c, ev.side, ev.time_ns)
                if c.closed_by is None:
                    c.closed_by, c.reason = self._role(c, ev.side), "eof"
            elif t is tcp.Reset:
                assert isinstance(ev, tcp.Reset)
                c = conns[ev.flow]
                self._flush(c, ev.side, ev.time_ns)
                self._flush(c, 1 - ev.side, ev.time_ns)
                role = self._role(c, ev.side)
                if c.closed_by is None:
                    c.closed_by, c.reason = role, "reset"
                self.submit(ConnectionEvent(c.number, ev.time_ns, ConnectionEventKind.ERROR, c.client, c.upstream,
                                            role, "reset"))
            elif t is tcp.Closed:
                assert isinstance(ev, tcp.Closed)
                c = conns.pop(ev.flow)
                self._flush(c, 0, ev.time_ns)
                self._flush(c, 1, ev.time_ns)
                self._count(c)
                self.submit(ConnectionEvent(c.number, ev.time_ns, ConnectionEventKind.CLOSE, c.client, c.upstream,
                                            c.closed_by, c.reason or "eof"))
            elif t is tcp.Overlap:
                assert isinstance(ev, tcp.Overlap)
                c = conns[ev.flow]
                c.overlaps += 1
                self.result.overlaps += 1
                self.result.overlap_bytes += ev.nbytes
                if c.overlaps == 1:
                    self.note(f"connection {c.number} {c.dirs[ev.side].value}: a retransmitted copy differs from"
                              f" the first copy in {ev.nbytes} bytes (the first copy is kept)")

    def finish(self) -> None:
        """The capture ended: lines still in progress are not lines yet (no terminator seen); count them."""
        for c in self.conns.values():
            self._count(c)
            for s in (0, 1):
                self.result.unterminated_bytes += c.framers[s].buffered
        if self.result.unterminated_bytes:
            self.note(f"{self.result.unterminated_bytes} bytes of lines still in progress when the capture ended"
                      " were not imported")
        self.conns.clear()

    def _count(self, c: _Conn) -> None:
        for side in (0, 1):
            self.result.lines[c.dirs[side]] += c.lines[side]

    @staticmethod
    def _role(c: _Conn, side: int) -> ClosedBy:
        return ClosedBy.CLIENT if c.dirs[side] is Direction.CLIENT else ClosedBy.CONTROLLER

    def _open(self, ev: tcp.Opened) -> None:
        ctl, why = self.side.controller_of(ev)
        controller, client = (ev.a, ev.b) if ctl == 0 else (ev.b, ev.a)
        dirs = (Direction.CONTROLLER, Direction.CLIENT) if ctl == 0 else (Direction.CLIENT, Direction.CONTROLLER)
        c = _Conn(ev.flow, _hostport(client), _hostport(controller), dirs, [LineFramer(), LineFramer()])
        self.conns[ev.flow] = c
        self.result.connections += 1
        midstream = ev.initiator is None
        if midstream:
            self.note(f"connection {c.number}: {c.client} -> {c.upstream}: controller side {c.upstream} ({why})")
        self.submit(ConnectionEvent(c.number, ev.time_ns, ConnectionEventKind.OPEN, c.client, c.upstream, None,
                                    MIDSTREAM if midstream else None))

    def _lines(self, c: _Conn, side: int, t: int, lines: list) -> None:  # type: ignore[type-arg]
        if not lines:
            return
        d = c.dirs[side]
        number = c.number
        submit = self.submit
        for line in lines:
            submit(LineRecord(number, d, t, line))
        c.lines[side] += len(lines)

    def _flush(self, c: _Conn, side: int, t: int) -> None:
        self._lines(c, side, t, c.framers[side].close())

    def _gap(self, c: _Conn, ev: tcp.Gap) -> None:
        # Framing goes on across the hole: the line in progress (if any) ends after it, holding the bytes seen
        # before and after the hole; the gap record comes first, so the checker takes that line as a fragment.
        self.submit(GapRecord(c.number, c.dirs[ev.side], ev.time_ns, 0, ev.nbytes, f"pcap: {ev.reason}"))
        self.result.gaps += 1
        self.result.bytes_lost += ev.nbytes


# -- pcaps given to check/report/info: imported into a temporary capture, removed at exit ----------------------

_TEMP: dict[tuple[str, int, int], Path] = {}
_TEMP_DIR: list[Path] = []


def imported_on_the_fly(path: Path) -> Path:
    """An MCAP capture of the pcap `path` in a temporary directory (one per process, removed at exit)."""
    st = path.stat()
    key = (str(path.resolve()), st.st_size, st.st_mtime_ns)
    got = _TEMP.get(key)
    if got is not None and got.exists():
        return got
    if not _TEMP_DIR:
        d = Path(tempfile.mkdtemp(prefix="rapidplan-pcap-"))
        _TEMP_DIR.append(d)
        atexit.register(shutil.rmtree, d, True)
    out = _TEMP_DIR[0] / f"{len(_TEMP) + 1}-{path.stem}.mcap"
    import_pcap(path, out)
    _TEMP[key] = out
    return out
