"""The checker's memory stays bounded on hostile or endless input (it also runs live, for days)."""

from __future__ import annotations

from analyzer.checks.checker import Checker
from analyzer.protocol import lifecycle as lifecycle_module
from analyzer.protocol.framer import LineFramer
from analyzer.protocol.records import ClosedBy, ConnectionEvent, ConnectionEventKind, Direction, LineRecord
from analyzer.protocol.spec import ApiSpec


def _open(c: Checker) -> None:
    c.feed(ConnectionEvent(1, 0, ConnectionEventKind.OPEN, "10.0.0.1:5000", "10.0.0.2:9999"))


def test_a_silent_controller_does_not_grow_pending_forever(spec: ApiSpec, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(lifecycle_module, "_PENDING_MAX", 50)
    c = Checker(spec)
    _open(c)
    framer = LineFramer()
    found = []
    for i, line in enumerate(framer.feed(b"{topic: GetMode}\r\n" * 80), 1):
        found += c.feed(LineRecord(1, Direction.CLIENT, i * 1000, line))
    assert len(c.lifecycle._conns[1].pending) == 51  # 50 requests and one count of the 30 folded
    assert not found and c.unpaired == 30
    found = c.feed(ConnectionEvent(1, 10**6, ConnectionEventKind.CLOSE, "10.0.0.1:5000", "10.0.0.2:9999",
                                   ClosedBy.CONTROLLER, "eof"))
    assert sum(f.rule == "missing-response" for f in found) == 50  # the kept ones; the folded are not guessed


def test_a_deep_pipeline_over_the_bound_pairs_exactly(spec: ApiSpec, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Probe 5: more requests outstanding than the bound, then every reply in order: not one finding (the old
    bound dropped the oldest as unanswered and paired every later reply with the wrong request)."""
    monkeypatch.setattr(lifecycle_module, "_PENDING_MAX", 50)
    c = Checker(spec)
    _open(c)
    client, controller = LineFramer(), LineFramer()
    found = []
    topics = ["GetMode", "GetUnits"]
    for i in range(300):
        (req,) = client.feed(f"{{topic: {topics[i % 2]}, id: {i}}}\r\n".encode())
        found += c.feed(LineRecord(1, Direction.CLIENT, i, req))
    for i in range(300):
        data = "{mode: CONFIG}" if i % 2 == 0 else "{length: mm, angle: deg}"
        (rep,) = controller.feed(f"{{topic: {topics[i % 2]}, type: Response, id: {i}, data: {data}}}\r\n".encode())
        found += c.feed(LineRecord(1, Direction.CONTROLLER, 1000 + i, rep))
    found += c.feed(ConnectionEvent(1, 5000, ConnectionEventKind.CLOSE, "10.0.0.1:5000", "10.0.0.2:9999"))
    found += c.finish()
    assert [f.code for f in found] == [] and c.unpaired == 250


def test_oversize_lines_are_not_cached(spec: ApiSpec) -> None:
    c = Checker(spec)
    _open(c)
    framer = LineFramer()
    for i in range(40):
        payload = b"{topic: UserLog, data: {message: " + bytes([65 + i % 26]) * 70_000 + b"}}\r\n"
        for line in framer.feed(payload):
            c.feed(LineRecord(1, Direction.CLIENT, i, line))
    assert len(c.lifecycle._req_cache) == 0


def test_seq_memory_is_a_window(spec: ApiSpec, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(lifecycle_module, "_SEQ_WINDOW", 10)
    c = Checker(spec)
    _open(c)
    client, controller = LineFramer(), LineFramer()
    for i in range(1, 31):
        (req,) = client.feed(b"{topic: Move, data: {robot_name: robot1, target: home}}\r\n")
        c.feed(LineRecord(1, Direction.CLIENT, i * 10, req))
        (rep,) = controller.feed(f"{{topic: Move, type: Response, data: {{seq: {i}}}}}\r\n".encode())
        c.feed(LineRecord(1, Direction.CONTROLLER, i * 10 + 1, rep))
        (dl,) = controller.feed(f"{{topic: Move, type: DelayedResponse, data: {{seq: {i}}}}}\r\n".encode())
        c.feed(LineRecord(1, Direction.CONTROLLER, i * 10 + 2, dl))
    assert len(c.lifecycle._seen_seqs) == 10 and 30 in c.lifecycle._seen_seqs and 1 not in c.lifecycle._seen_seqs
