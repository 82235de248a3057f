"""Speed and memory of `import-pcap` against Wireshark's `tshark -z follow,tcp,raw` on the same pcap.

One command: `.venv/bin/python bench/pcap.py [LINES]` (default 1,000,000 lines; for the compiled core `make
native` and `.venv-wheel/bin/python bench/pcap.py`). It writes a synthetic Ethernet pcap the way tcpdump records
a RapidPlan session: 4 connections with handshakes, one request or reply line per segment, a pure ACK after every other reply, FINs at the end.
Then, each in a fresh process:
- ours: `import-pcap FILE --out X.mcap` (scan, decode, reassembly, framing, the MCAP writer): seconds, MB/s of
  pcap, lines/s, peak RSS;
- baseline: `tshark -r FILE -q -z follow,tcp,raw,N` for every stream in one pass (what a support engineer runs
  to see the bytes), output discarded.
`ratio_vs_tshark` = tshark's seconds / ours (above 1: we are faster). `thread_writer_*`: ours again with the MCAP
writer on a thread of the importing process (RAPIDPLAN_RECORDER=thread), the baseline of giving it a process. A slow machine: when a first run of 1/20
of the lines says ours would take over 8 minutes, the run is scaled down and `scaled_down_from` says so.
The last line is one JSON object.
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Run with the Python of an install (`.venv-wheel/bin/python` after `make native`: the compiled core) it measures
# that install; otherwise the checkout's modules.
INSTALLED = importlib.util.find_spec("analyzer") is not None
if not INSTALLED:
    sys.path.insert(0, str(ROOT))

_BUDGET_S = 480.0
TARGETS = ["home", "pick_approach", "pick", "place_approach", "place"]


def _frame(src: int, sport: int, dst: int, dport: int, seq: int, ack: int, flags: int, data: bytes) -> bytes:
    tcp = struct.pack("!HHIIBBHHH", sport, dport, seq & 0xFFFFFFFF, ack & 0xFFFFFFFF, 5 << 4, flags, 65535, 0, 0)
    total = 20 + len(tcp) + len(data)
    ip = struct.pack("!BBHHHBBHII", 0x45, 0, total, 0, 0x4000, 64, 6, 0, src, dst)
    return b"\x00\x00\x00\x00\x00\x02\x00\x00\x00\x00\x00\x01\x08\x00" + ip + tcp + data


def generate(path: Path, n_lines: int, seed: int = 7) -> int:
    """A pcap of about `n_lines` lines; returns the exact number of lines."""
    rng = random.Random(seed)
    client, ctl = 0x0A000005, 0x0A000009
    conns = 4
    state = []
    t = 1_700_000_000.0
    rec = struct.Struct("<IIII")
    lines = 0
    with open(path, "wb") as f:
        f.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 262144, 1))

        def put(frame: bytes) -> None:
            nonlocal t
            t += 0.0002
            sec = int(t)
            f.write(rec.pack(sec, int((t - sec) * 1e6), len(frame), len(frame)))
            f.write(frame)

        for c in range(conns):
            port = 40000 + c
            cs, ss = rng.randrange(1 << 32), rng.randrange(1 << 32)
            put(_frame(client, port, ctl, 9999, cs, 0, 0x02, b""))
            put(_frame(ctl, 9999, client, port, ss, cs + 1, 0x12, b""))
            put(_frame(client, port, ctl, 9999, cs + 1, ss + 1, 0x10, b""))
            state.append([port, cs + 1, ss + 1])
        i = 0
        while lines < n_lines:
            c = rng.randrange(conns)
            port, cs, ss = state[c]
            i += 1
            target = rng.choice(TARGETS)
            if i % 3:
                req = f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: {target}, speed: 0.5}}}}\r\n"
                rep = f"{{topic: Move, type: Response, id: {i}, data: {{seq: {i}}}}}\r\n"
            else:
                req = f"{{topic: GetJointConfiguration, id: {i}, data: {{robot_name: robot1}}}}\r\n"
                rep = (f"{{topic: GetJointConfiguration, type: Response, id: {i}, data: {{config: "
                       f"[{rng.uniform(-3, 3):.4f}, 0.1, 0.2, 0.3, 0.4, 0.5]}}}}\r\n")
            rq, rp = req.encode(), rep.encode()
            put(_frame(client, port, ctl, 9999, cs, ss, 0x18, rq))
            cs += len(rq)
            put(_frame(ctl, 9999, client, port, ss, cs, 0x18, rp))
            ss += len(rp)
            if i % 2:
                put(_frame(client, port, ctl, 9999, cs, ss, 0x10, b""))
            state[c] = [port, cs, ss]
            lines += 2
        for port, cs, ss in state:
            put(_frame(client, port, ctl, 9999, cs, ss, 0x11, b""))
            put(_frame(ctl, 9999, client, port, ss, cs + 1, 0x11, b""))
            put(_frame(client, port, ctl, 9999, cs + 1, ss + 1, 0x10, b""))
    return lines


def child_import(pcap: str, out: str) -> None:
    from analyzer import native
    from analyzer.capture.pcapimport import import_pcap
    from analyzer.protocol import framer

    t = time.perf_counter()
    res = import_pcap(pcap, out)
    dt = time.perf_counter() - t
    # the MCAP writer may run in a child process (a big pcap): its CPU and memory count too
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = time.process_time() + kids.ru_utime + kids.ru_stime
    rss = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss + kids.ru_maxrss) / 1024  # both peaks: an upper bound
    lines = sum(res.lines.values())
    print(json.dumps({"seconds": dt, "cpu_s": cpu, "lines": lines, "rss_mb": rss, "gaps": res.gaps,
                      "core": "compiled" if native.is_compiled(framer) else "pure"}))


def _ours(pcap: Path, out: Path, recorder: str = "") -> dict[str, float]:
    """`recorder="thread"`: the MCAP writer on a thread of the importing process (RAPIDPLAN_RECORDER), as before
    it got a process of its own: the baseline of that change, measured in the same run."""
    env = dict(os.environ) if INSTALLED else {**os.environ, "PYTHONPATH": str(ROOT)}
    if recorder:
        env["RAPIDPLAN_RECORDER"] = recorder
    r = subprocess.run([sys.executable, __file__, "--child", str(pcap), str(out)], capture_output=True, text=True,
                       check=True, env=env)
    doc: dict[str, float] = json.loads(r.stdout.strip().splitlines()[-1])
    return doc


def _tshark(tshark: str, pcap: Path, streams: int) -> dict[str, float]:
    args = [a for n in range(streams) for a in ("-z", f"follow,tcp,raw,{n}")]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run([tshark, "-r", str(pcap), "-q", *args], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   check=True)
    dt = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {"seconds": dt, "cpu_s": (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime),
            "rss_mb": after.ru_maxrss / 1024}


def main(argv: list[str]) -> int:
    if argv[:1] == ["--child"]:
        child_import(argv[1], argv[2])
        return 0
    wanted = int(argv[0]) if argv else 1_000_000
    tshark = shutil.which("tshark")
    tmp = Path(tempfile.mkdtemp(prefix="bench-pcap-"))
    try:
        scaled_from = None
        probe_lines = max(wanted // 20, 2000)
        probe = tmp / "probe.pcap"
        generate(probe, probe_lines)
        p = _ours(probe, tmp / "probe.mcap")
        estimate = p["seconds"] * wanted / max(p["lines"], 1)
        n = wanted
        if estimate > _BUDGET_S:
            n = max(int(wanted * _BUDGET_S / estimate) // 1000 * 1000, probe_lines)
            scaled_from = wanted
            print(f"slow machine: ours would take ~{estimate:.0f} s for {wanted:,} lines; measuring {n:,}",
                  file=sys.stderr)
        pcap = tmp / "bench.pcap"
        lines = generate(pcap, n)
        size_mb = pcap.stat().st_size / 1e6
        ours = _ours(pcap, tmp / "bench.mcap")
        (tmp / "bench.mcap").unlink()
        thread = _ours(pcap, tmp / "bench-thread.mcap", "thread")
        (tmp / "bench-thread.mcap").unlink()
        theirs = _tshark(tshark, pcap, 4) if tshark else None
        fig: dict[str, object] = {
            "bench": "pcap", "lines": lines, "pcap_mb": round(size_mb, 1), "core": ours["core"],
            "seconds": round(ours["seconds"], 2), "cpu_s": round(ours["cpu_s"], 2),
            "mb_per_s": round(size_mb / ours["seconds"], 2), "lines_per_s": round(lines / ours["seconds"]),
            "peak_rss_mb": round(ours["rss_mb"], 1),
            "thread_writer_seconds": round(thread["seconds"], 2), "thread_writer_cpu_s": round(thread["cpu_s"], 2),
            "speedup_vs_thread_writer": round(thread["seconds"] / ours["seconds"], 3),
        }
        if theirs is not None:
            fig.update({
                "tshark_seconds": round(theirs["seconds"], 2), "tshark_cpu_s": round(theirs["cpu_s"], 2),
                "tshark_mb_per_s": round(size_mb / theirs["seconds"], 2),
                "ratio_vs_tshark": round(theirs["seconds"] / ours["seconds"], 3),
                "cpu_ratio_vs_tshark": round(theirs["cpu_s"] / ours["cpu_s"], 3),
            })
        else:
            fig["ratio_vs_tshark"] = None
            fig["note"] = "tshark not installed: no baseline"
        if scaled_from:
            fig["scaled_down_from"] = scaled_from
        fig["load_1min"] = round(os.getloadavg()[0], 1)
        print(json.dumps(fig))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
