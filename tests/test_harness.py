"""The test harness itself: expect() fails on anything unexpected, in order; the simulator driver frames both
directions as the recorder would."""

from __future__ import annotations

import pytest

from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord
from analyzer.protocol.spec import ApiSpec
from analyzer.sim.faults import Fault
from tests.harness import SimDriver, end, expect, finding, reply, run_checker, send

GET = "{topic: GetMode, id: 1}"
ANSWER = "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}"
WRONG_ID = "{topic: GetMode, type: Response, id: 2, data: {mode: CONFIG}}"


def test_a_clean_conversation_expects_nothing(spec: ApiSpec) -> None:
    pb = expect(spec, send(GET), reply(ANSWER))
    assert [type(r) for r in pb.records][-1] is ConnectionEvent  # ended: the client closed


def test_every_finding_must_be_expected_before_the_next_line(spec: ApiSpec) -> None:
    with pytest.raises(AssertionError, match=r"step 3: unexpected finding RP204"):
        expect(spec, send(GET), reply(WRONG_ID), send(GET))
    with pytest.raises(AssertionError, match=r"unexpected finding RP204"):
        expect(spec, send(GET), reply(WRONG_ID))  # nor left over at the end
    expect(spec, send(GET), reply(WRONG_ID), finding("RP204", direction="controller", id="1"))
    # what the end of the capture adds comes after end()
    expect(spec, send(GET), end(), finding("RP501"), finding("RP201", line=1, in_message="no Response"))


def test_a_finding_is_matched_in_order_and_by_its_fields(spec: ApiSpec) -> None:
    with pytest.raises(AssertionError, match=r"step 2: expected RP204, the checker found nothing"):
        expect(spec, send(GET), finding("RP204"), reply(WRONG_ID))
    with pytest.raises(AssertionError, match=r"expected RP204 line=7, got RP204 .*\(line 1\)"):
        expect(spec, send(GET), reply(WRONG_ID), finding("RP204", line=7))
    with pytest.raises(AssertionError, match=r"\(in_message "):
        expect(spec, send(GET), reply(WRONG_ID), finding("RP204", in_message="no such words"))


def test_with_the_simulator_each_reply_is_what_it_must_answer(spec: ApiSpec) -> None:
    expect(spec, send(GET), reply(ANSWER), sim=SimDriver())
    with pytest.raises(AssertionError, match=r"the simulator answered .*id: 1.*, expected .*id: 2"):
        expect(spec, send(GET), reply(WRONG_ID), sim=SimDriver())
    with pytest.raises(AssertionError, match=r"step 2: unexpected reply"):
        expect(spec, send(GET), send(GET), sim=SimDriver())
    with pytest.raises(AssertionError, match=r"said nothing more on connection 1"):
        expect(spec, send(GET), reply(ANSWER), reply(ANSWER), sim=SimDriver())
    # the fault profile's wrong id: the simulator says it, the checker names it
    expect(spec, send(GET), reply(WRONG_ID.replace("id: 2", "id: 1001")), finding("RP204"),
           sim=SimDriver([Fault.WRONG_ID]))


def test_sim_driver_records_both_directions_and_the_closes(spec: ApiSpec) -> None:
    d = SimDriver().open(1).send(1, "{topic: UserLog, data: {message: " + "x" * 2100 + "}}")
    kinds = [(r.direction, r.line.oversize) if isinstance(r, LineRecord) else r.kind for r in d.records]
    assert kinds == [ConnectionEventKind.OPEN, (Direction.CLIENT, True), ConnectionEventKind.CLOSE]
    assert [c.reason for c in d.closes] == ["request-too-long"]
    assert [f.code for f in run_checker(spec, d.records)] == ["RP102"]
