"""The live side of the one pairing: `LivePairing` feeds the checker as lines go out and come in."""

from __future__ import annotations

from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.conversation import LivePairing


def _reply(index: int, text: str) -> Line:
    return Line(index, text.encode(), Terminator.CRLF)


def test_live_pairing_settles_a_skipped_request_and_hears_an_announced_seq_early(spec: ApiSpec) -> None:
    live = LivePairing(spec)
    mode = live.sent(1, 1, b"{topic: GetMode, id: 1}\r\n", 0)
    project = live.sent(1, 2, b"{topic: GetLoadedProject, id: 2}\r\n", 1)
    live.received(1, _reply(1, "{topic: GetLoadedProject, type: Response, id: 2, data: {project_name: demo}}"), 2)
    # as `check` pairs it: the Response is GetLoadedProject's; GetMode is settled without one (no wait hangs on it)
    assert mode.response is None and mode.settled
    assert project.response is not None and project.settled and project.response_ns == 2

    move = live.sent(2, 1, b"{topic: Move, id: 3, data: {robot_name: robot1, target: home}}\r\n", 3)
    live.received(2, _reply(1, "{topic: Move, type: Response, id: 3, data: {seq: 7}}"), 4)
    assert move.announced and move.response_ns == 4 and not move.settled  # known before the DelayedResponse
    live.received(2, _reply(2, "{topic: Move, type: Feedback, id: 3, data: {seq: 7}}"), 5)
    live.received(2, _reply(3, "{topic: Move, type: DelayedResponse, id: 3, data: {seq: 7}}"), 6)
    assert move.settled and move.delayed is not None and move.delayed_ns == 6 and move.feedback_ns == [5]

    blank = live.sent(2, 2, b"\r\n", 7)
    assert not blank.answerable
