"""End-to-end speed of `check`: capture paths -> findings, against a naive mcap + yaml.CBaseLoader baseline.

One command: `python bench/check.py [LINES] [--rounds R]` (default 1,000,000 lines, 3 rounds) with the Python of
an install of the package:
`pip install .` (or `make native`, then `.venv-wheel/bin/python`) has the compiled core where a C compiler is
present, and `RAPIDPLAN_PURE=1` times its pure-Python modules; the JSON's `core` says which ran. It writes a
synthetic capture with the real CaptureWriter (a realistic mix on 4 connections: moves with seq, Feedback and
DelayedResponse, joint and mode queries, one connection in CSV, a few formation mistakes and failed requests),
then times, each in a fresh process so peak memory is its own:
- ours: `check_capture` as `check --format json` runs it (reader, check_line / parse_reply, reply lifecycle,
  every rule); and again with the Session tables that `--format text` and the report add
- baseline: `mcap.reader` over every message + `json.loads` + `yaml.load(text, CBaseLoader)`, nothing else.
Ours and the baseline run alternately, R times each: this machine's speed drifts by tens of percent within a
minute, so the ratio is the median of each round's ratio (a round: ours, then the baseline, back to back), and
the lines/s are medians too. The last line is one JSON object.
"""

from __future__ import annotations

import json
import random
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.append(str(ROOT))  # after site-packages: an installed analyzer wins; else the checkout's (pure) modules



def generate(path: Path, n_lines: int, seed: int = 7) -> None:
    from analyzer.protocol.framer import Line, Terminator
    from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord
    from bench.corpus import exchange
    from bench.writing import PacedWriter

    rng = random.Random(seed)
    w = PacedWriter(path, {"listen": "bench", "upstream": "bench"}, foxglove_log=False)
    t = 1_700_000_000_000_000_000
    conns = 4
    idx = {(c, d): 0 for c in range(1, conns + 1) for d in Direction}
    seq = 0
    lines = 0

    def put(c: int, d: Direction, text: str, term: Terminator = Terminator.CRLF) -> None:
        nonlocal t, lines
        idx[(c, d)] += 1
        t += rng.randint(200_000, 3_000_000)
        w.submit(LineRecord(c, d, t, Line(idx[(c, d)], text.encode(), term)))
        lines += 1

    for c in range(1, conns + 1):
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.OPEN, f"10.0.0.{c}:5000", "10.0.0.100:9999"))
    csv_conn = 4
    put(csv_conn, Direction.CLIENT, "{topic: SetResponseType, data: {response_type: csv}}")
    put(csv_conn, Direction.CONTROLLER, "SetResponseType,0")
    i = 0
    while lines < n_lines:
        c = rng.randint(1, conns)
        csv = c == csv_conn
        robot = f"robot{rng.randint(1, 2)}"
        i += 1
        seq = exchange(put, rng, c, csv, robot, i, seq)
    for c in range(1, conns + 1):
        t += 1000
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.CLOSE, f"10.0.0.{c}:5000", "10.0.0.100:9999", None, "eof"))
    w.close()


def measure(which: str, path: Path) -> None:
    t0 = time.perf_counter()
    if which in ("ours", "ours-text"):
        from analyzer.checks.run import check_capture, tune_gc_for_batch
        from analyzer.protocol.loader import load_spec

        tune_gc_for_batch()  # as the check command runs it

        # "ours" is what `check --format json|junit|sarif` runs (CI); "ours-text" adds the Session tables
        # that the text format and the HTML report need.
        from analyzer import native

        r = check_capture([path], load_spec(), session=which == "ours-text")
        lines = r.lines
        extra = {"findings": r.groups.total, "groups": len(r.groups), "core": native.state,
                 "analyzer": str(Path(native.__file__).parent),
                 "counts": {k.label: v for k, v in r.counts().items()}}
    else:
        import yaml
        from mcap.reader import make_reader

        lines = 0
        with path.open("rb") as fh:
            for _schema, channel, message in make_reader(fh).iter_messages():
                if channel.topic != "/rapidplan/lines":
                    continue
                text = json.loads(message.data)["text"]
                yaml.load(text, Loader=yaml.CBaseLoader)
                lines += 1
        extra = {}
    dt = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"seconds": dt, "lines": lines, "rss_mb": rss, **extra}))


def _child(which: str, path: Path) -> dict:
    out = subprocess.run([sys.executable, __file__, "--measure", which, str(path)], capture_output=True, text=True,
                         check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--measure":
        measure(sys.argv[2], Path(sys.argv[3]))
        return
    args = sys.argv[1:]
    rounds = 3
    if "--rounds" in args:
        i = args.index("--rounds")
        rounds = max(1, int(args[i + 1]))
        del args[i:i + 2]
    n = int(args[0]) if args else 1_000_000
    path = Path("/tmp") / f"rapidplan-bench-check-{n}.mcap"
    if not path.exists():
        t0 = time.perf_counter()
        generate(path, n)
        print(f"generated {path} ({path.stat().st_size / 1e6:.1f} MB) in {time.perf_counter() - t0:.1f} s")
    pairs = [(_child("ours", path), _child("baseline", path)) for _ in range(rounds)]
    ratios = sorted((b["seconds"] / o["seconds"]) for o, b in pairs)
    ours = sorted((o for o, _ in pairs), key=lambda r: r["seconds"])[rounds // 2]  # the median run
    base = sorted((b for _, b in pairs), key=lambda r: r["seconds"])[rounds // 2]
    text = _child("ours-text", path)
    lps = ours["lines"] / ours["seconds"]
    blps = base["lines"] / base["seconds"]
    tlps = text["lines"] / text["seconds"]
    ratio = statistics.median(ratios)
    print(f"core: {ours['core']} from {ours['analyzer']} (RAPIDPLAN_PURE=1 times the pure-Python modules)")
    print(f"ours:     {ours['lines']:>9,} lines in {ours['seconds']:.2f} s = {lps:>9,.0f} lines/s, "
          f"peak {ours['rss_mb']:.0f} MB; {ours['findings']} findings in {ours['groups']} groups {ours['counts']}")
    print(f"  +tables {text['lines']:>9,} lines in {text['seconds']:.2f} s = {tlps:>9,.0f} lines/s, "
          f"peak {text['rss_mb']:.0f} MB (check --format text, report)")
    print(f"baseline: {base['lines']:>9,} lines in {base['seconds']:.2f} s = {blps:>9,.0f} lines/s, "
          f"peak {base['rss_mb']:.0f} MB")
    print(f"ratio per round (ours / baseline, run back to back): {', '.join(f'{r:.2f}' for r in ratios)}")
    print(json.dumps({"bench": "check", "lines": ours["lines"], "lines_per_s": round(lps),
                      "baseline_lines_per_s": round(blps), "ratio": round(ratio, 2), "rounds": rounds,
                      "peak_rss_mb": round(ours["rss_mb"]), "with_tables_lines_per_s": round(tlps),
                      "with_tables_peak_rss_mb": round(text["rss_mb"]), "core": ours["core"]}))


if __name__ == "__main__":
    main()
