"""Formation validation tables: request line -> (rule, key) violations, and whether the controller refuses it."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.protocol.framer import LineFramer
from analyzer.protocol.spec import ApiSpec
from analyzer.protocol.validate import check_line

CM = "{topic: CombinedMove, data: {robot_name: robot1, moves: %s}}"


@pytest.mark.parametrize(
    ("line", "violations", "rejected"),
    [
        # CombinedMove segments are Move data: Move's arguments, one_of and section-5 matrix apply to each.
        (CM % "[{target: pick}, {pose: [600, 0, 400, 180, 0, 90], move_type: direct}]", [], False),
        (CM % "[{target: pick}, {config: [0, 0, 0, 0, 0, 0], move_type: planning}]",
         [("unsupported-move-combination", "data.moves[1].config")], True),
        (CM % "[{target: pick, external_axes: {rail: 100}}]",
         [("unsupported-move-combination", "data.moves[0].target")], True),
        (CM % "[{target: pick, sped: 0.5}]", [("unknown-argument", "data.moves[0].sped")], False),
        (CM % "[{target: pick, pose: [1, 2, 3, 4, 5, 6]}]", [("invalid-argument-value", "data.moves[0].pose")], True),
        (CM % "[{speed: 0.5}]", [("missing-required-argument", "data.moves[0].target")], True),
        (CM % "[{target: pick, speed: 7}]", [("argument-out-of-range", "data.moves[0].speed")], True),
        (CM % "[{target: pick, collision_check: maybe}]", [("invalid-boolean", "data.moves[0].collision_check")],
         True),
        (CM % "pick", [("invalid-argument-value", "data.moves")], True),
        (CM % "[pick]", [("invalid-argument-value", "data.moves[0]")], True),
        # the same rules on a plain Move, for comparison
        ("{topic: Move, data: {robot_name: robot1, config: [0, 0, 0, 0, 0, 0], move_type: planning}}",
         [("unsupported-move-combination", "data.config")], True),
        ("{topic: Move, data: {robot_name: robot1, target: home, speed: 0.01}}", [], False),
    ],
)
def test_formation(spec: ApiSpec, line: str, violations: list[tuple[str, str]], rejected: bool) -> None:
    (framed,) = LineFramer().feed(line.encode() + b"\r\n")
    checked = check_line(framed, spec)
    assert [(v.rule, v.key) for v in checked.violations] == violations
    assert checked.rejected is rejected


def test_segments_are_coerced_with_moves_defaults(spec: ApiSpec) -> None:
    (framed,) = LineFramer().feed((CM % "[{target: pick, speed: 0.5}]").encode() + b"\r\n")
    (seg,) = check_line(framed, spec).args["moves"]
    assert seg["target"] == "pick" and seg["speed"] == 0.5 and seg["move_type"] == "roadmap"


def test_the_request_limit_comes_from_rules_not_the_framer(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Edit max_request_bytes in rules/ and the check follows, whatever limit recorded the capture's lines."""
    import yaml

    from analyzer.protocol.loader import API_FILE, CATALOG_FILE, load_spec
    from tests.conftest import ROOT

    api = yaml.safe_load((ROOT / "rules" / API_FILE).read_text())
    api["formation"]["max_request_bytes"]["value"] = 100
    (tmp_path / API_FILE).write_text(yaml.safe_dump(api))
    (tmp_path / CATALOG_FILE).write_text((ROOT / "rules" / CATALOG_FILE).read_text())
    small = load_spec(tmp_path)
    line = ("{topic: UserLog, data: {message: " + "x" * 120 + "}}").encode()
    (framed,) = LineFramer().feed(line + b"\r\n")  # framed with the default 2048: not flagged there
    assert not framed.oversize
    checked = check_line(framed, small)
    assert checked.dropped and [v.rule for v in checked.violations] == ["request-too-long"]


@settings(max_examples=500, deadline=None)
@given(st.binary(max_size=300) | st.text(max_size=120).map(lambda t: t.encode("utf-8", "replace")))
def test_no_client_line_raises(data: bytes) -> None:
    """Any bytes a client can send: violations or a clean request, never an exception."""
    from analyzer.protocol.loader import load_spec

    framer = LineFramer()
    for line in framer.feed(data.replace(b"\n", b"") + b"\r\n") + framer.close():
        check_line(line, load_spec())


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(["robot_name", "target", "speed", "moves", "pose", "config", "move_type"]),
                       st.one_of(st.text(max_size=8), st.lists(st.text(max_size=4), max_size=7)), max_size=5))
def test_no_move_data_raises(data: dict) -> None:  # type: ignore[type-arg]
    """Arbitrary (unicode) values in Move and CombinedMove data must give violations, not exceptions."""
    from analyzer.protocol.loader import load_spec
    from analyzer.protocol.messages import Request
    from analyzer.protocol.validate import validate_request

    spec = load_spec()
    validate_request(Request("Move", None, None, data), spec)
    validate_request(Request("CombinedMove", None, None, {"robot_name": "r", "moves": [data]}), spec)
