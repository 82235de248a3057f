"""Benchmark: render the HTML report of a 1,000,000-line capture.

    .venv/bin/python bench/report.py [--lines N] [--keep DIR] [--browser]

Writes the capture with CaptureWriter (a busy session: Move/Response/Feedback/DelayedResponse on four
connections), then times `build_report_data` (the checker's one pass + the report's tables) and `render_report`
separately, and prints the HTML size. With --browser it also opens the file in /usr/bin/chromium and times until
the conversation view shows rows. Last line: {"bench": "report", "lines": ..., "seconds": ..., "html_mb": ...}.

Writing the corpus is set-up, not the measurement, and must finish on any machine: bench/writing.py keeps the
writer thread's backlog bounded, so closing the file only waits for that tail, never for a million queued
records; the figures say how long it took, at what rate and how much of it was waiting.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.append(str(Path(__file__).resolve().parents[1]))  # after site-packages: an installed analyzer wins

from analyzer import native
from analyzer.checks.run import tune_gc_for_batch
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.records import ClosedBy, ConnectionEvent, ConnectionEventKind, Direction, LineRecord
from analyzer.report import build_report_data, render_report
from analyzer.report.sample import CONTROLLER, T0, Step, big_script
from bench.writing import PacedWriter


def write_corpus(path: Path, script: list[Step], step_ns: int) -> float:
    """The capture `write_script` writes, at the pace the writer thread sustains; returns the time spent waiting."""
    w = PacedWriter(path, {"listen": "0.0.0.0:9000", "upstream": CONTROLLER})
    conns = sorted({c for c, _, _ in script})
    client = {c: f"10.0.0.{20 + c}:5{c:04d}" for c in conns}
    t = T0
    for c in conns:
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.OPEN, client[c], CONTROLLER))
    index: dict[tuple[int, str], int] = {}
    for c, d, text in script:
        t += step_ns
        index[(c, d)] = index.get((c, d), 0) + 1
        data = text.rstrip("\n").encode("latin-1")
        term = Terminator.LF if text.endswith("\n") else Terminator.CRLF
        w.submit(LineRecord(c, Direction(d), t, Line(index[(c, d)], data, term, oversize=len(data) >= 2048)))
    for c in conns:
        t += step_ns
        w.submit(ConnectionEvent(c, t, ConnectionEventKind.CLOSE, client[c], CONTROLLER, ClosedBy.CLIENT, "eof"))
    w.close()
    return w.waited


def open_in_browser(path: Path) -> float:
    from playwright.sync_api import sync_playwright

    args = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"]
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path="/usr/bin/chromium", args=args)
        page = b.new_page(viewport={"width": 1400, "height": 1000})
        t = time.perf_counter()
        page.goto(path.resolve().as_uri(), timeout=120_000)
        page.wait_for_function("document.querySelectorAll('#conv-view .cv-row').length > 0", timeout=120_000)
        took = time.perf_counter() - t
        b.close()
    return took


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--lines", type=int, default=1_000_000)
    ap.add_argument("--keep", type=Path, default=None, help="keep capture and report in this directory")
    ap.add_argument("--browser", action="store_true", help="also time opening the report in /usr/bin/chromium")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = a.keep or Path(tmp)
        d.mkdir(parents=True, exist_ok=True)
        cap, out = d / "bench.mcap", d / "bench.html"
        t = time.perf_counter()
        waited = write_corpus(cap, list(big_script(a.lines)), step_ns=1_000_000)
        t_write = time.perf_counter() - t
        t = time.perf_counter()
        tune_gc_for_batch()  # as the report command runs it
        data = build_report_data(str(cap))
        t_data = time.perf_counter() - t
        t = time.perf_counter()
        render_report(data, out)
        t_render = time.perf_counter() - t
        mb = out.stat().st_size / 1e6
        print(f"capture written in {t_write:.1f} s ({len(data.lines) / t_write:,.0f} lines/s; {waited:.1f} s of it "
              f"waiting for the writer thread), {cap.stat().st_size / 1e6:.1f} MB, {len(data.lines):,} lines, "
              f"{len(data.findings)} finding groups, {len(data.moves):,} moves")
        print(f"check + tables {t_data:.1f} s, render {t_render:.1f} s, html {mb:.1f} MB")
        if a.browser:
            print(f"opened in chromium until rows show: {open_in_browser(out):.1f} s")
        print(json.dumps({"bench": "report", "lines": len(data.lines), "seconds": round(t_data + t_render, 2),
                          "check_tables_s": round(t_data, 2), "render_s": round(t_render, 2), "html_mb": round(mb, 2),
                          "corpus_write_s": round(t_write, 1), "core": native.describe()}))


if __name__ == "__main__":
    main()
