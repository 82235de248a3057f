"""The proxy's taps, in one explicit list (as mitmproxy's addons): what a `record` run does with the traffic.

The proxy (analyzer/proxy/) forwards and calls taps; it knows neither MCAP nor rules. The taps are here:
`recorder` (every line and connection event to the capture), `joints` (polls the moving robots' joints on a
connection of its own, `--observe-joints`), `livecheck` (the rule checker in a child process, `--check`), and
the console the proxy package provides. Foxglove's live server (analyzer.foxglove.live) wraps the live checker.
"""

from __future__ import annotations

from analyzer.proxy.tap import Tap


def build_taps(recorder: Tap | None, console: Tap, live_checker: Tap | None = None,
               joints: Tap | None = None) -> list[Tap]:
    """The taps of a run, in call order: the recorder first (it sees every line before anything else can fail),
    the joint poller, the live checker (built by the command layer, on the run's console), then the console."""
    return [t for t in (recorder, joints, live_checker, console) if t is not None]
