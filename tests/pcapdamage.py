"""Damage a pcap on purpose (for the reassembly oracle tests): drop, duplicate, reorder and overlap TCP
segments, or cut the capture's start. Reads and writes with dpkt; Ethernet (what `tcpdump -i lo` writes) and
Linux cooked captures.

Reordering and overlapping re-cut one data segment into pieces (sent in reverse, or overlapping), within one
direction: a capture from one vantage point never shows a segment after the peer's ACK of it.

    python tests/pcapdamage.py IN.pcap OUT.pcap drop|duplicate|reorder|overlap|midstream [SEED]
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import dpkt

Packet = tuple[float, dpkt.ethernet.Ethernet]


def read(path: Path) -> tuple[list[Packet], int]:
    with open(path, "rb") as f:
        r = dpkt.pcap.Reader(f)
        link = r.datalink()
        out = []
        for ts, buf in r:
            frame = dpkt.ethernet.Ethernet(buf) if link == dpkt.pcap.DLT_EN10MB else dpkt.sll.SLL(buf)
            out.append((ts, frame))
    return out, link


def write(path: Path, packets: list[Packet], link: int) -> None:
    with open(path, "wb") as f:
        w = dpkt.pcap.Writer(f, linktype=link, snaplen=262144)
        for ts, frame in packets:
            w.writepkt(bytes(frame), ts)


def _tcp(frame: dpkt.Packet) -> dpkt.tcp.TCP | None:
    ip = frame.data
    if isinstance(ip, dpkt.ip.IP | dpkt.ip6.IP6) and isinstance(ip.data, dpkt.tcp.TCP):
        return ip.data
    return None


def _data_indices(packets: list[Packet]) -> list[int]:
    """Indices of data segments, except each direction's last one (a hole needs data after it to be seen
    by Wireshark too)."""
    last: dict[tuple[int, int], int] = {}
    out = []
    for i, (_, frame) in enumerate(packets):
        t = _tcp(frame)
        if t is not None and t.data and not t.flags & (dpkt.tcp.TH_SYN | dpkt.tcp.TH_FIN | dpkt.tcp.TH_RST):
            out.append(i)
            last[(t.sport, t.dport)] = i
    return [i for i in out if i not in last.values()]


def _copy(frame: dpkt.Packet, seq: int, data: bytes) -> dpkt.Packet:
    f = frame.__class__(bytes(frame))
    ip = f.data
    t = ip.data
    t.seq = seq & 0xFFFFFFFF
    t.data = data
    t.sum = 0
    if isinstance(ip, dpkt.ip.IP):
        ip.len = ip.__hdr_len__ + len(ip.opts) + len(bytes(t))
        ip.sum = 0
    else:
        ip.plen = len(bytes(t))
    ip.data = t
    return f


def damage(packets: list[Packet], how: str, rnd: random.Random) -> tuple[list[Packet], int]:
    """The damaged packets and the number of payload bytes removed."""
    idx = _data_indices(packets)
    if how == "midstream":
        cut = len(packets) // 3
        return packets[cut:], 0
    if not idx:
        return packets, 0
    chosen = set(rnd.sample(idx, max(1, len(idx) // 6)))
    out: list[Packet] = []
    removed = 0
    for i, (ts, frame) in enumerate(packets):
        if i not in chosen:
            out.append((ts, frame))
            continue
        t = _tcp(frame)
        assert t is not None
        data: bytes = t.data
        if how == "drop":
            removed += len(data)
            continue
        if how == "duplicate":
            out += [(ts, frame), (ts + 1e-6, frame)]
        elif how == "reorder" and len(data) >= 2:
            k = len(data) // 2
            out += [(ts, _copy(frame, t.seq + k, data[k:])), (ts + 1e-6, _copy(frame, t.seq, data[:k]))]
        elif how == "overlap" and len(data) >= 4:
            a, b = len(data) // 3, 2 * len(data) // 3
            out += [(ts, _copy(frame, t.seq, data[:b])), (ts + 1e-6, _copy(frame, t.seq + a, data[a:]))]
        else:
            out.append((ts, frame))
    return out, removed


def main(argv: list[str]) -> int:
    src, dst, how = Path(argv[0]), Path(argv[1]), argv[2]
    rnd = random.Random(int(argv[3]) if len(argv) > 3 else 1)
    packets, link = read(src)
    out, removed = damage(packets, how, rnd)
    write(dst, out, link)
    print(f"{how}: {len(packets)} -> {len(out)} packets, {removed} payload bytes removed")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
