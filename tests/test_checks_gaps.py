"""Gaps never become findings: lines we did not see (a recorder or live-checker overflow, a pcap's missing
segments) suspend pairing on their connection until it resynchronises by id, or goes quiet."""

from __future__ import annotations

from analyzer.capture.records import Direction
from analyzer.checks import Checker
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script
from analyzer.protocol.spec import ApiSpec


def run(spec: ApiSpec, s: Script) -> list[Finding]:
    ch = Checker(spec)
    return ch.feed_all(s.records) + ch.finish()


def codes(found: list[Finding]) -> list[str]:
    return sorted(f.code for f in found)


def req(i: int, with_id: bool = True) -> str:
    return f"{{topic: GetMode, id: {i}}}" if with_id else "{topic: GetMode}"


def rep(i: int, with_id: bool = True) -> str:
    return (f"{{topic: GetMode, type: Response, id: {i}, data: {{mode: CONFIG}}}}" if with_id
            else "{topic: GetMode, type: Response, data: {mode: CONFIG}}")


def test_client_lines_lost_in_a_pipeline(spec: ApiSpec) -> None:
    s = Script().open(1)
    for i in range(1, 11):
        s.client(1, req(i))
    s.gap(1, Direction.CLIENT, lines=5)  # requests 11..15 not seen
    for i in range(16, 21):
        s.client(1, req(i))
    for i in range(1, 21):
        s.controller(1, rep(i))
    s.close(1)
    assert codes(run(spec, s)) == ["RP502"]  # the gap itself, nothing about pairing


def test_client_lines_lost_without_ids(spec: ApiSpec) -> None:
    s = Script().open(1)
    for _ in range(10):
        s.client(1, req(0, False))
    s.gap(1, Direction.CLIENT, lines=3)
    for _ in range(5):
        s.client(1, req(0, False))
    for _ in range(18):
        s.controller(1, rep(0, False))
    s.close(1)
    assert codes(run(spec, s)) == ["RP502"]


def test_gap_count_that_overestimates_requests(spec: ApiSpec) -> None:
    """A gap counts lines, and some lost lines may have been empty: fewer replies than the hole expects."""
    s = Script().open(1)
    for i in range(1, 4):
        s.client(1, req(i))
    s.gap(1, Direction.CLIENT, lines=6)  # only 2 of the 6 lost lines were requests
    for i in range(10, 14):
        s.client(1, req(i))
    for i in (1, 2, 3, 4, 5, 10, 11, 12, 13):
        s.controller(1, rep(i))
    s.close(1)
    assert codes(run(spec, s)) == ["RP502"]


def test_controller_lines_lost(spec: ApiSpec) -> None:
    s = Script().open(1)
    for i in range(1, 21):
        s.client(1, req(i))
    for i in range(1, 6):
        s.controller(1, rep(i))
    s.gap(1, Direction.CONTROLLER, lines=5)  # replies 6..10 not seen
    for i in range(11, 21):
        s.controller(1, rep(i))
    s.close(1, by="controller")
    assert codes(run(spec, s)) == ["RP502"]


def test_delayed_response_whose_response_was_in_the_gap(spec: ApiSpec) -> None:
    s = (Script().open(1).client(1, "{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}")
         .gap(1, Direction.CONTROLLER, lines=1)
         .controller(1, "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 7}}").close(1))
    assert codes(run(spec, s)) == ["RP502"]


def test_findings_come_back_after_resynchronising(spec: ApiSpec) -> None:
    s = Script().open(1)
    for i in range(1, 4):
        s.client(1, req(i))
    s.gap(1, Direction.CLIENT, lines=2)
    s.client(1, req(10))
    for i in (1, 2, 3, 4, 5, 10):
        s.controller(1, rep(i))
    # in step again (id 10 matched): a real unsolicited Response and a real missing one are reported
    s.controller(1, rep(99))
    s.client(1, req(11))
    s.close(1, by="controller")
    assert codes(run(spec, s)) == ["RP201", "RP202", "RP501", "RP502"]


def test_quiet_connection_resynchronises_without_ids(spec: ApiSpec) -> None:
    s = Script().open(1).client(1, req(0, False)).gap(1, Direction.CONTROLLER, lines=1)
    s.client(1, req(0, False), after=10.0)  # nothing pending for longer than the response timeout
    s.close(1, by="controller")
    assert codes(run(spec, s)) == ["RP201", "RP501", "RP502"]  # the request after the quiet spell is checked again
