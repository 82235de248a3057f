"""analyzer.capture.pcap and the importer on hand-built pcaps: every link type, IPv4/IPv6, VLAN tags, pcapng
with several interfaces and statistics, truncated packets, and a gap that cuts a line (no tcpdump needed;
tshark, when installed, confirms each file is valid)."""

from __future__ import annotations

import shutil
import struct
import subprocess
from pathlib import Path

import dpkt
import pytest

from analyzer.capture import ConnectionEvent, GapRecord, LineRecord, read_metadata, read_records
from analyzer.capture.format import CaptureError
from analyzer.capture.pcap import scan
from analyzer.capture.pcapimport import ControllerSide, import_pcap
from analyzer.protocol.records import MIDSTREAM

TSHARK = shutil.which("tshark")
C4, S4 = b"\x0a\x00\x00\x05", b"\x0a\x00\x00\x09"
C6, S6 = b"\xfd" + b"\x00" * 14 + b"\x05", b"\xfd" + b"\x00" * 14 + b"\x09"
REQ = b"{topic: GetMode, id: 1}\r\n"
REP = b"{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}\r\n"
A, PA, SY, FI = dpkt.tcp.TH_ACK, dpkt.tcp.TH_ACK | dpkt.tcp.TH_PUSH, dpkt.tcp.TH_SYN, dpkt.tcp.TH_FIN


def _ip(v6: bool, client: bool, seq: int, ack: int, flags: int, data: bytes) -> bytes:
    c, s = (C6, S6) if v6 else (C4, S4)
    src, dst, sp, dp = (c, s, 40000, 9999) if client else (s, c, 9999, 40000)
    t = dpkt.tcp.TCP(sport=sp, dport=dp, seq=seq, ack=ack, flags=flags, data=data)
    if v6:
        t.ulen = len(bytes(t))
        ip6 = dpkt.ip6.IP6(src=src, dst=dst, nxt=6, hlim=64, data=t, plen=len(bytes(t)))
        return bytes(ip6)
    ip = dpkt.ip.IP(src=src, dst=dst, p=6, data=t)
    ip.len = len(bytes(ip))
    return bytes(ip)


def conversation(v6: bool = False, lose: tuple[int, int] | None = None) -> list[bytes]:
    """IP packets of one short session: handshake, request, reply, a second request cut by `lose` (a slice of
    its bytes not captured), its reply, FINs."""
    req2 = b"{topic: GetLoadedProject, id: 2}\r\n"
    rep2 = b"{topic: GetLoadedProject, type: Response, id: 2, data: {project_name: demo}}\r\n"
    cs, ss = 100, 700
    p = [_ip(v6, True, cs, 0, SY, b""), _ip(v6, False, ss, cs + 1, SY | A, b""), _ip(v6, True, cs + 1, ss + 1, A, b"")]
    cs, ss = cs + 1, ss + 1
    p.append(_ip(v6, True, cs, ss, PA, REQ))
    cs += len(REQ)
    p.append(_ip(v6, False, ss, cs, PA, REP))
    ss += len(REP)
    if lose is None:
        p.append(_ip(v6, True, cs, ss, PA, req2))
    else:
        a, b = lose
        if a:
            p.append(_ip(v6, True, cs, ss, PA, req2[:a]))
        p.append(_ip(v6, True, cs + b, ss, PA, req2[b:]))
    cs += len(req2)
    p.append(_ip(v6, False, ss, cs, PA, rep2))
    ss += len(rep2)
    p += [_ip(v6, True, cs, ss, FI | A, b""), _ip(v6, False, ss, cs + 1, FI | A, b""),
          _ip(v6, True, cs + 1, ss + 1, A, b"")]
    return p


def _frame(link: int, ip: bytes, vlan: bool = False) -> bytes:
    v6 = ip[0] >> 4 == 6
    proto = b"\x86\xdd" if v6 else b"\x08\x00"
    if link == dpkt.pcap.DLT_EN10MB:
        if vlan:
            return b"\x00\x00\x00\x00\x00\x02\x00\x00\x00\x00\x00\x01\x88\xa8\x00\x07\x81\x00\x00\x05" + proto + ip
        return b"\x00\x00\x00\x00\x00\x02\x00\x00\x00\x00\x00\x01" + proto + ip
    if link == dpkt.pcap.DLT_LINUX_SLL:
        return struct.pack("!HHH8s", 0, 772, 6, b"\x00" * 8) + proto + ip
    if link == dpkt.pcap.DLT_LINUX_SLL2:
        return proto + b"\x00\x00" + struct.pack("!IHBB8s", 1, 772, 0, 6, b"\x00" * 8) + ip
    if link == dpkt.pcap.DLT_NULL:
        return struct.pack("=I", 30 if v6 else 2) + ip
    if link == dpkt.pcap.DLT_LOOP:
        return struct.pack("!I", 24 if v6 else 2) + ip
    return ip  # DLT_RAW


def write_pcap(path: Path, link: int, frames: list[bytes], snaplen: int = 262144) -> None:
    """dpkt's file header; records by hand, since dpkt.pcap.Writer cannot state an original length."""
    with open(path, "wb") as f:
        f.write(bytes(dpkt.pcap.LEFileHdr(snaplen=snaplen, linktype=link, magic=dpkt.pcap.TCPDUMP_MAGIC)))
        for i, fr in enumerate(frames):
            cut = fr[:snaplen]
            f.write(struct.pack("<IIII", 1_700_000_000, i * 10_000, len(cut), len(fr)) + cut)


def write_pcapng(path: Path, interfaces: list[tuple[int, list[bytes]]], drops: int | None = None) -> None:
    """A pcapng with one interface per (link type, frames), packets interleaved, nanosecond timestamps on the
    second interface, and an interface statistics block with `drops`."""

    def block(btype: int, body: bytes) -> bytes:
        body += b"\x00" * (-len(body) % 4)
        n = len(body) + 12
        return struct.pack("<II", btype, n) + body + struct.pack("<I", n)

    def opt(code: int, value: bytes) -> bytes:
        return struct.pack("<HH", code, len(value)) + value + b"\x00" * (-len(value) % 4)

    out = [block(0x0A0D0D0A, struct.pack("<IHHq", 0x1A2B3C4D, 1, 0, -1) + opt(0, b""))]
    for i, (link, _) in enumerate(interfaces):
        opts = opt(9, b"\x09") + opt(0, b"") if i == 1 else b""
        out.append(block(1, struct.pack("<HHI", link, 0, 262144) + opts))
    n = max(len(frames) for _, frames in interfaces)
    for k in range(n):
        for i, (_, frames) in enumerate(interfaces):
            if k < len(frames):
                ts = (1_700_000_000 + k) * (10**9 if i == 1 else 10**6)
                fr = frames[k]
                out.append(block(6, struct.pack("<IIIII", i, ts >> 32, ts & 0xFFFFFFFF, len(fr), len(fr)) + fr))
    if drops is not None:
        out.append(block(5, struct.pack("<III", 0, 0, 0) + opt(4, struct.pack("<Q", drops)) + opt(0, b"")))
    path.write_bytes(b"".join(out))


def _lines(capture: Path) -> dict[str, list[bytes]]:
    out: dict[str, list[bytes]] = {"client": [], "controller": []}
    for r in read_records([capture]):
        if isinstance(r, LineRecord):
            out[r.direction.value].append(r.line.wire)
    return out


def _tshark_reads(path: Path) -> None:
    if TSHARK is not None:
        r = subprocess.run([TSHARK, "-r", str(path), "-q", "-z", "conv,tcp"], capture_output=True, text=True,
                           timeout=120)
        assert r.returncode == 0, r.stderr


LINKS: list[tuple[str, int, bool, bool]] = [
    ("ethernet-ipv4", dpkt.pcap.DLT_EN10MB, False, False),
    ("ethernet-vlan-ipv6", dpkt.pcap.DLT_EN10MB, True, True),
    ("sll-ipv4", dpkt.pcap.DLT_LINUX_SLL, False, False),
    ("sll2-ipv6", dpkt.pcap.DLT_LINUX_SLL2, True, False),
    ("raw-ipv4", dpkt.pcap.DLT_RAW, False, False),
    ("null-ipv6", dpkt.pcap.DLT_NULL, True, False),
    ("loop-ipv4", dpkt.pcap.DLT_LOOP, False, False),
]


@pytest.mark.parametrize(("name", "link", "v6", "vlan"), LINKS, ids=[x[0] for x in LINKS])
def test_every_link_type_imports_the_conversation(tmp_path: Path, name: str, link: int, v6: bool, vlan: bool
                                                  ) -> None:
    pcap = tmp_path / f"{name}.pcap"
    write_pcap(pcap, link, [_frame(link, p, vlan) for p in conversation(v6)])
    _tshark_reads(pcap)
    res = import_pcap(pcap, tmp_path / "x.mcap")
    assert res.connections == 1 and res.gaps == 0
    lines = _lines(tmp_path / "x.mcap")
    assert lines["client"][0] == REQ and lines["controller"][0] == REP and len(lines["client"]) == 2
    events = [r for r in read_records([tmp_path / "x.mcap"]) if isinstance(r, ConnectionEvent)]
    host = "[fd00::9]:9999" if v6 else "10.0.0.9:9999"
    assert [e.kind.value for e in events] == ["open", "close"] and events[0].upstream == host
    assert events[1].closed_by is not None and events[1].closed_by.value == "client"


def test_pcapng_with_two_interfaces_and_drop_statistics(tmp_path: Path) -> None:
    eth = [_frame(dpkt.pcap.DLT_EN10MB, p) for p in conversation()]
    sll2 = [_frame(dpkt.pcap.DLT_LINUX_SLL2, p) for p in conversation(v6=True)]
    path = tmp_path / "two.pcapng"
    write_pcapng(path, [(dpkt.pcap.DLT_EN10MB, eth), (dpkt.pcap.DLT_LINUX_SLL2, sll2)], drops=3)
    _tshark_reads(path)
    info = scan(path)
    assert info.container == "pcapng" and info.link_types == ["EN10MB", "LINUX_SLL2"]
    assert info.packets == len(eth) + len(sll2) and info.dropped == 3
    res = import_pcap(path, tmp_path / "x.mcap")
    assert res.connections == 2
    meta = read_metadata([tmp_path / "x.mcap"])[0]
    assert meta["pcap_dropped"] == "3" and meta["pcap_link_type"] == "EN10MB,LINUX_SLL2"
    assert meta["pcap_format"] == "pcapng"


def test_truncated_packets_are_counted_and_their_tails_are_gaps(tmp_path: Path) -> None:
    pcap = tmp_path / "snap.pcap"
    write_pcap(pcap, dpkt.pcap.DLT_EN10MB, [_frame(dpkt.pcap.DLT_EN10MB, p) for p in conversation()], snaplen=80)
    info = scan(pcap)
    assert info.truncated > 0 and info.snaplen == 80
    res = import_pcap(pcap, tmp_path / "x.mcap")
    gaps = [r for r in read_records([tmp_path / "x.mcap"]) if isinstance(r, GapRecord)]
    assert gaps and all("snap length" in g.reason for g in gaps)
    assert read_metadata([tmp_path / "x.mcap"])[0]["pcap_truncated"] == str(info.truncated)
    assert res.bytes_lost == sum(g.bytes_lost for g in gaps)


def _check(capture: Path) -> list[str]:
    from analyzer.checks.run import check_capture
    from analyzer.protocol.loader import load_spec

    result = check_capture([capture], load_spec(), None, str(capture), session=False)
    return sorted(g.first.rule for g in result.groups)


def test_a_line_cut_by_a_gap_is_a_fragment_not_a_finding(tmp_path: Path) -> None:
    pcap = tmp_path / "hole.pcap"
    write_pcap(pcap, dpkt.pcap.DLT_EN10MB, [_frame(dpkt.pcap.DLT_EN10MB, p) for p in conversation(lose=(8, 20))])
    res = import_pcap(pcap, tmp_path / "x.mcap")
    assert res.gaps == 1 and res.bytes_lost == 12
    recs = list(read_records([tmp_path / "x.mcap"]))
    i_gap = next(i for i, r in enumerate(recs) if isinstance(r, GapRecord))
    after = [r for r in recs[i_gap:] if isinstance(r, LineRecord) and r.direction.value == "client"]
    assert after[0].line.data == b"{topic: GetLoadedProject, id: 2}"[:8] + b"{topic: GetLoadedProject, id: 2}"[20:]
    assert _check(tmp_path / "x.mcap") == ["capture-gap"]  # no malformed request, no unanswered one


def test_a_connection_joined_late_is_imported_from_its_first_data(tmp_path: Path) -> None:
    pcap = tmp_path / "late.pcap"
    frames = [_frame(dpkt.pcap.DLT_EN10MB, p) for p in conversation()][4:]  # from the first reply on
    write_pcap(pcap, dpkt.pcap.DLT_EN10MB, frames)
    notes: list[str] = []
    res = import_pcap(pcap, tmp_path / "x.mcap", on_note=notes.append)
    assert res.connections == 1 and any("port 9999" in n for n in notes)
    opened = next(r for r in read_records([tmp_path / "x.mcap"]) if isinstance(r, ConnectionEvent))
    assert opened.reason == MIDSTREAM and opened.upstream == "10.0.0.9:9999"
    assert _check(tmp_path / "x.mcap") == []  # the reply without its request is not judged


@pytest.mark.parametrize(("args", "expect"), [
    ((9999, None), "port 9999"), ((None, "10.0.0.9:9999"), "controller 10.0.0.9:9999"),
    ((40000, None), "port 40000"),
])
def test_controller_side_options(tmp_path: Path, args: tuple[int | None, str | None], expect: str) -> None:
    pcap = tmp_path / "c.pcap"
    write_pcap(pcap, dpkt.pcap.DLT_EN10MB, [_frame(dpkt.pcap.DLT_EN10MB, p) for p in conversation()])
    side = ControllerSide.parse(*args)
    assert side.describe() == expect
    import_pcap(pcap, tmp_path / "x.mcap", side)
    opened = next(r for r in read_records([tmp_path / "x.mcap"]) if isinstance(r, ConnectionEvent))
    want = "10.0.0.5:40000" if args[0] == 40000 else "10.0.0.9:9999"
    assert opened.upstream == want
    if args[0] == 9999 or args[1]:
        assert _lines(tmp_path / "x.mcap")["client"][0] == REQ


@pytest.mark.parametrize(("content", "message"), [
    (b"", "empty or truncated"), (b"not a pcap at all, really", "not a pcap or pcapng"),
])
def test_bad_files_are_one_line_errors(tmp_path: Path, content: bytes, message: str) -> None:
    bad = tmp_path / "bad.pcap"
    bad.write_bytes(content)
    with pytest.raises(CaptureError, match=message):
        import_pcap(bad, tmp_path / "x.mcap")
    assert not (tmp_path / "x.mcap").exists()


def test_cli_bad_input_exit_2(tmp_path: Path) -> None:
    import sys

    bad = tmp_path / "bad.pcapng"
    bad.write_bytes(b"\x00" * 40)
    for cmd in (["import-pcap", str(bad)], ["check", str(bad)], ["info", str(bad)],
                ["import-pcap", str(bad), "--port", "9999", "--controller", "1.2.3.4:9"],
                ["import-pcap", str(tmp_path / "missing.pcap")]):
        r = subprocess.run([sys.executable, "-m", "analyzer", *cmd], capture_output=True, text=True, cwd=tmp_path,
                           timeout=120)
        assert r.returncode == 2, (cmd, r.stdout, r.stderr)
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr



def test_cli_site_and_cell_id_go_into_the_metadata(tmp_path: Path) -> None:
    import sys

    from analyzer.capture import read_metadata

    pcap = tmp_path / "site.pcap"
    write_pcap(pcap, dpkt.pcap.DLT_EN10MB, [_frame(dpkt.pcap.DLT_EN10MB, p, False) for p in conversation(False)])
    r = subprocess.run([sys.executable, "-m", "analyzer", "import-pcap", str(pcap), "--out", "s.mcap", "--site",
                        "plant-3", "--cell-id", "weld_07"], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    meta = read_metadata([tmp_path / "s.mcap"])[0]
    assert meta["site"] == "plant-3" and meta["cell_id"] == "weld_07" and meta["client_source"] == "per-client"
    bad = subprocess.run([sys.executable, "-m", "analyzer", "import-pcap", str(pcap), "--out", "t.mcap", "--site",
                          "a b"], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and not (tmp_path / "t.mcap").exists()
