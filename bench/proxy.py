"""Proxy benchmark: added latency (vs direct and vs socat) and sustained recorded line rate, on loopback.

    .venv/bin/python bench/proxy.py [--quick]

Everything runs in separate processes as in a cell: an echo peer (asyncio Protocol), `socat` as the reference
forwarder, and the real `rapidplan-analyzer record --no-live` (recording and the live check on; once more with
the Foxglove view): the install's `record` when this runs with an installed package's Python (the JSON's `core`
says which core it had), else the checkout's. The client is this process.

Latency: requests of ~60 bytes, paced at 1,000/s, one at a time (send, wait for the echo). Per round we take p50
and p99 of the round trip for direct, socat and proxy; "added" = via - direct for the same percentile. Rounds
are interleaved and the medians over rounds reported (the machine is small and noisy).

Throughput: lines are sent in 5 ms batches at a target rate for a few seconds and echoed back; "lines/s" counts
lines through the proxy in both directions (each is a recorded line). A rate counts as sustained when every
byte comes back, the capture read back holds every line of both directions, there is no gap record, and the
recorder finishes within 3 s of SIGTERM (no backlog hidden in the queue). The rate search starts at 25,000
lines/s, goes down (halving, to 500) until a rate is sustained and up (doubling, to 400,000) while it is, so a
slow machine reports its real figure instead of 0; the highest sustained rate is reported.

The last line is JSON: p50/p99 added (proxy and socat), `socat_ratio` (p50 added / socat's), `p99_socat_ratio`
(p99 added / socat's p99 added), the same for the thread recorder (`thread_recorder_*`: the capture
written from a thread of the proxy's process, the baseline), `foxglove_*` (record with `--foxglove-ws` and the
demo cell: the live view serving the cell and the robots' motion), `normal_priority_*` (record's child processes
left at normal priority, RAPIDPLAN_CHILD_PRIORITY=normal: what their SCHED_IDLE buys), `lines_per_s` (highest sustained), `lost` (lines missing at that rate), and
`loop` (uvloop or asyncio, as `record` ran), and `idle_wakeups_per_s` (context switches per second of the
idle `record` and its children before any traffic, Linux only: what it costs a laptop to leave running).
"""

from __future__ import annotations

import contextlib
import importlib.util
import json
import os
import shutil
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Run with the Python of an install (`pip install .`, or `.venv-wheel/bin/python` after `make native`: the
# compiled core) it measures that install's `record`; otherwise the checkout's modules.
INSTALLED = importlib.util.find_spec("analyzer") is not None
sys.path.insert(0, str(ROOT))

from tests.processes import free_port, spawn, wait_listening  # noqa: E402

if INSTALLED:
    sys.path.remove(str(ROOT))  # `analyzer` (read back, and `record`'s core) from the install

ECHO = r"""
import asyncio, sys
class Echo(asyncio.Protocol):
    def connection_made(self, t): self.t = t
    def data_received(self, d): self.t.write(d)
    def eof_received(self): return False
async def main():
    srv = await asyncio.get_running_loop().create_server(Echo, "127.0.0.1", 0)
    print(srv.sockets[0].getsockname()[1], flush=True)
    await asyncio.Event().wait()
asyncio.run(main())
"""


def start_echo() -> tuple[subprocess.Popen[bytes], int]:
    proc = subprocess.Popen([sys.executable, "-c", ECHO], stdout=subprocess.PIPE)
    assert proc.stdout is not None
    return proc, int(proc.stdout.readline())


def start_record(up: int, out: Path, recorder: str = "", extra: tuple[str, ...] = (),
                 env: dict[str, str] | None = None) -> tuple[subprocess.Popen[bytes], int]:
    """`recorder`: "thread" writes the capture from a thread of the proxy's process (RAPIDPLAN_RECORDER), the
    way record did before the writer got a process of its own: the baseline the issue's change is measured by."""
    port = free_port()
    args = ("record", "--listen", f"127.0.0.1:{port}", "--upstream", f"127.0.0.1:{up}", "--no-live", "--out",
            str(out), *extra)
    env = {**(env or {}), **({"RAPIDPLAN_RECORDER": recorder} if recorder else {})}
    if INSTALLED:  # the install's own modules (spawn would put the checkout first; so would a checkout as cwd)
        proc = subprocess.Popen([sys.executable, "-m", "analyzer", *args], stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, env={**os.environ, **env}, cwd=out.parent)
    else:
        proc = spawn(*args, stdout=subprocess.DEVNULL, env=env or None)
    wait_listening(port, proc)
    return proc, port


def start_socat(up: int) -> tuple[subprocess.Popen[bytes], int]:
    port = free_port()
    proc = subprocess.Popen(["socat", f"TCP-LISTEN:{port},bind=127.0.0.1,reuseaddr,fork,nodelay",
                             f"TCP:127.0.0.1:{up},nodelay"], stderr=subprocess.DEVNULL)
    wait_listening(port, proc)
    return proc, port


def rtts(port: int, n: int, rate: float) -> list[float]:
    s = socket.create_connection(("127.0.0.1", port))
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    req = b"{topic: Move, id: %d, data: {robot_name: r1, target: home, speed: 0.5}}\r\n"
    out = []
    for i in range(50):  # warm-up
        m = req % i
        s.sendall(m)
        s.recv(4096)
    period = 1.0 / rate
    t_next = time.perf_counter()
    for i in range(n):
        m = req % i
        while True:
            now = time.perf_counter()
            if now >= t_next:
                break
            if t_next - now > 0.0003:
                time.sleep(t_next - now - 0.0002)
        t0 = time.perf_counter()
        s.sendall(m)
        got = 0
        while got < len(m):
            got += len(s.recv(4096))
        out.append((time.perf_counter() - t0) * 1000)
        t_next += period
    s.close()
    return out


def wakeups_per_s(pid: int, seconds: float = 3.0) -> float | None:
    """Context switches per second of a process, its threads and its children (Linux /proc; None elsewhere): how
    often an idle `record` wakes the machine."""
    def count() -> int:
        n = 0
        pids = [pid]
        with contextlib.suppress(OSError):
            for task in os.listdir(f"/proc/{pid}/task"):
                with open(f"/proc/{pid}/task/{task}/children") as f:
                    pids += [int(c) for c in f.read().split()]
        for p in pids:
            with contextlib.suppress(OSError):
                for task in os.listdir(f"/proc/{p}/task"):
                    with open(f"/proc/{p}/task/{task}/status") as f:
                        n += sum(int(line.split()[1]) for line in f if "ctxt_switches:" in line)
        return n

    if not os.path.isdir(f"/proc/{pid}/task"):
        return None
    a = count()
    time.sleep(seconds)
    return round((count() - a) / seconds, 1)


def pct(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(q * len(xs)))]


def throughput_trial(echo_port: int, rate: int, seconds: float, tmp: Path) -> tuple[bool, float, int, str]:
    """Returns (sustained, achieved lines/s both directions, lines lost, note)."""
    from analyzer.capture import Direction, GapRecord, LineRecord, ReadReport, read_records

    out = tmp / f"tp-{rate}.mcap"
    proc, port = start_record(echo_port, out)
    s = socket.create_connection(("127.0.0.1", port))
    s.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    line = b"{topic: GetRobotPose, id: 12345, data: {robot_name: robot1}}\r\n"  # 63 bytes
    interval = 0.005
    per_batch = max(1, round(rate / 2 * interval))  # rate counts both directions: rate/2 requests
    batch = line * per_batch
    n_batches = int(seconds / interval)
    expected = len(batch) * n_batches
    received = [0]

    def reader() -> None:
        while received[0] < expected:
            data = s.recv(1 << 20)
            if not data:
                break
            received[0] += len(data)

    t = threading.Thread(target=reader)
    t.start()
    t0 = time.perf_counter()
    t_next = t0
    for _ in range(n_batches):
        s.sendall(batch)
        t_next += interval
        d = t_next - time.perf_counter()
        if d > 0:
            time.sleep(d)
    t.join(30)
    elapsed = time.perf_counter() - t0
    s.close()
    time.sleep(0.1)
    t_stop = time.perf_counter()
    proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(30)
    except subprocess.TimeoutExpired:
        proc.kill()
    stop_s = time.perf_counter() - t_stop
    sent_lines = per_batch * n_batches
    counts = {d: 0 for d in Direction}
    gaps = 0
    report = ReadReport()
    for r in read_records([out], report):
        if type(r) is LineRecord and r.connection == 2:
            counts[r.direction] += 1
        elif isinstance(r, GapRecord):
            gaps += 1
    lost = 2 * sent_lines - counts[Direction.CLIENT] - counts[Direction.CONTROLLER]
    achieved = 2 * sent_lines / elapsed
    ok = (received[0] == expected and lost == 0 and gaps == 0 and not report.incomplete and stop_s < 3.0
          and elapsed < seconds * 1.15)
    note = f"elapsed {elapsed:.2f}s stop {stop_s:.2f}s gaps {gaps} echoed {received[0] == expected}"
    out.unlink(missing_ok=True)
    return ok, achieved, max(lost, 0), note


def main() -> None:
    quick = "--quick" in sys.argv
    if shutil.which("socat") is None:
        sys.exit("bench/proxy.py: socat is not installed (apt-get install -y socat)")
    tmp = Path(tempfile.mkdtemp(prefix="bench-proxy-"))
    echo, echo_port = start_echo()
    rec, rec_port = start_record(echo_port, tmp / "lat.mcap")
    rec_thread, rec_thread_port = start_record(echo_port, tmp / "lat-thread.mcap", "thread")
    from analyzer.cell.cell import demo_cell_path

    rec_fox, rec_fox_port = start_record(echo_port, tmp / "lat-fox.mcap", extra=(
        "--foxglove-ws", f"127.0.0.1:{free_port()}", "--cell", str(demo_cell_path())))
    rec_normal, rec_normal_port = start_record(echo_port, tmp / "lat-normal.mcap",
                                               env={"RAPIDPLAN_CHILD_PRIORITY": "normal"})
    socat, socat_port = start_socat(echo_port)
    idle = wakeups_per_s(rec.pid)  # before any traffic: the record under test and its children, idle
    print(f"idle record: {idle} wake-ups/s (its threads and child processes)")
    rounds = 3 if quick else 5
    n = 1000 if quick else 2000
    res: dict[str, list[tuple[float, float]]] = {"direct": [], "socat": [], "proxy": [], "thread": [], "foxglove": [],
                                              "normal": []}
    try:
        for _ in range(rounds):
            for name, port in (("direct", echo_port), ("socat", socat_port), ("proxy", rec_port),
                               ("thread", rec_thread_port), ("foxglove", rec_fox_port),
                               ("normal", rec_normal_port)):
                xs = rtts(port, n, 1000.0)
                res[name].append((pct(xs, 0.5), pct(xs, 0.99)))
    finally:
        for r in (rec, rec_thread, rec_fox, rec_normal):
            r.send_signal(signal.SIGTERM)
            r.wait(30)
        socat.terminate()
    added: dict[str, tuple[float, float]] = {}
    print(f"latency at 1,000 req/s, {rounds} rounds x {n} requests, medians over rounds (ms)")
    print(f"{'path':8} {'p50 rtt':>9} {'p99 rtt':>9} {'p50 added':>10} {'p99 added':>10}")
    for name in ("direct", "socat", "proxy", "thread", "foxglove", "normal"):
        p50s = [r[0] for r in res[name]]
        p99s = [r[1] for r in res[name]]
        a50 = statistics.median(r[0] - d[0] for r, d in zip(res[name], res["direct"], strict=True))
        a99 = statistics.median(r[1] - d[1] for r, d in zip(res[name], res["direct"], strict=True))
        added[name] = (a50, a99)
        rounds99 = " ".join(f"{r[1] - d[1]:.3f}" for r, d in zip(res[name], res["direct"], strict=True))
        print(f"{name:8} {statistics.median(p50s):9.3f} {statistics.median(p99s):9.3f} {a50:10.3f} {a99:10.3f}"
              f"   p99 added by round: {rounds99}")

    if added["socat"][1] < added["socat"][0]:
        print("note: socat's p99 added is below its p50 added: the direct path's p99 was the noisier one in these "
              "rounds, and the p99 ratios below divide by noise")
    print("\nrecorded throughput (lines/s through the proxy, both directions, recording on)")
    best = 0.0
    lost_at_best = 0
    lost_first = None
    seconds = 2.0 if quick else 4.0

    def trial(rate: int) -> bool:
        nonlocal best, lost_at_best, lost_first
        ok, achieved, lost, note = throughput_trial(echo_port, rate, seconds, tmp)
        print(f"  target {rate:>7,}  achieved {achieved:>9,.0f}  lost {lost:>6}  {'OK' if ok else 'FAIL'}  {note}")
        if lost_first is None:
            lost_first = lost
        if ok and achieved > best:
            best, lost_at_best = achieved, lost
        return ok

    rate = 25_000
    if trial(rate):
        while rate < 400_000:
            rate *= 2
            if not trial(rate):
                break
    else:
        while rate > 500:
            rate //= 2
            if trial(rate):
                break
    echo.terminate()
    shutil.rmtree(tmp, ignore_errors=True)
    p50, p99 = added["proxy"]
    s50, s99 = added["socat"]
    t50, t99 = added["thread"]
    f50, f99 = added["foxglove"]
    n50, n99 = added["normal"]
    print(json.dumps({
        "bench": "proxy",
        "p50_added_ms": round(p50, 4),
        "p99_added_ms": round(p99, 4),
        "socat_p50_added_ms": round(s50, 4),
        "socat_p99_added_ms": round(s99, 4),
        "socat_ratio": round(p50 / s50, 3) if s50 > 0 else None,
        "p99_socat_ratio": round(p99 / s99, 3) if s99 > 0 else None,
        "thread_recorder_p50_added_ms": round(t50, 4),
        "thread_recorder_p99_added_ms": round(t99, 4),
        "thread_recorder_p99_socat_ratio": round(t99 / s99, 3) if s99 > 0 else None,
        "foxglove_p50_added_ms": round(f50, 4),
        "foxglove_p99_added_ms": round(f99, 4),
        "foxglove_socat_ratio": round(f50 / s50, 3) if s50 > 0 else None,
        "normal_priority_p50_added_ms": round(n50, 4),
        "normal_priority_p99_added_ms": round(n99, 4),
        "idle_wakeups_per_s": idle,
        "lines_per_s": round(best),
        "lost": lost_at_best if best else (lost_first or 0),
        "loop": "asyncio" if os.environ.get("RAPIDPLAN_ASYNCIO") == "1" or not _has_uvloop() else "uvloop",
        "core": _core(),
    }))


def _core() -> str:
    """The core `record` ran with: this Python's analyzer, as the record processes import it."""
    from analyzer import native
    from analyzer.protocol import framer

    return "compiled" if native.is_compiled(framer) else "pure"


def _has_uvloop() -> bool:
    try:
        import uvloop  # noqa: F401
    except ImportError:
        return False
    return True


if __name__ == "__main__":
    main()
