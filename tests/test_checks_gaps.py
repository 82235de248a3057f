"""Gaps never become findings: lines we did not see (a recorder or live-checker overflow, a pcap's missing
segments) suspend pairing on their connection until it resynchronises by id, or goes quiet."""

from __future__ import annotations

from analyzer.checks import Checker
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script
from analyzer.protocol.records import Direction
from analyzer.protocol.spec import ApiSpec
from tests.harness import run_checker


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
    assert codes(run_checker(spec, s)) == ["RP502"]  # the gap itself, nothing about pairing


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
    assert codes(run_checker(spec, s)) == ["RP502"]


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
    assert codes(run_checker(spec, s)) == ["RP502"]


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
    assert codes(run_checker(spec, s)) == ["RP502"]


def test_delayed_response_whose_response_was_in_the_gap(spec: ApiSpec) -> None:
    s = (Script().open(1).client(1, "{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}")
         .gap(1, Direction.CONTROLLER, lines=1)
         .controller(1, "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 7}}").close(1))
    assert codes(run_checker(spec, s)) == ["RP502"]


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
    assert codes(run_checker(spec, s)) == ["RP201", "RP202", "RP501", "RP502"]


def test_quiet_connection_resynchronises_without_ids(spec: ApiSpec) -> None:
    s = Script().open(1).client(1, req(0, False)).gap(1, Direction.CONTROLLER, lines=1)
    s.client(1, req(0, False), after=10.0)  # nothing pending for longer than the response timeout
    s.close(1, by="controller")
    assert codes(run_checker(spec, s)) == ["RP201", "RP501", "RP502"]  # the request after the quiet spell is checked again


# ------------------------------------------------------------------------------------------------ RP218


def _ip_default(spec: ApiSpec, meta: dict[str, str] | None, second_ip: str, set_default: bool = True,
                reconnect_gap: bool = False) -> list[str]:
    flag = ", set_ip_default: true" if set_default else ""
    s = (Script().open(1, "10.0.0.5:40000")
         .client(1, f"{{topic: SetResponseType, id: 1, data: {{response_type: csv{flag}}}}}")
         .controller(1, "SetResponseType,0"))
    if reconnect_gap:
        s.close(1)
    s.open(2, f"{second_ip}:40001").client(2, "{topic: GetMode, id: 2}").controller(2, "GetMode,0,CONFIG")
    ch = Checker(spec)
    if meta is not None:
        ch.describe_capture(meta)
    out = ch.feed_all(s.records) + ch.finish()
    return [f.message for f in out if f.code == "RP218"]


def test_rp218_names_the_other_client(spec: ApiSpec) -> None:
    """Probe 1: client A's set_ip_default reaches client B through the proxy's one address."""
    shared = {"listen": "0.0.0.0:9999", "upstream": "10.0.0.2:9999", "client_source": "shared"}
    (msg,) = _ip_default(spec, shared, "10.0.0.9")
    assert "10.0.0.9:40001" in msg and "10.0.0.5:40000" in msg and "--per-client-source" in msg
    assert _ip_default(spec, shared, "10.0.0.5") == []  # the same address: what the client asked for
    assert _ip_default(spec, shared, "10.0.0.9", set_default=False) == []
    assert _ip_default(spec, shared, "10.0.0.9", reconnect_gap=True) == []  # every connection closed: lapsed
    per_client = {**shared, "client_source": "per-client"}
    assert _ip_default(spec, per_client, "10.0.0.9") == []  # the controller saw each client's own address
    assert _ip_default(spec, {"listen": "0.0.0.0:9999", "upstream": "x:1"}, "10.0.0.9")  # older record capture


def test_through_the_proxy_the_leaked_format_is_expected_not_blamed(spec: ApiSpec) -> None:
    """Client B really gets CSV through the proxy after A's set_ip_default: that is no RP209 against the
    controller (RP218 says why)."""
    s = (Script().open(1, "10.0.0.5:40000")
         .client(1, "{topic: SetResponseType, id: 1, data: {response_type: csv, set_ip_default: true}}")
         .controller(1, "SetResponseType,0")
         .open(2, "10.0.0.9:40001").client(2, "{topic: GetMode, id: 2}").controller(2, "GetMode,0,CONFIG"))
    ch = Checker(spec)
    ch.describe_capture({"listen": "0.0.0.0:9999", "upstream": "10.0.0.2:9999", "client_source": "shared"})
    found = ch.feed_all(s.records) + ch.finish()
    assert [f.code for f in found if f.severity.label != "info"] == ["RP218"]


def test_both_directions_lost_in_a_pipeline(spec: ApiSpec) -> None:
    """The live checker skips lines of both directions at once when behind: a hole's count of lost requests is
    then no count of the replies to come. Pairing waits for an id instead (the 60,000-request probe)."""
    s = Script().open(1)
    for i in range(1, 11):
        s.client(1, req(i))
    for i in range(1, 4):
        s.controller(1, rep(i))
    s.gap(1, Direction.CLIENT, lines=5)  # requests 11..15 not seen
    s.gap(1, Direction.CONTROLLER, lines=4)  # replies 4..7 not seen
    for i in range(16, 31):
        s.client(1, req(i))
    for i in list(range(8, 16)) + list(range(16, 31)):
        s.controller(1, rep(i))
    s.gap(1, Direction.CLIENT, lines=3)  # a second gap later on: 31..33
    for i in range(34, 40):
        s.client(1, req(i))
    for i in range(31, 40):
        s.controller(1, rep(i))
    s.close(1)
    assert codes(run_checker(spec, s)) == ["RP502", "RP502", "RP502"]


def test_a_hole_in_a_stream_is_said_in_bytes_not_as_lost_lines(spec: ApiSpec) -> None:
    s = Script().open(1).client(1, req(1)).controller(1, rep(1))
    s.gap(1, Direction.CLIENT, lines=0, nbytes=40)
    gap = [f for f in run_checker(spec, s.close(1)) if f.code == "RP502"]
    assert len(gap) == 1 and "lacks 40 bytes of the client stream of connection 1" in gap[0].message
    assert "lost 0" not in gap[0].message
