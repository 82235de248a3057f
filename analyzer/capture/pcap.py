"""Reading pcap and pcapng files: packets in, TCP segments out (no reassembly: see analyzer.capture.tcp).

How this works: dpkt parses the file-level structures (the pcap file header, pcapng section, interface and
interface-statistics blocks with their options), and its constants name the link types. The per-packet path
(record headers, link, IP and TCP headers) unpacks the fixed fields with `struct` here instead of building
dpkt objects: dpkt's object decoding costs about ten times as much per packet, more than Wireshark's whole
`follow`, and a site's pcap can hold tens of millions of packets.

`scan()` walks the container without decoding (headers only) and gives the figures the capture metadata
states up front (packets, truncated packets, drops a pcapng recorded, link types, snap length);
`segments()` streams the TCP segments. Both read sequentially with a bounded buffer, whatever the file size.
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO, NamedTuple

import dpkt
from dpkt import pcap as dpcap
from dpkt import pcapng as dpcapng

from analyzer.capture.format import CaptureError

LINKTYPE_IPV4 = 228
LINKTYPE_IPV6 = 229
# The link types decoded, by their tcpdump names.
LINK_NAMES = {
    dpcap.DLT_NULL: "NULL",
    dpcap.DLT_EN10MB: "EN10MB",
    dpcap.DLT_RAW: "RAW",
    12: "RAW",  # DLT_RAW as some BSDs number it
    14: "RAW",
    dpcap.DLT_LOOP: "LOOP",
    dpcap.DLT_LINUX_SLL: "LINUX_SLL",
    dpcap.DLT_LINUX_SLL2: "LINUX_SLL2",
    LINKTYPE_IPV4: "IPV4",
    LINKTYPE_IPV6: "IPV6",
}

_PCAP_MAGICS = {
    dpcap.TCPDUMP_MAGIC: (">", 1000),
    dpcap.TCPDUMP_MAGIC_NANO: (">", 1),
    dpcap.PMUDPCT_MAGIC: ("<", 1000),
    dpcap.PMUDPCT_MAGIC_NANO: ("<", 1),
}
_PCAPNG_SHB = dpcapng.PCAPNG_BT_SHB
_BT_IDB, _BT_PB, _BT_SPB, _BT_ISB, _BT_EPB = 1, 2, 3, 5, 6
_OPT_ISB_IFDROP = 4
_OPT_ISB_OSDROP = 7
_READ_BUFFER = 1 << 20
_TCP = 6
_ETH_IPV4, _ETH_IPV6 = 0x0800, 0x86DD
_VLAN_TYPES = frozenset({0x8100, 0x88A8, 0x9100})
_IPV6_EXTENSIONS = frozenset({0, 43, 60})  # hop-by-hop, routing, destination options (fragments: skipped)


class _ISB(dpcapng._PcapngBlock):
    """pcapng Interface Statistics Block (dpkt has none): interface id, timestamp, options."""

    __hdr__ = (
        ("type", "I", _BT_ISB),
        ("len", "I", 24),
        ("iface_id", "I", 0),
        ("ts_high", "I", 0),
        ("ts_low", "I", 0),
        ("_len", "I", 24),
    )


class _ISBLE(_ISB):
    __byte_order__ = "<"


class Segment(NamedTuple):
    """One captured TCP segment. `src`/`dst` are the raw 4- or 16-byte addresses; `wire_len` is the payload
    length the IP header states, `payload` what the capture kept (shorter when the packet was truncated)."""

    time_ns: int
    src: bytes
    sport: int
    dst: bytes
    dport: int
    seq: int
    ack: int
    flags: int
    payload: bytes
    wire_len: int


@dataclass(slots=True)
class Interface:
    link_type: int
    snaplen: int
    ts_unit_ns: float  # nanoseconds per timestamp unit
    ts_offset_ns: int = 0


@dataclass(slots=True)
class PcapInfo:
    """What the file says about itself and its packets (filled by `scan()`; `segments()` adds decode counts)."""

    path: Path
    container: str = "pcap"  # pcap | pcapng
    link_types: list[str] = field(default_factory=list)  # names, in order of first use
    snaplen: int = 0  # the largest snap length of any interface
    packets: int = 0
    truncated: int = 0  # packets the capture cut short (captured length < length on the wire)
    dropped: int | None = None  # packets the capture reported dropping (pcapng statistics), None: not stated
    interfaces: int = 0
    first_ns: int | None = None
    last_ns: int | None = None
    bytes: int = 0
    # from decoding (segments())
    tcp: int = 0  # TCP segments decoded
    not_tcp: int = 0  # other packets (ARP, UDP, ICMP, ...)
    unsupported_link: int = 0  # packets of a link type this reader does not decode
    undecodable: int = 0  # packets whose headers were cut or malformed
    fragments: int = 0  # IP fragments (not reassembled; their bytes are reported as gaps)

    def metadata(self) -> dict[str, str]:
        """The capture-metadata keys of a pcap source (docs/capture-format.md)."""
        meta = {
            "source": "pcap",
            "pcap_file": self.path.name,
            "pcap_format": self.container,
            "pcap_link_type": ",".join(self.link_types) or "none",
            "pcap_snaplen": str(self.snaplen),
            "pcap_packets": str(self.packets),
            "pcap_truncated": str(self.truncated),
            "pcap_dropped": "unknown" if self.dropped is None else str(self.dropped),
        }
        if self.first_ns is not None:
            meta["pcap_first_ns"] = str(self.first_ns)
        return meta


class _Walker:
    """Walks the records of a pcap or pcapng file: (interface, time_ns, captured length, wire length, data)."""

    def __init__(self, f: BinaryIO, info: PcapInfo) -> None:
        self.f = f
        self.info = info
        self.ifaces: list[Interface] = []
        head = f.read(4)
        if len(head) < 4:
            raise CaptureError(f"{info.path}: empty or truncated file, not a pcap")
        (magic_be,) = struct.unpack(">I", head)
        if magic_be == _PCAPNG_SHB:
            info.container = "pcapng"
            self.pcapng = True
        elif magic_be in _PCAP_MAGICS:
            self.pcapng = False
            rest = f.read(20)
            if len(rest) < 20:
                raise CaptureError(f"{info.path}: pcap file header cut off")
            order, unit = _PCAP_MAGICS[magic_be]
            hdr = (dpcap.LEFileHdr if order == "<" else dpcap.FileHdr)(head + rest)
            self.ifaces.append(Interface(hdr.linktype, hdr.snaplen, float(unit)))
            self._note_iface(self.ifaces[0])
            self.order = order
            self._rec = struct.Struct(order + "IIII")
        else:
            raise CaptureError(f"{info.path}: not a pcap or pcapng file (magic 0x{magic_be:08x})")
        self._head = head

    def _note_iface(self, iface: Interface) -> None:
        info = self.info
        info.interfaces += 1
        name = LINK_NAMES.get(iface.link_type, f"DLT_{iface.link_type}")
        if name not in info.link_types:
            info.link_types.append(name)
        info.snaplen = max(info.snaplen, iface.snaplen)

    def records(self, want_data: bool) -> Iterator[tuple[Interface, int, int, int, bytes]]:
        if self.pcapng:
            yield from self._pcapng(want_data)
        else:
            yield from self._pcap(want_data)

    def _cut(self, what: str) -> CaptureError:
        return CaptureError(f"{self.info.path}: {what} cut off at byte {self.f.tell()} (file truncated?)")

    def _pcap(self, want_data: bool) -> Iterator[tuple[Interface, int, int, int, bytes]]:
        read = self.f.read
        seek = self.f.seek
        unpack = self._rec.unpack
        iface = self.ifaces[0]
        unit = int(iface.ts_unit_ns)
        info = self.info
        while True:
            h = read(16)
            if len(h) < 16:
                return  # end of file (or a header cut off: the tcpdump that wrote it was killed)
            sec, frac, caplen, wirelen = unpack(h)
            if caplen > 0x4000000:
                raise CaptureError(f"{info.path}: damaged packet record at byte {self.f.tell() - 16}")
            if want_data:
                data = read(caplen)
                if len(data) < caplen:
                    return  # the file ends inside a packet: the tcpdump that wrote it was killed
            else:
                seek(caplen, 1)
                data = b""
            yield iface, sec * 1_000_000_000 + frac * unit, caplen, wirelen, data

    def _pcapng(self, want_data: bool) -> Iterator[tuple[Interface, int, int, int, bytes]]:
        f = self.f
        read = f.read
        info = self.info
        head: bytes = self._head
        order = "<"
        epb = struct.Struct("<IIIII")
        u32 = struct.Struct("<I")
        last_ns = 0
        while True:
            if not head:
                head = read(4)
            if len(head) < 4:
                return
            rest = read(4)
            if len(rest) < 4:
                return
            if head == b"\x0a\x0d\x0d\x0a":  # a section header: byte order and the interface list restart
                bom = read(4)
                order = "<" if bom == b"\x4d\x3c\x2b\x1a" else ">"
                if order == ">" and bom != b"\x1a\x2b\x3c\x4d":
                    raise CaptureError(f"{info.path}: damaged pcapng section header")
                epb = struct.Struct(order + "IIIII")
                u32 = struct.Struct(order + "I")
                (blen,) = u32.unpack(rest)
                body = read(blen - 12) if blen >= 28 else b""
                if len(body) < blen - 12:
                    return
                self.ifaces = []
                head = b""
                continue
            (btype,) = u32.unpack(head)
            (blen,) = u32.unpack(rest)
            head = b""
            if blen < 12 or blen > 0x4000000 or blen % 4:
                raise CaptureError(f"{info.path}: damaged pcapng block at byte {f.tell() - 8}")
            if btype == _BT_EPB:
                fixed = read(20)
                if len(fixed) < 20:
                    return
                iface_id, ts_hi, ts_lo, caplen, wirelen = epb.unpack(fixed)
                remaining = blen - 28  # data, padding, options, the trailing length
                if want_data:
                    block = read(remaining)
                    if len(block) < remaining or caplen > remaining:
                        return
                    data = block[:caplen]
                else:
                    f.seek(remaining, 1)
                    data = b""
                if iface_id >= len(self.ifaces):
                    raise CaptureError(f"{info.path}: packet of undeclared interface {iface_id}")
                iface = self.ifaces[iface_id]
                t = int(((ts_hi << 32) | ts_lo) * iface.ts_unit_ns) + iface.ts_offset_ns
                last_ns = t
                yield iface, t, caplen, wirelen, data
                continue
            body = read(blen - 8)
            if len(body) < blen - 8:
                return
            block = head_bytes(btype, blen, order) + body
            if btype == _BT_IDB:
                idb = (dpcapng.InterfaceDescriptionBlockLE if order == "<" else dpcapng.InterfaceDescriptionBlock)(block)
                unit, offset = 1000.0, 0
                for opt in idb.opts:
                    if opt.code == dpcapng.PCAPNG_OPT_IF_TSRESOL and opt.data:
                        v = opt.data[0]
                        unit = 1e9 / (2 ** (v & 0x7F) if v & 0x80 else 10 ** (v & 0x7F))
                    elif opt.code == dpcapng.PCAPNG_OPT_IF_TSOFFSET and len(opt.data) >= 8:
                        offset = struct.unpack(order + "q", opt.data[:8])[0] * 1_000_000_000
                iface = Interface(idb.linktype, idb.snaplen, unit, offset)
                self.ifaces.append(iface)
                self._note_iface(iface)
            elif btype == _BT_SPB:  # simple packet: interface 0, no timestamp (the previous one is used)
                if not self.ifaces:
                    raise CaptureError(f"{info.path}: packet before any interface description")
                iface = self.ifaces[0]
                (wirelen,) = u32.unpack(body[:4])
                caplen = min(wirelen, iface.snaplen or wirelen, len(body) - 8)
                yield iface, last_ns, caplen, wirelen, body[4 : 4 + caplen] if want_data else b""
            elif btype == _BT_PB:  # the obsolete packet block: 16-bit interface id
                iface_id = struct.unpack(order + "H", body[:2])[0]
                ts_hi, ts_lo, caplen, wirelen = struct.unpack(order + "IIII", body[4:20])
                if iface_id >= len(self.ifaces):
                    raise CaptureError(f"{info.path}: packet of undeclared interface {iface_id}")
                iface = self.ifaces[iface_id]
                t = int(((ts_hi << 32) | ts_lo) * iface.ts_unit_ns) + iface.ts_offset_ns
                last_ns = t
                yield iface, t, caplen, wirelen, body[20 : 20 + caplen] if want_data else b""
            elif btype == _BT_ISB:
                self._statistics(block, order)

    def _statistics(self, block: bytes, order: str) -> None:
        try:
            isb = (_ISBLE if order == "<" else _ISB)(block)
        except (dpkt.UnpackError, dpkt.NeedData, struct.error):
            return
        drops = None
        for opt in isb.opts:
            if opt.code in (_OPT_ISB_IFDROP, _OPT_ISB_OSDROP) and len(opt.data) >= 8:
                drops = (drops or 0) + struct.unpack(order + "Q", opt.data[:8])[0]
        if drops is not None:
            # Statistics blocks are cumulative per interface; the last one of each interface counts.
            per = getattr(self, "_drops", {})
            per[isb.iface_id] = drops
            self._drops = per
            self.info.dropped = sum(per.values())


def head_bytes(btype: int, blen: int, order: str) -> bytes:
    return struct.pack(order + "II", btype, blen)


def _open(path: Path) -> BinaryIO:
    try:
        return open(path, "rb", buffering=_READ_BUFFER)
    except OSError as e:
        raise CaptureError(f"{path}: cannot read ({e.strerror or e})") from None


def scan(path: Path | str) -> PcapInfo:
    """Walk the file's records without decoding them: counts, link types, snap length, recorded drops."""
    path = Path(path)
    info = PcapInfo(path)
    with _open(path) as f:
        w = _Walker(f, info)
        n = truncated = nbytes = 0
        first = last = None
        try:
            for _iface, t, caplen, wirelen, _ in w.records(want_data=False):
                n += 1
                nbytes += caplen
                if caplen < wirelen:
                    truncated += 1
                if first is None:
                    first = t
                last = t
        except (struct.error, dpkt.UnpackError, dpkt.NeedData, IndexError, ValueError) as e:
            raise CaptureError(f"{path}: damaged capture file ({e})") from None
    info.packets, info.truncated, info.bytes = n, truncated, nbytes
    info.first_ns, info.last_ns = first, last
    return info


# -- decoding ---------------------------------------------------------------------------------------------------

_ETH = struct.Struct("!H")
_IPV4 = struct.Struct("!BxHHHBB")  # version/ihl, total length, id, flags/fragment offset, ttl, protocol
_TCP_HDR = struct.Struct("!HHIIBB")  # ports, seq, ack, data offset, flags


def _network_offset(link: int, data: bytes) -> tuple[int, int] | None:
    """(offset of the IP header, 4 or 6) for a frame of link type `link`, or None (not IP / not decoded)."""
    if link == dpcap.DLT_EN10MB:
        off = 12
        while True:
            if len(data) < off + 2:
                return None
            (etype,) = _ETH.unpack_from(data, off)
            if etype in _VLAN_TYPES:
                off += 4
                continue
            off += 2
            break
    elif link == dpcap.DLT_LINUX_SLL:
        if len(data) < 16:
            return None
        (etype,) = _ETH.unpack_from(data, 14)
        off = 16
    elif link == dpcap.DLT_LINUX_SLL2:
        if len(data) < 20:
            return None
        (etype,) = _ETH.unpack_from(data, 0)
        off = 20
    elif link in (dpcap.DLT_NULL, dpcap.DLT_LOOP):
        if len(data) < 4:
            return None
        fam = struct.unpack_from("!I" if link == dpcap.DLT_LOOP else "=I", data)[0]
        if fam > 0xFFFF:  # written on a machine of the other byte order
            fam = struct.unpack_from("<I" if link == dpcap.DLT_LOOP else ">I", data)[0]
        if fam == 2:
            return 4, 4
        if fam in (10, 23, 24, 28, 30):
            return 4, 6
        return None
    elif link in (dpcap.DLT_RAW, 12, 14, LINKTYPE_IPV4, LINKTYPE_IPV6):
        if not data:
            return None
        v = data[0] >> 4
        return (0, v) if v in (4, 6) else None
    else:
        return -1, 0  # unsupported link type
    if etype == _ETH_IPV4:
        return off, 4
    if etype == _ETH_IPV6:
        return off, 6
    return None


def segments(path: Path | str, info: PcapInfo, want: Callable[[Segment], bool] | None = None) -> Iterator[Segment]:
    """The TCP segments of the file, in file order; counts what was not TCP into `info`."""
    path = Path(path)
    tcp_hdr = _TCP_HDR.unpack_from
    ipv4 = _IPV4.unpack_from
    with _open(path) as f:
        w = _Walker(f, info)
        try:
            for iface, t, _caplen, _wirelen, data in w.records(want_data=True):
                net = _network_offset(iface.link_type, data)
                if net is None:
                    info.not_tcp += 1
                    continue
                off, version = net
                if off < 0:
                    info.unsupported_link += 1
                    continue
                n = len(data)
                if version == 4:
                    if n < off + 20:
                        info.undecodable += 1
                        continue
                    vihl, total, _id, frag, _ttl, proto = ipv4(data, off)
                    if proto != _TCP:
                        info.not_tcp += 1
                        continue
                    if frag & 0x3FFF:  # a fragment (more-fragments flag or an offset)
                        info.fragments += 1
                        continue
                    ihl = (vihl & 15) * 4
                    src = data[off + 12 : off + 16]
                    dst = data[off + 16 : off + 20]
                    end = off + total if total else n  # total 0: segmentation offload, the frame is the packet
                    tcp = off + ihl
                else:
                    if n < off + 40:
                        info.undecodable += 1
                        continue
                    plen = (data[off + 4] << 8) | data[off + 5]
                    nxt = data[off + 6]
                    src = data[off + 8 : off + 24]
                    dst = data[off + 24 : off + 40]
                    end = off + 40 + plen if plen else n
                    tcp = off + 40
                    while nxt in _IPV6_EXTENSIONS and n >= tcp + 2:
                        nxt = data[tcp]
                        tcp += (data[tcp + 1] + 1) * 8
                    if nxt == 44:
                        info.fragments += 1
                        continue
                    if nxt != _TCP:
                        info.not_tcp += 1
                        continue
                if n < tcp + 20:
                    info.undecodable += 1
                    continue
                sport, dport, seq, ack, doff, flags = tcp_hdr(data, tcp)
                start = tcp + (doff >> 4) * 4
                if start > end or start < tcp + 20:
                    info.undecodable += 1
                    continue
                payload = data[start:end] if end <= n else data[start:]
                seg = Segment(t, src, sport, dst, dport, seq, ack, flags, payload, end - start)
                if want is not None and not want(seg):
                    continue
                info.tcp += 1
                yield seg
        except (struct.error, dpkt.UnpackError, dpkt.NeedData, IndexError, ValueError) as e:
            raise CaptureError(f"{path}: damaged capture file ({e})") from None
