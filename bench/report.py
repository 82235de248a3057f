"""Benchmark: render the HTML report of a 1,000,000-line capture.

    .venv/bin/python bench/report.py [--lines N] [--keep DIR] [--browser]

Writes the capture with CaptureWriter (a busy session: Move/Response/Feedback/DelayedResponse on four
connections), then times `build_report_data` (the checker's one pass + the report's tables) and `render_report`
separately, and prints the HTML size. With --browser it also opens the file in /usr/bin/chromium and times until
the conversation view shows rows. Last line: {"bench": "report", "lines": ..., "seconds": ..., "html_mb": ...}.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from analyzer.checks.run import tune_gc_for_batch
from analyzer.report import build_report_data, render_report
from analyzer.report.sample import big_script, write_script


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
        write_script(cap, list(big_script(a.lines)), step_ns=1_000_000)
        t_write = time.perf_counter() - t
        t = time.perf_counter()
        tune_gc_for_batch()  # as the report command runs it
        data = build_report_data(str(cap))
        t_data = time.perf_counter() - t
        t = time.perf_counter()
        render_report(data, out)
        t_render = time.perf_counter() - t
        mb = out.stat().st_size / 1e6
        print(f"capture written in {t_write:.1f} s ({cap.stat().st_size / 1e6:.1f} MB, {len(data.lines):,} lines, "
              f"{len(data.findings)} finding groups, {len(data.moves):,} moves)")
        print(f"check + tables {t_data:.1f} s, render {t_render:.1f} s, html {mb:.1f} MB")
        if a.browser:
            print(f"opened in chromium until rows show: {open_in_browser(out):.1f} s")
        print(json.dumps({"bench": "report", "lines": len(data.lines), "seconds": round(t_data + t_render, 2),
                          "html_mb": round(mb, 2)}))


if __name__ == "__main__":
    main()
