from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import ParseError, Reply, ReplyFormat, ReplyKind, Request
from analyzer.protocol.parse import parse_reply, parse_request
from analyzer.protocol.spec import ApiSpec

SPEC = load_spec()


def test_request_fields_stay_strings() -> None:
    req = parse_request("{topic: Move, id: 7, data: {robot_name: robot1, target: home, speed: 0.5}}")
    assert req == Request("Move", None, "7", {"robot_name": "robot1", "target": "home", "speed": "0.5"})


def test_request_extra_top_level_keys_are_kept_for_the_checker() -> None:
    req = parse_request("{topic: GetMode, dat: {x: 1}}")
    assert isinstance(req, Request) and req.extra_keys == ("dat",)


@pytest.mark.parametrize("line", ["topic: GetMode", "GetMode", "{topic: GetMode", "[1, 2]", "{a: &x 1, b: *x}"])
def test_not_a_request(line: str) -> None:
    assert isinstance(parse_request(line), ParseError)


@pytest.mark.parametrize(
    ("line", "kind", "code", "msg"),
    [
        ("{topic: ClearFaults,type: Response}", ReplyKind.RESPONSE, 0, None),
        ("{topic: ClearFaults,type: Response,error: {code:1004,msg:FAILED_TO_CLEAR_FAULTS}}",
         ReplyKind.RESPONSE, 1004, "FAILED_TO_CLEAR_FAULTS"),
        ("{topic: ClearFaults, type: Response, error: {code: 1004, msg: FAILED_TO_CLEAR_FAULTS}}",
         ReplyKind.RESPONSE, 1004, "FAILED_TO_CLEAR_FAULTS"),
        ("{topic: Move, type: DelayedResponse, id: 7, data: {seq: 12}}", ReplyKind.DELAYED, 0, None),
    ],
)
def test_yaml_replies(line: str, kind: ReplyKind, code: int, msg: str | None, spec: ApiSpec) -> None:
    reply = parse_reply(line, spec)
    assert isinstance(reply, Reply)
    assert (reply.kind, reply.code, reply.error_msg, reply.format) == (kind, code, msg, ReplyFormat.YAML)


def test_yaml_reply_seq_and_id() -> None:
    reply = parse_reply("{topic: Move, type: Response, id: 7, data: {seq: 12}}")
    assert isinstance(reply, Reply) and (reply.seq, reply.id) == (12, "7")


def test_csv_replies_resolve_suffixes(spec: ApiSpec) -> None:
    r = parse_reply("MoveResult,0,12", spec)
    assert isinstance(r, Reply) and (r.topic, r.kind, r.code, r.seq) == ("Move", ReplyKind.DELAYED, 0, 12)
    r = parse_reply("SetResponseType,0", spec)
    assert isinstance(r, Reply) and (r.topic, r.kind, r.format) == ("SetResponseType", ReplyKind.RESPONSE,
                                                                    ReplyFormat.CSV)
    r = parse_reply("CombinedMoveFeedback,0,3", spec)
    assert isinstance(r, Reply) and (r.topic, r.kind) == ("CombinedMove", ReplyKind.FEEDBACK)


@pytest.mark.parametrize("line", ["", "hello", "Move,abc", "{topic: Move, type: Banana}", "{type: Response}",
                                  "{topic: Move, type: Response, data: {seq: x}}", "<script>,1"])
def test_malformed_replies(line: str, spec: ApiSpec) -> None:
    r = parse_reply(line, spec)
    assert isinstance(r, ParseError) and r.rule == "malformed-response"


@pytest.mark.parametrize("line", ["Move,²,12", "MoveResult,0,²", "{topic: Move, type: Response, data: {seq: ²}}",
                                  "{topic: Move, type: Response, error: {code: ٣, msg: X}}", "Move,-²"])
def test_unicode_digits_are_not_numbers(line: str, spec: ApiSpec) -> None:
    """'²'.isdigit() is True but int('²') raises: a hostile controller must not crash the parser."""
    r = parse_reply(line, spec)
    assert isinstance(r, (Reply, ParseError))
    if isinstance(r, Reply):
        assert r.seq is None


@settings(max_examples=400, deadline=None)
@given(st.text(max_size=80))
def test_no_reply_text_raises(text: str) -> None:
    """Any text at all, Unicode included: a Reply or a ParseError, never an exception."""
    assert isinstance(parse_reply(text, SPEC), (Reply, ParseError))
    assert isinstance(parse_request(text), (Request, ParseError))
