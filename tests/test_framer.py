from __future__ import annotations

import itertools
import random
import threading
import time

from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.capture.queue import RecordQueue
from analyzer.protocol.framer import Line, LineFramer, Terminator
from analyzer.protocol.records import (
    ChunkFramer,
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
)


def frame(stream: bytes, cuts: list[int], **kw: int) -> list[Line]:
    f = LineFramer(**kw)
    out: list[Line] = []
    prev = 0
    for c in sorted(set(cuts)):
        out += f.feed(stream[prev:c])
        prev = c
    out += f.feed(stream[prev:])
    out += f.close()
    return out


def test_terminators_are_recorded_exactly() -> None:
    lines = frame(b"a\r\nb\nc\rd", [])
    assert [(x.data, x.terminator) for x in lines] == [
        (b"a", Terminator.CRLF), (b"b", Terminator.LF), (b"c", Terminator.CR), (b"d", Terminator.NONE)]
    assert [x.index for x in lines] == [1, 2, 3, 4]


def test_cr_at_chunk_end_waits_for_next_byte() -> None:
    f = LineFramer()
    assert f.feed(b"{topic: GetMode}\r") == []
    (line,) = f.feed(b"\n")
    assert line.terminator is Terminator.CRLF and line.data == b"{topic: GetMode}"
    assert f.feed(b"x\r") == []
    (cr_line,) = f.close()
    assert cr_line.terminator is Terminator.CR and cr_line.data == b"x"


def test_oversize_flag_at_2kb() -> None:
    (short, long_) = frame(b"a" * 2047 + b"\r\n" + b"b" * 2048 + b"\r\n", [])
    assert not short.oversize
    assert long_.oversize


def test_huge_line_is_emitted_in_bounded_pieces() -> None:
    f = LineFramer(piece_limit=4096)
    pieces: list[Line] = []
    for _ in range(1000):  # 10 MB, no newline
        pieces += f.feed(b"x" * 10_000)
        assert f.buffered <= 4097
    pieces += f.feed(b"\r\nnext\r\n")
    assert all(p.index == 1 and p.oversize for p in pieces[:-1])
    assert [p.complete for p in pieces[:-1]] == [False] * (len(pieces) - 2) + [True]
    assert sum(len(p.data) for p in pieces[:-1]) == 10_000_000
    assert pieces[-1].data == b"next" and pieces[-1].index == 2


@settings(max_examples=300, deadline=None)
@given(
    st.binary(max_size=3000).map(lambda b: b.replace(b"z", b"\r").replace(b"y", b"\n")),
    st.lists(st.integers(min_value=0, max_value=3000), max_size=40),
)
def test_any_chunking_gives_same_lines_and_exact_bytes(stream: bytes, cuts: list[int]) -> None:
    whole = frame(stream, [], piece_limit=2048)
    chunked = frame(stream, cuts, piece_limit=2048)
    assert chunked == whole
    assert b"".join(x.wire for x in chunked) == stream


def test_random_garbage_round_trips() -> None:
    rng = random.Random(7)
    stream = bytes(rng.choice(b"ab\r\n\x00\xff{}") for _ in range(100_000))
    cuts = [rng.randrange(len(stream)) for _ in range(500)]
    assert b"".join(x.wire for x in frame(stream, cuts)) == stream


# ------------------------------------------------------------------------------------- chunks (the proxy's taps)

def _chunks(stream: bytes, rng: random.Random, largest: int = 60) -> list[bytes]:
    out, pos = [], 0
    while pos < len(stream):
        n = rng.randint(1, largest)
        out.append(stream[pos:pos + n])
        pos += n
    return out


def test_chunk_framer_frames_as_the_proxy_did_each_line_at_the_time_of_the_chunk_that_ended_it() -> None:
    rng = random.Random(3)
    streams = {d: b"".join(b"{topic: GetMode, id: %d}%s" % (i, rng.choice([b"\r\n", b"\n", b"\r"]))
                           for i in range(200)) + b"tail" for d in Direction}
    framer, out = ChunkFramer(), []
    t = 0
    pieces = {d: _chunks(s, rng) for d, s in streams.items()}
    while any(pieces.values()):
        d = rng.choice([d for d in Direction if pieces[d]])
        t += 1
        out += framer.feed(ChunkRecord(1, d, t, pieces[d].pop(0)))
    for d in Direction:
        out += framer.feed(ChunkRecord(1, d, t + 1, b""))  # each direction's end: its tail is a last line
    for d, s in streams.items():
        lines = [r for r in out if isinstance(r, LineRecord) and r.direction is d]
        assert [r.line for r in lines] == frame(s, [])
        assert [r.line.index for r in lines] == list(range(1, len(lines) + 1))
        assert all(a.time_ns <= b.time_ns for a, b in itertools.pairwise(lines))
    ev = ConnectionEvent(1, t + 2, ConnectionEventKind.CLOSE, "c", "u", ClosedBy.CLIENT, "eof")
    assert framer.feed(ev) == [ev]


def test_a_close_ends_the_lines_of_its_connection_whose_end_was_not_seen() -> None:
    framer = ChunkFramer()
    assert framer.feed(ChunkRecord(2, Direction.CLIENT, 5, b"{topic: GetMode")) == []
    ev = ConnectionEvent(2, 9, ConnectionEventKind.CLOSE, "c", "u", ClosedBy.CLIENT, "reset")
    last, close = framer.feed(ev)
    assert isinstance(last, LineRecord) and last.line.data == b"{topic: GetMode" and last.time_ns == 9
    assert close is ev


def _consume(q: RecordQueue, framer: ChunkFramer, out: list[object], rng: random.Random) -> bool:
    """As the senders to the child processes do: slices taken, counted consumed once "sent"; True at the end."""
    while True:
        batch, nbytes, end = q.take(rng.randint(1, 5))
        assert nbytes == sum(len(r.data) for r in batch if isinstance(r, ChunkRecord))
        q.consumed_all(batch)
        for item in batch:
            out.extend(framer.feed(item))  # type: ignore[arg-type]
        if end or not batch:
            return end


def test_a_full_queue_cuts_at_line_ends_so_every_framed_line_was_sent_with_its_wire_index() -> None:
    """The consumer falls behind at random: what it frames of the queue holds only whole lines that were sent,
    each with its index on the wire, and the gap records count every other line and byte."""
    for seed in range(40):
        rng = random.Random(seed)
        sent = [b"{topic: GetMode, id: %d, data: {pad: %s}}" % (i, b"x" * rng.randint(0, 80)) for i in range(400)]
        wire = b"".join(s + b"\r\n" for s in sent)
        q = RecordQueue(rng.randint(2, 8), 10**9)
        framer, out = ChunkFramer(), []
        for i, data in enumerate(_chunks(wire, rng, 70)):
            q.submit(ChunkRecord(1, Direction.CLIENT, i, data))
            if rng.random() < 0.1:
                _consume(q, framer, out, rng)
        q.submit(ChunkRecord(1, Direction.CLIENT, 10**6, b""))
        q.flush_lost(bounded=False, final=True)
        q.put(None)
        assert _consume(q, framer, out, rng)
        assert q.backlog() == (0, 0)  # every record taken was counted consumed, nothing twice
        lines = [r for r in out if isinstance(r, LineRecord)]
        gaps = [r for r in out if isinstance(r, GapRecord)]
        assert gaps, seed  # the queue did overflow
        for r in lines:
            assert r.line.data == sent[r.line.index - 1] and r.line.terminator is Terminator.CRLF, (seed, r)
        assert len({r.line.index for r in lines}) == len(lines)
        assert len(lines) + sum(g.lines_lost for g in gaps) == len(sent), seed
        assert sum(len(r.line.wire) for r in lines) + sum(g.bytes_lost for g in gaps) == len(wire), seed
        assert q.lines_lost == sum(g.lines_lost for g in gaps)


def test_an_idle_consumer_backs_off_and_a_marker_ends_its_pause_at_once() -> None:
    """RecordQueue.pause: while nothing comes the consumer's sleep grows to `longest` (here 30 s, so that waiting it
    out would fail the test); `put` (the end at close) ends it."""
    q = RecordQueue(10, 10**6)
    rounds: list[float] = []

    def consumer() -> None:
        busy = True
        while True:
            t0 = time.monotonic()
            q.pause(busy, 0.001, 30.0)
            rounds.append(time.monotonic() - t0)
            batch, _, end = q.take(10)
            if end:
                return
            busy = bool(batch)

    t = threading.Thread(target=consumer, daemon=True)
    t.start()
    while len(rounds) < 8:  # 1, 2, 4, ... ms: about a quarter of a second
        time.sleep(0.01)
    q.put(None)
    t.join(10.0)
    assert not t.is_alive()
    assert rounds[6] > rounds[1]  # backing off, not polling at `base`
