"""The diff, sans-IO: tables of (old conversation, new conversation) -> differences; then the `diff` command."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.cli import app
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord, Record
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.conversation import Conversation, pair_records
from analyzer.replay.diff import (
    DiffConfig,
    DiffKind,
    config_from_options,
    diff_conversations,
    format_text,
    match_connections,
)

MS = 1_000_000

# one conversation: (connection, "c" | "s", time in ms, line)
Script = list[tuple[int, str, float, str]]

BASE: Script = [
    (1, "c", 0, "{topic: GetMode, id: 1}"),
    (1, "s", 1, "{topic: GetMode, type: Response, id: 1, data: {mode: OPERATION}}"),
    (1, "c", 2, "{topic: Move, id: 2, data: {robot_name: robot1, target: home}}"),
    (1, "s", 3, "{topic: Move, type: Response, id: 2, data: {seq: 7}}"),
    (1, "s", 50, "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 7}}"),
    (1, "c", 60, "{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}"),
    (1, "s", 61, "{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [0.5, -20, 0, 0, 90, 0]}}"),
    (2, "c", 70, "{topic: SetResponseType, data: {response_type: csv}}"),
    (2, "s", 71, "SetResponseType,0"),
    (2, "c", 72, "{topic: GetJointConfiguration, data: {robot_name: robot1}}"),
    (2, "s", 73, "GetJointConfiguration,0,0.5,-20,0,0,90,0"),
]


def records(script: Script) -> list[Record]:
    out: list[Record] = []
    index: dict[tuple[int, str], int] = {}
    for conn in sorted({c for c, *_ in script}):
        out.append(ConnectionEvent(conn, 0, ConnectionEventKind.OPEN, "c", "u"))
    for conn, d, t, text in script:
        i = index[(conn, d)] = index.get((conn, d), 0) + 1
        out.append(LineRecord(conn, Direction.CLIENT if d == "c" else Direction.CONTROLLER, int(t * MS),
                              Line(i, text.encode(), Terminator.CRLF)))
    return out


def conv(script: Script, spec: ApiSpec) -> Conversation:
    return pair_records(records(script), spec)


def replaced(script: Script, old: str, new: str | None, t: float | None = None) -> Script:
    out: Script = []
    for conn, d, tt, text in script:
        if text == old:
            if new is None:
                continue
            out.append((conn, d, tt if t is None else t, new))
        else:
            out.append((conn, d, tt, text))
    return out


def diff(old: Script, new: Script, spec: ApiSpec, config: DiffConfig | None = None) -> list[tuple[str, str | None]]:
    r = diff_conversations(conv(old, spec), conv(new, spec), spec, config)
    return [(x.kind.value, x.key) for x in r.differences]


def test_identical_runs_do_not_differ(spec: ApiSpec) -> None:
    assert diff(BASE, BASE, spec) == []


def test_seq_values_never_differ(spec: ApiSpec) -> None:
    new = replaced(BASE, "{topic: Move, type: Response, id: 2, data: {seq: 7}}",
                   "{topic: Move, type: Response, id: 2, data: {seq: 4012}}")
    new = replaced(new, "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 7}}",
                   "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 4012}}")
    assert diff(BASE, new, spec) == []


J_OLD = "{topic: GetJointConfiguration, type: Response, id: 3, data: {joints: [0.5, -20, 0, 0, 90, 0]}}"
CSV_OLD = "GetJointConfiguration,0,0.5,-20,0,0,90,0"


@pytest.mark.parametrize(
    ("old", "new", "config", "expected"),
    [
        # joints within the default 1e-4 tolerance, then beyond it, then within a configured one
        (J_OLD, J_OLD.replace("0.5,", "0.50004,"), None, []),
        (J_OLD, J_OLD.replace("0.5,", "0.6,"), None, [("data-value", "joints[0]")]),
        (J_OLD, J_OLD.replace("0.5,", "0.6,"), config_from_options(["joints=0.2"]), []),
        (J_OLD, J_OLD.replace("[0.5, -20, 0, 0, 90, 0]", "[0.5, -20, 0, 0, 90]"), None, [("data-value", "joints")]),
        (J_OLD, J_OLD.replace("joints", "q"), None, [("data-keys", None)]),
        (J_OLD, "{topic: GetJointConfiguration, type: Response, id: 3, error: {code: 2101, msg: NO_PROJECT_LOADED}}",
         None, [("code", None), ("data-keys", None)]),
        (J_OLD, J_OLD.replace("id: 3", "id: 1003"), None, [("id", "id")]),
        (J_OLD, None, None, [("response", None)]),
        (CSV_OLD, "GetJointConfiguration,0,0.5,-20,0,0,90,0,7", None,
         [("csv-fields", None), ("data-value", "joints")]),  # the spec names the CSV fields `joints*`
        (CSV_OLD, "{topic: GetJointConfiguration, type: Response, data: {joints: [0.5, -20, 0, 0, 90, 0]}}", None,
         [("format", None)]),
        (CSV_OLD, "GetJointConfiguration,0,0.5,-20,0,0,90.5,0", None, [("data-value", "joints[4]")]),
    ],
)
def test_reply_differences(spec: ApiSpec, old: str, new: str | None, config: DiffConfig | None,
                           expected: list[tuple[str, str | None]]) -> None:
    assert diff(BASE, replaced(BASE, old, new), spec, config) == expected


def test_error_message_with_the_same_code(spec: ApiSpec) -> None:
    a = replaced(BASE, J_OLD, "{topic: GetJointConfiguration, type: Response, id: 3, error: {code: 1004, msg: A}}")
    b = replaced(BASE, J_OLD, "{topic: GetJointConfiguration, type: Response, id: 3, error: {code: 1004, msg: B}}")
    assert diff(a, b, spec) == [("error", None)]


def test_code_difference_names_the_errors(spec: ApiSpec) -> None:
    new = replaced(BASE, J_OLD, "{topic: GetJointConfiguration, type: Response, id: 3, error: {code: 2101}}")
    r = diff_conversations(conv(BASE, spec), conv(new, spec), spec)
    code = next(x for x in r.differences if x.kind is DiffKind.CODE)
    assert (code.old, code.new) == ("0", "2101 (NO_PROJECT_LOADED)")


def test_seq_announced_or_not_and_missing_delayed(spec: ApiSpec) -> None:
    new = replaced(BASE, "{topic: Move, type: Response, id: 2, data: {seq: 7}}",
                   "{topic: Move, type: Response, id: 2, error: {code: 2001}}")
    new = replaced(new, "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 7}}", None)
    assert diff(BASE, new, spec) == [("code", None), ("seq", "seq"), ("response", None)]
    only_delayed = replaced(BASE, "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 7}}", None)
    r = diff_conversations(conv(BASE, spec), conv(only_delayed, spec), spec)
    assert [(x.kind, x.reply, x.old, x.new) for x in r.differences] == [
        (DiffKind.RESPONSE, "delayed", "present", "missing")]


def test_feedback_count(spec: ApiSpec) -> None:
    fb = (1, "s", 20, "{topic: Move, type: Feedback, id: 2, data: {seq: 7, segment: 0}}")
    with_fb = sorted([*BASE, fb], key=lambda r: r[2])
    assert diff(BASE, with_fb, spec) == [("feedback", None)]
    assert diff(BASE, with_fb, spec, DiffConfig(feedback_tol=1)) == []


@pytest.mark.parametrize(
    ("new_ms", "differs"),
    [(2.0, False), (40.0, False), (100.0, True)],  # 1 ms originally: floor 50 ms, factor 3
)
def test_latency_beyond_factor_and_floor(spec: ApiSpec, new_ms: float, differs: bool) -> None:
    new = replaced(BASE, CSV_OLD, CSV_OLD, t=72 + new_ms)  # the last reply of the session, sent later
    assert (diff(BASE, new, spec) == [("latency", None)]) is differs


def test_not_sent_requests_and_missing_connections(spec: ApiSpec) -> None:
    cut = [r for r in BASE if not (r[0] == 1 and r[2] >= 60)]
    r = diff_conversations(conv(BASE, spec), conv(cut, spec), spec)
    assert [(x.kind, x.topic) for x in r.differences] == [(DiffKind.REQUEST, "GetJointConfiguration")]
    one = [x for x in BASE if x[0] == 1]
    r = diff_conversations(conv(BASE, spec), conv(one, spec), spec)
    assert [(x.kind, x.connection, x.old, x.new) for x in r.differences] == [
        (DiffKind.CONNECTION, 2, "present", "missing")]  # one difference for the connection, not per request


def test_replay_map_matches_connections(spec: ApiSpec) -> None:
    only2 = [(1, d, t, text) for c, d, t, text in BASE if c == 2]  # the replay of connection 2 is its number 1
    a, b = conv(BASE, spec), conv(only2, spec)
    assert match_connections(a, b, [2]) == [(2, 1)]
    assert diff_conversations(a, b, spec, replay_map=[2]).differences == ()
    assert match_connections(a, b) == [(1, 1), (2, None)]


def test_summary_by_topic_and_json(spec: ApiSpec) -> None:
    new = replaced(BASE, J_OLD, J_OLD.replace("id: 3", "id: 1003").replace("0.5,", "0.7,"))
    r = diff_conversations(conv(BASE, spec), conv(new, spec), spec, old_name="a.mcap", new_name="b.mcap")
    assert r.by_topic["GetJointConfiguration"].requests == 2
    assert r.by_topic["GetJointConfiguration"].differing == 1
    assert dict(r.by_topic["GetJointConfiguration"].kinds) == {"id": 1, "data-value": 1}
    data = json.loads(json.dumps(r.to_json()))
    assert data["summary"] == {"connections": 2, "requests": 5, "differences": 2, "differing_requests": 1,
                               "by_kind": {"id": 1, "data-value": 1}}
    assert data["differences"][0]["kind"] == "id" and data["differences"][0]["connection"] == 1
    text = format_text(r)
    assert "2 difference(s)" in text and "GetJointConfiguration: 1 of 2 request(s) differ" in text


@pytest.mark.parametrize("bad", ["x", "pose=abc", "-1", "joints=-0.1"])
def test_bad_tolerance_options(bad: str) -> None:
    with pytest.raises(ValueError, match="--tolerance"):
        config_from_options([bad])


# -- the command ------------------------------------------------------------------------------------------------


def write_capture(path: Path, script: Script) -> Path:
    w = CaptureWriter(path, metadata_for("test", "test"))
    for r in records(script):
        w.submit(r)
    w.close()
    return path


def test_cli_exit_codes(spec: ApiSpec, tmp_path: Path) -> None:
    a = write_capture(tmp_path / "a.mcap", BASE)
    b = write_capture(tmp_path / "b.mcap", replaced(BASE, J_OLD, J_OLD.replace("0.5,", "0.9,")))
    runner = CliRunner()
    r = runner.invoke(app, ["diff", str(a), str(a)])
    assert r.exit_code == 0 and "no differences" in r.output
    r = runner.invoke(app, ["diff", str(a), str(b)])
    assert r.exit_code == 1 and "joints[0]: 0.5 -> 0.9" in r.output
    r = runner.invoke(app, ["diff", str(a), str(b), "--tolerance", "joints=0.5"])
    assert r.exit_code == 0
    out = tmp_path / "d.json"
    r = runner.invoke(app, ["diff", str(a), str(b), "--format", "json", "--output", str(out)])
    assert r.exit_code == 1 and json.loads(out.read_text())["summary"]["differences"] == 1


@pytest.mark.parametrize("content", [b"", b"not an mcap file at all", None])
def test_cli_unreadable_input_is_exit_2_with_one_line(tmp_path: Path, content: bytes | None) -> None:
    a = write_capture(tmp_path / "a.mcap", BASE)
    bad = tmp_path / "bad.mcap"
    if content is not None:
        bad.write_bytes(content)
    r = CliRunner().invoke(app, ["diff", str(a), str(bad)])
    assert r.exit_code == 2
    assert "Traceback" not in r.output
    lines = [x for x in r.output.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith("rapidplan-analyzer: ") and "bad.mcap" in lines[0]


POSE = "{topic: GetTCPPose, type: Response, id: 9, data: {pose: [400, 0, 900, 180, 0, %s]}}"
WITH_POSE: Script = [*BASE[:7],
                     (1, "c", 62, "{topic: GetTCPPose, id: 9, data: {robot_name: robot1}}"),
                     (1, "s", 63, POSE % "-180")]


def test_pose_angles_wrap_at_180(spec: ApiSpec) -> None:
    """-180 and 180 degrees are the same orientation: no difference; 170 vs -170 is 20 degrees apart."""
    assert diff(WITH_POSE, replaced(WITH_POSE, POSE % "-180", POSE % "180"), spec) == []
    assert diff(WITH_POSE, replaced(WITH_POSE, POSE % "-180", POSE % "170"), spec) == [("data-value", "pose[5]")]


MOVING: Script = [
    (1, "c", 0, "{topic: Move, id: 1, data: {robot_name: robot1, target: home}}"),
    (1, "s", 1, "{topic: Move, type: Response, id: 1, data: {seq: 7}}"),
    (2, "c", 10, "{topic: GetJointConfiguration, data: {robot_name: robot1}}"),  # while robot1 moves
    (2, "s", 11, "{topic: GetJointConfiguration, type: Response, data: {joints: [1, 2, 3, 4, 5, 6]}}"),
    (1, "s", 50, "{topic: Move, type: DelayedResponse, id: 1, data: {seq: 7}}"),
    (2, "c", 60, "{topic: GetJointConfiguration, data: {robot_name: robot1}}"),  # at rest
    (2, "s", 61, "{topic: GetJointConfiguration, type: Response, data: {joints: [9, 9, 9, 9, 9, 9]}}"),
]


def test_positions_read_while_moving_depend_on_timing(spec: ApiSpec) -> None:
    """A poll during a move reads wherever the robot happens to be: its values are not compared (and a note
    says so); the same change at rest is a difference."""
    moved = replaced(MOVING, MOVING[3][3], MOVING[3][3].replace("[1, 2, 3", "[1.5, 2.5, 3"))
    r = diff_conversations(conv(MOVING, spec), conv(moved, spec), spec)
    assert r.differences == () and any("depend on timing" in n for n in r.notes)
    at_rest = replaced(MOVING, MOVING[6][3], MOVING[6][3].replace("[9, 9", "[9.5, 9"))
    assert diff(MOVING, at_rest, spec) == [("data-value", "joints[0]")]


SKIPPED: Script = [
    (1, "c", 0, "{topic: GetMode, id: 1}"),
    (1, "c", 1, "{topic: GetLoadedProject, id: 2}"),
    (1, "s", 2, "{topic: GetLoadedProject, type: Response, id: 2, data: {project_name: demo}}"),
]


def test_diff_pairs_a_skipped_request_as_check_does(spec: ApiSpec) -> None:
    """Only GetLoadedProject is answered: the Response is GetLoadedProject's (not GetMode's) in diff and check."""
    from analyzer.checks.checker import Checker

    c = conv(SKIPPED, spec).connections[1].requests
    assert [r.topic for r in c] == ["GetMode", "GetLoadedProject"]
    assert c[0].response is None and c[0].answerable and c[0].settled
    assert c[1].response is not None and c[1].response_text is not None
    assert "GetLoadedProject" in c[1].response_text and c[1].response_ns == 2 * MS

    checker = Checker(spec)
    findings = checker.feed_all(records(SKIPPED)) + checker.finish()
    missing = [(f.code, f.line, f.topic) for f in findings if f.code == "RP201"]
    assert missing == [("RP201", 1, "GetMode")]

    answered = [*SKIPPED[:2], (1, "s", 1.5, "{topic: GetMode, type: Response, id: 1, data: {mode: OPERATION}}"),
                SKIPPED[2]]
    r = diff_conversations(conv(answered, spec), conv(SKIPPED, spec), spec)
    assert [(x.kind.value, x.line, x.topic) for x in r.differences] == [("response", 1, "GetMode")]


def test_a_defensive_cancel_with_nothing_moving_hides_nothing(spec: ApiSpec) -> None:
    """A PLC that sends CancelMove at start-up, robot at rest: later joint values still count."""
    script: Script = [
        (1, "c", 0, "{topic: CancelMove, data: {robot_name: robot1}}"),
        (1, "s", 1, "{topic: CancelMove, type: Response}"),
        (1, "c", 10, "{topic: GetJointConfiguration, data: {robot_name: robot1}}"),
        (1, "s", 11, "{topic: GetJointConfiguration, type: Response, data: {joints: [1, 2, 3, 4, 5, 6]}}"),
    ]
    changed = replaced(script, script[3][3], script[3][3].replace("[1, 2", "[1.5, 2"))
    assert diff(script, changed, spec) == [("data-value", "joints[0]")]
