"""Session tables from a real MCAP file written by CaptureWriter and read back by the real reader."""

from __future__ import annotations

from pathlib import Path

from analyzer.capture.session import Session
from analyzer.checks.script import Script, write_capture


def test_session_tables(tmp_path: Path) -> None:
    s = Script().open(1, "10.0.0.9:4000")
    s.client(1, "{topic: SetResponseType, data: {response_type: csv}}").controller(1, "SetResponseType,0")
    s.client(1, "{topic: Move, id: 3, data: {robot_name: robot1, target: pick}}").controller(1, "Move,0,5")
    s.controller(1, "MoveFeedback,0,5").controller(1, "MoveResult,0,5")
    s.client(1, "{topic: GetMode}").close(1, by="controller")
    path = write_capture(tmp_path / "s.mcap", s.records)
    sess = Session.load(path)
    assert len(sess.lines) == 7
    assert list(sess.lines["kind"]) == ["request", "Response", "request", "Response", "Feedback",
                                        "DelayedResponse", "request"]
    links = sess.links
    assert list(links["request_line"]) == [1, 2, 3]
    move = links.iloc[1]
    assert move["seq"] == 5 and move["response_line"] == 2 and move["delayed_line"] == 4
    assert list(move["feedback_lines"]) == [3]
    assert links.iloc[2]["response_line"] is __import__("pandas").NA
    assert sess.connections.iloc[0]["client_ip"] == "10.0.0.9"
    assert sess.connections.iloc[0]["closed_by"] == "controller"
    assert list(sess.settings["value"]) == ["csv"]
    assert sess.reply_of(1, 2) == "Move,0,5"
    assert sess.line_text(1, "client", 3) == "{topic: GetMode}"
    assert sess.api_version == "2.4"
