"""Parse speed: the project's parser against plain yaml.load(line, CBaseLoader) on the same lines.

One command: `.venv/bin/python bench/parse.py [N]` (`RAPIDPLAN_PURE=1` for the pure-Python modules). Prints a table; the last line is one JSON object.
Both run on one core in this process; figures are medians of several rounds.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import yaml

sys.path.append(str(Path(__file__).resolve().parents[1]))  # after site-packages: an installed analyzer wins

from analyzer import native
from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import ParseError, Reply, Request
from analyzer.protocol.parse import _fix_colon_pairs, parse_reply, parse_request
from bench.corpus import mixed


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    lines = mixed(n)
    spec = load_spec(Path(sys.argv[2]) if len(sys.argv) > 2 else None)
    texts = [t for _, t in lines]

    def ours() -> list[object]:
        return [parse_request(text) if direction == "client" else parse_reply(text, spec) for direction, text in lines]

    def baseline() -> list[object]:
        return [yaml.load(t, Loader=yaml.CBaseLoader) for t in texts]

    # Timed as the checker uses a parser: streaming, each result dropped after use. Keeping 100k results alive
    # makes every garbage collection walk them, which costs whichever parser builds more containers (measured:
    # our ratio falls from ~4.3x to ~3.3x), and no consumer of ours keeps them.
    def ours_streaming() -> None:
        pr, pp = parse_request, parse_reply
        for direction, text in lines:
            pr(text) if direction == "client" else pp(text, spec)

    def baseline_streaming() -> None:
        load, loader = yaml.load, yaml.CBaseLoader
        for t in texts:
            load(t, Loader=loader)

    # Identical results: every YAML line reads to the same mapping as CBaseLoader gives.
    mine, base = ours(), baseline()
    mismatches = 0
    for (direction, text), m, b in zip(lines, mine, base, strict=True):
        if isinstance(m, ParseError):
            mismatches += 1
        elif direction == "client" and isinstance(m, Request):
            mismatches += (m.topic, m.type, m.id, m.data) != (b.get("topic"), b.get("type"), b.get("id"), b.get("data"))
        elif isinstance(m, Reply) and text.startswith("{"):
            fixed = _fix_colon_pairs(b)
            mismatches += m.topic != fixed["topic"] or (m.data or {}) != (fixed.get("data") or {})
    rounds = 5
    t_ours, t_base = [], []
    for _ in range(rounds):
        t0 = time.perf_counter()
        ours_streaming()
        t_ours.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        baseline_streaming()
        t_base.append(time.perf_counter() - t0)
    ours_lps = len(lines) / statistics.median(t_ours)
    base_lps = len(lines) / statistics.median(t_base)
    print(f"{'parser':<28}{'lines/s':>14}")
    print(f"{'rapidplan-analyzer':<28}{ours_lps:>14,.0f}")
    print(f"{'yaml CBaseLoader':<28}{base_lps:>14,.0f}")
    print(f"mismatches: {mismatches} of {len(lines)} lines; ratio {ours_lps / base_lps:.1f}x (median of {rounds})")
    print(json.dumps({"bench": "parse", "lines": len(lines), "lines_per_s": round(ours_lps),
                      "baseline_lines_per_s": round(base_lps), "ratio": round(ours_lps / base_lps, 2),
                      "mismatches": mismatches, "core": native.state}))


if __name__ == "__main__":
    main()
