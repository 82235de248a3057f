"""import-pcap on real pcaps: tcpdump captures a session of the simulator and a scripted client through the
recording proxy; the import must give the findings the proxy's own capture gives, and Wireshark (tshark's
`follow,tcp,raw`) is the oracle for the reassembled bytes, also of pcaps damaged on purpose (pcapdamage.py)."""

from __future__ import annotations

import asyncio
import contextlib
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from collections import defaultdict
from collections.abc import Iterator
from pathlib import Path

import pcapdamage
import pytest

from analyzer.capture import ConnectionEvent, GapRecord, LineRecord, read_metadata, read_records
from analyzer.capture.pcapimport import ControllerSide, import_pcap
from tests.processes import free_port, spawn, wait_listening

TCPDUMP = shutil.which("tcpdump")
TSHARK = shutil.which("tshark")
ROOT = Path(__file__).resolve().parents[1]

needs_tcpdump = pytest.mark.skipif(
    TCPDUMP is None or os.geteuid() != 0,
    reason="tcpdump is not installed (apt-get install tcpdump; .ci/run does) or we are not root",
)
needs_tshark = pytest.mark.skipif(TSHARK is None, reason="tshark is not installed (apt-get install tshark)")


def _wait_until_written(pcap: Path) -> None:
    """Until tcpdump (-U: one write per packet) has written nothing new for a second: on a loaded machine it
    lags behind the traffic."""
    last, still, deadline = -1, 0, time.monotonic() + 60
    while still < 4 and time.monotonic() < deadline:
        time.sleep(0.25)
        size = pcap.stat().st_size if pcap.exists() else 0
        still = still + 1 if size == last else 0
        last = size


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


async def _client_session(port: int) -> None:
    from analyzer.demo_script import HMI_SESSION, PLC_SESSION
    from analyzer.protocol.loader import load_spec
    from analyzer.replay.client import LineClient

    spec = load_spec()
    plc = await LineClient.connect("127.0.0.1", port, spec)
    for step in PLC_SESSION:
        await plc.send(step.line, wait=step.wait, timeout=30.0)
    hmi = await LineClient.connect("127.0.0.1", port, spec)
    for step in HMI_SESSION:
        await hmi.send(step.line, wait=step.wait, timeout=30.0)
    await hmi.close()
    await plc.close()


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[tuple[Path, Path]]:
    """(pcap, proxy capture) of one session: sim <- record proxy <- scripted client, tcpdump on the client leg."""
    if TCPDUMP is None or os.geteuid() != 0:
        pytest.skip("tcpdump is not installed or we are not root")
    with capture_session(tmp_path_factory.mktemp("pcap")) as got:
        yield got


@contextlib.contextmanager
def capture_session(tmp: Path) -> Iterator[tuple[Path, Path]]:
    assert TCPDUMP is not None
    sim_port, proxy_port = free_port(), free_port()
    procs: list[subprocess.Popen[bytes]] = []
    try:
        sim = spawn("sim", "--listen", f"127.0.0.1:{sim_port}", "--speedup", "50", "--quiet", cwd=tmp, stdout=None)
        procs.append(sim)
        wait_listening(sim_port, sim, timeout=60)
        rec = spawn("record", "--listen", f"127.0.0.1:{proxy_port}", "--upstream", f"127.0.0.1:{sim_port}", "--out",
                    str(tmp / "proxy.mcap"), "--no-live", "--no-check", cwd=tmp, stdout=subprocess.DEVNULL)
        procs.append(rec)
        assert rec.stderr is not None
        line = rec.stderr.readline().decode()  # not a test connection: it would be a connection of the capture
        assert "listening on" in line, line
        pcap = tmp / "session.pcap"
        dump = subprocess.Popen([TCPDUMP, "-i", "lo", "-n", "-U", "--immediate-mode", "-s", "0", "-w", str(pcap),
                                 f"tcp port {proxy_port}"], stderr=subprocess.PIPE)
        procs.append(dump)
        assert dump.stderr is not None
        line = dump.stderr.readline().decode()  # "listening on lo, ..." once the capture runs
        assert "listening" in line, line
        asyncio.run(_client_session(proxy_port))
        _wait_until_written(pcap)  # tcpdump drops what it has not read yet when told to stop
        dump.send_signal(signal.SIGINT)  # tcpdump flushes and closes the file on SIGINT
        assert dump.wait(30) == 0
        rec.send_signal(signal.SIGINT)
        assert rec.wait(30) == 0
        yield pcap, tmp / "proxy.mcap"
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGINT)
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()


def _findings(capture: Path, cwd: Path) -> list[tuple[object, ...]]:
    r = _cli("check", str(capture), "--format", "json", cwd=cwd)
    assert r.returncode in (0, 1), r.stderr
    doc = json.loads(r.stdout)
    return sorted((f["code"], f["connection"], f["direction"], f["line"], f["topic"], f["id"])
                  for f in doc["findings"])


@needs_tcpdump
def test_imported_pcap_gives_the_findings_of_the_proxy_capture(session: tuple[Path, Path], tmp_path: Path) -> None:
    pcap, proxy = session
    out = tmp_path / "imported.mcap"
    r = _cli("import-pcap", str(pcap), "--out", str(out), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "connections: 2" in r.stdout and "gaps: 0" in r.stdout, r.stdout
    expected = _findings(proxy, tmp_path)
    assert expected, "the demo session holds deliberate mistakes"
    assert _findings(out, tmp_path) == expected
    assert _findings(pcap, tmp_path) == expected  # check takes the pcap directly
    # the same bytes as the proxy recorded (its upstream is the simulator's address, the pcap's the proxy's)
    assert sorted(_streams(out)[0].values()) == sorted(_streams(proxy)[0].values())


@needs_tcpdump
def test_info_and_report_take_a_pcap_and_write_nothing_next_to_it(session: tuple[Path, Path],
                                                                   tmp_path: Path) -> None:
    pcap, _ = session
    before = set(pcap.parent.iterdir())
    r = _cli("info", str(pcap), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "source: pcap session.pcap" in r.stdout and "link EN10MB" in r.stdout
    assert re.search(r"packets \d+, truncated 0, dropped by the capture: not stated", r.stdout)
    r = _cli("report", str(pcap), "-o", str(tmp_path / "r.html"), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "r.html").stat().st_size > 0
    assert set(pcap.parent.iterdir()) == before


@needs_tcpdump
def test_metadata_says_the_source_was_a_pcap(session: tuple[Path, Path], tmp_path: Path) -> None:
    pcap, _ = session
    out = tmp_path / "i.mcap"
    res = import_pcap(pcap, out)
    meta = read_metadata([out])[0]
    assert meta["source"] == "pcap" and meta["pcap_file"] == "session.pcap"
    assert meta["pcap_link_type"] == "EN10MB" and int(meta["pcap_snaplen"]) >= 65535
    assert int(meta["pcap_packets"]) == res.info.packets > 0
    assert meta["pcap_truncated"] == "0" and meta["pcap_dropped"] == "unknown"


# -- Wireshark as the oracle --------------------------------------------------------------------------------------

_MISSING = re.compile(rb"\[(\d+) bytes missing in capture file\]\x00")


def _tshark_streams(pcap: Path) -> dict[tuple[str, str], tuple[bytes, int]]:
    """{(from, to): (bytes, bytes missing)} of every direction of every TCP stream, as tshark follows them."""
    assert TSHARK is not None
    ids = subprocess.run([TSHARK, "-r", str(pcap), "-T", "fields", "-e", "tcp.stream"], capture_output=True,
                         text=True, timeout=300, check=True).stdout.split()
    streams = sorted({int(x) for x in ids if x.strip()})
    args = [a for n in streams for a in ("-z", f"follow,tcp,raw,{n}")]
    out = subprocess.run([TSHARK, "-r", str(pcap), "-q", *args], capture_output=True, text=True, timeout=300,
                         check=True).stdout
    result: dict[tuple[str, str], tuple[bytes, int]] = {}
    for block in out.split("===================================================================")[1:]:
        nodes = re.findall(r"^Node (\d): (\S+)$", block, re.M)
        if len(nodes) != 2:
            continue
        n0, n1 = nodes[0][1], nodes[1][1]
        data = {0: bytearray(), 1: bytearray()}
        for raw in block.splitlines():
            if not raw.strip() or raw.startswith(("Node", "Follow", "Filter")):
                continue
            data[1 if raw.startswith("\t") else 0] += bytes.fromhex(raw.strip())
        for k, (a, b) in ((0, (n0, n1)), (1, (n1, n0))):
            missing = sum(int(m) for m in _MISSING.findall(bytes(data[k])))
            result[(a, b)] = (_MISSING.sub(b"", bytes(data[k])), missing)
    return result


def _streams(capture: Path) -> tuple[dict[tuple[str, str], bytes], dict[tuple[str, str], int]]:
    """{(from, to): bytes} and {(from, to): gap bytes} of an MCAP capture."""
    ends: dict[int, tuple[str, str]] = {}
    data: dict[tuple[str, str], bytearray] = defaultdict(bytearray)
    lost: dict[tuple[str, str], int] = defaultdict(int)
    records = list(read_records([capture]))
    for r in records:  # first the ends: a proxy capture may record a line before its connection's open event
        if isinstance(r, ConnectionEvent):
            ends.setdefault(r.connection, (r.client, r.upstream))
    for r in records:
        if isinstance(r, LineRecord | GapRecord):
            c, u = ends[r.connection]
            assert r.direction is not None
            key = (c, u) if r.direction.value == "client" else (u, c)
            if isinstance(r, LineRecord):
                data[key] += r.line.wire
            else:
                lost[key] += r.bytes_lost
    return {k: bytes(v) for k, v in data.items()}, dict(lost)


def _controller_port(pcap: Path, tmp: Path) -> int:
    """The port that accepted the SYNs of the whole session: the test's proxy port is a random one, not 9999,
    so a capture that joins late needs `--port`, as docs/pcap.md tells a user."""
    out = tmp / f"whole-{len(list(tmp.glob('whole-*.mcap')))}.mcap"
    import_pcap(pcap, out)
    opened = next(r for r in read_records([out]) if isinstance(r, ConnectionEvent))
    return int(opened.upstream.rsplit(":", 1)[1])


def _assert_matches_tshark(pcap: Path, out: Path, port: int | None = None) -> dict[tuple[str, str], int]:
    res = import_pcap(pcap, out, ControllerSide(port))
    ours, lost = _streams(out)
    theirs = _tshark_streams(pcap)
    theirs = {k: v for k, v in theirs.items() if v[0] or v[1]}
    assert set(ours) == set(theirs)
    for key, (data, missing) in theirs.items():
        assert ours[key] == data, f"{key}: bytes differ from tshark's follow"
        assert lost.get(key, 0) == missing, f"{key}: gap bytes {lost.get(key, 0)} != tshark's {missing}"
    assert res.unterminated_bytes == 0
    return lost


@needs_tcpdump
@needs_tshark
def test_reassembly_equals_tsharks_follow(session: tuple[Path, Path], tmp_path: Path) -> None:
    lost = _assert_matches_tshark(session[0], tmp_path / "i.mcap")
    assert not any(lost.values())


@needs_tcpdump
@needs_tshark
@pytest.mark.parametrize("how", ["drop", "duplicate", "reorder", "overlap", "midstream"])
def test_damaged_pcap_reassembly_equals_tsharks_follow(session: tuple[Path, Path], tmp_path: Path,
                                                       how: str) -> None:
    packets, link = pcapdamage.read(session[0])
    damaged, removed = pcapdamage.damage(packets, how, random.Random(7))
    bad = tmp_path / f"{how}.pcap"
    pcapdamage.write(bad, damaged, link)
    lost = _assert_matches_tshark(bad, tmp_path / f"{how}.mcap", _controller_port(session[0], tmp_path))
    assert sum(lost.values()) == removed
    if how == "drop":
        assert removed > 0
    # the checker keeps working across the gaps: no finding that only the damage explains is an error about
    # the cell beyond the capture-gap finding itself
    out = tmp_path / f"{how}-checked.mcap"
    r = _cli("import-pcap", str(bad), "--out", str(out), "--port", str(_controller_port(session[0], tmp_path)),
             cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = _cli("check", str(out), "--format", "json", cwd=tmp_path)
    assert r.returncode in (0, 1), r.stderr
    if how == "midstream":  # joining late explains nothing new: only findings the whole session has too
        full = {(f[0], f[4]) for f in _findings(session[0], tmp_path)}
        assert {(f["code"], f["topic"]) for f in json.loads(r.stdout)["findings"]} <= full


@needs_tcpdump
def test_joining_the_session_late_at_any_packet_adds_no_finding(session: tuple[Path, Path], tmp_path: Path) -> None:
    """A capture started mid-connection: whatever packet it starts at, no finding beyond the whole session's
    (replies to requests sent before it, unknown seqs and reply format are not judged)."""
    from analyzer.checks.run import check_capture
    from analyzer.protocol.loader import load_spec

    spec = load_spec()
    side = ControllerSide(_controller_port(session[0], tmp_path))

    def codes(pcap: Path) -> set[tuple[str, str | None]]:
        out = tmp_path / f"{pcap.stem}.mcap"
        import_pcap(pcap, out, side)
        result = check_capture([out], spec, None, str(pcap), session=False)
        return {(g.first.code, g.first.topic) for g in result.groups}

    packets, link = pcapdamage.read(session[0])
    full = codes(session[0])
    for cut in range(1, len(packets) - 3, 3):
        late = tmp_path / f"late-{cut}.pcap"
        pcapdamage.write(late, packets[cut:], link)
        assert codes(late) <= full, f"capture starting at packet {cut}"
