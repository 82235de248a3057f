from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.protocol.framer import Line, LineFramer, Terminator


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
