"""analyzer.capture.tcp: segments in, ordered bytes and connection events out (tables and properties)."""

from __future__ import annotations

import itertools
import random

from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.capture.pcap import Segment
from analyzer.capture.tcp import (
    ACK,
    FIN,
    NOT_CAPTURED,
    OVERFLOW,
    RST,
    SYN,
    TRUNCATED,
    Closed,
    Data,
    Event,
    Fin,
    Gap,
    Opened,
    Overlap,
    Reassembler,
    Reset,
)

C = b"\x0a\x00\x00\x05"  # client 10.0.0.5:40000
S = b"\x0a\x00\x00\x09"  # controller 10.0.0.9:9999


def seg(t: int, client: bool, seq: int, data: bytes = b"", flags: int = ACK, ack: int = 0,
        wire: int | None = None) -> Segment:
    src, sp, dst, dp = (C, 40000, S, 9999) if client else (S, 9999, C, 40000)
    return Segment(t, src, sp, dst, dp, seq & 0xFFFFFFFF, ack & 0xFFFFFFFF, flags, data,
                   len(data) if wire is None else wire)


def run(segments: list[Segment], **kw: int) -> list[Event]:
    r = Reassembler(**kw)
    out: list[Event] = []
    for s in segments:
        out.extend(r.feed(s))
    out.extend(r.end())
    return out


def stream(events: list[Event], side: int = 0) -> bytes:
    return b"".join(e.data for e in events if isinstance(e, Data) and e.side == side)


def gaps(events: list[Event], side: int = 0) -> list[int]:
    return [e.nbytes for e in events if isinstance(e, Gap) and e.side == side]


def handshake(isn_c: int = 1000, isn_s: int = 5000) -> list[Segment]:
    return [seg(1, True, isn_c, flags=SYN), seg(2, False, isn_s, flags=SYN | ACK, ack=isn_c + 1),
            seg(3, True, isn_c + 1, ack=isn_s + 1)]


def test_handshake_data_and_orderly_close() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"{topic: GetMode, id: 1}\r\n", ack=5001),
              seg(5, False, 5001, b"GetMode,0,CONFIG\r\n", ack=1026),
              seg(6, True, 1026, flags=FIN | ACK, ack=5019), seg(7, False, 5019, flags=FIN | ACK, ack=1027),
              seg(8, True, 1027, ack=5020)])
    assert isinstance(ev[0], Opened) and ev[0].initiator == 0 and ev[0].b == ("10.0.0.9", 9999)
    assert stream(ev, 0) == b"{topic: GetMode, id: 1}\r\n" and stream(ev, 1) == b"GetMode,0,CONFIG\r\n"
    kinds = [type(e) for e in ev]
    assert kinds[-3:] == [Fin, Fin, Closed] and [e.side for e in ev if isinstance(e, Fin)] == [0, 1]
    assert not gaps(ev, 0) and not gaps(ev, 1)


def test_syn_ack_seen_first_names_the_other_side_as_initiator() -> None:
    ev = run([seg(2, False, 5000, flags=SYN | ACK, ack=1001), seg(3, True, 1001, b"x\r\n", ack=5001)])
    assert isinstance(ev[0], Opened) and ev[0].initiator == 1 and stream(ev, 1) == b"x\r\n"


def test_already_open_connection_starts_at_its_first_segment() -> None:
    ev = run([seg(1, False, 7, ack=3), seg(2, True, 900, b"tail\r\n{topic: A}\r\n", ack=50),
              seg(3, False, 50, b"A,0\r\n", ack=918)])
    assert isinstance(ev[0], Opened) and ev[0].initiator is None and ev[0].a == ("10.0.0.5", 40000)
    assert stream(ev, 0) == b"tail\r\n{topic: A}\r\n" and stream(ev, 1) == b"A,0\r\n"


def test_retransmission_is_dropped_and_a_differing_copy_reported_first_copy_kept() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"abcdef"), seg(5, True, 1001, b"abcdef"),
              seg(6, True, 1004, b"XYZghi")])
    assert stream(ev) == b"abcdefghi"
    ov = [e for e in ev if isinstance(e, Overlap)]
    assert len(ov) == 1 and ov[0].nbytes == 3


def test_out_of_order_is_ordered_and_overlapping_buffered_copies_keep_the_first() -> None:
    ev = run([*handshake(), seg(4, True, 1007, b"ghij"), seg(5, True, 1005, b"efGH"),
              seg(6, True, 1001, b"abcd")])
    assert stream(ev) == b"abcdefghij"
    assert [e.nbytes for e in ev if isinstance(e, Overlap)] == [2]


def test_sequence_wrap_around() -> None:
    isn = 0xFFFFFFF0
    ev = run([seg(1, True, isn, flags=SYN), seg(2, True, isn + 1, b"0123456789"),
              seg(3, True, isn + 11, b"abcdefghij"), seg(4, True, isn + 31, b"late"),
              seg(5, True, isn + 21, b"ABCDEFGHIJ")])
    assert stream(ev) == b"0123456789abcdefghijABCDEFGHIJlate" and not gaps(ev)


def test_hole_acknowledged_by_the_peer_is_a_gap_before_the_reply() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"one\r\n", ack=5001), seg(6, True, 1011, b"three\r\n"),
              seg(7, False, 5001, b"r\r\n", ack=1018)])
    i_gap = next(i for i, e in enumerate(ev) if isinstance(e, Gap))
    i_reply = next(i for i, e in enumerate(ev) if isinstance(e, Data) and e.side == 1)
    assert i_gap < i_reply and gaps(ev) == [5] and stream(ev) == b"one\r\nthree\r\n"
    assert next(e for e in ev if isinstance(e, Gap)).reason == NOT_CAPTURED


def test_lost_last_segment_is_a_gap_as_soon_as_the_peer_acknowledges_it() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"one\r\n"), seg(5, False, 5001, b"r\r\n", ack=1011)])
    assert gaps(ev) == [5]
    assert [type(e) for e in ev].index(Gap) < next(i for i, e in enumerate(ev) if isinstance(e, Data) and e.side)


def test_truncated_packet_is_a_gap_of_its_missing_tail() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"abc", wire=10), seg(5, True, 1011, b"next")])
    assert stream(ev) == b"abcnext" and gaps(ev) == [7]
    assert next(e for e in ev if isinstance(e, Gap)).reason == TRUNCATED


def test_buffer_overflow_gives_up_on_the_hole() -> None:
    segs = [*handshake()] + [seg(10 + i, True, 1101 + 100 * i, bytes([65 + i]) * 100) for i in range(10)]
    ev = run(segs, max_buffer=250)
    assert gaps(ev) == [100] and stream(ev) == b"".join(bytes([65 + i]) * 100 for i in range(10))
    assert next(e for e in ev if isinstance(e, Gap)).reason == OVERFLOW


def test_reset_ends_the_connection() -> None:
    ev = run([*handshake(), seg(4, True, 1001, b"x\r\n"), seg(5, False, 5001, flags=RST | ACK, ack=1004),
              seg(6, True, 1004, b"late\r\n")])
    kinds = [type(e) for e in ev]
    assert kinds[-2:] == [Reset, Closed] and next(e for e in ev if isinstance(e, Reset)).side == 1
    assert stream(ev) == b"x\r\n"


def test_port_reuse_after_close_is_a_new_flow() -> None:
    first = [*handshake(), seg(4, True, 1001, flags=FIN | ACK), seg(5, False, 5001, flags=FIN | ACK, ack=1002)]
    second = [seg(9, True, 90000, flags=SYN), seg(10, True, 90001, b"again")]
    ev = run(first + second)
    opened = [e for e in ev if isinstance(e, Opened)]
    assert [o.flow for o in opened] == [1, 2]
    assert [e.data for e in ev if isinstance(e, Data) and e.flow == 2] == [b"again"]


# -- properties --------------------------------------------------------------------------------------------------

def _cuts(draw: st.DrawFn, n: int) -> list[int]:
    k = draw(st.integers(0, min(n, 12)))
    return sorted({0, n, *draw(st.lists(st.integers(0, n), min_size=k, max_size=k))})


@st.composite
def segmented(draw: st.DrawFn) -> tuple[bytes, int, list[tuple[int, bytes]]]:
    data = draw(st.binary(min_size=1, max_size=1500))
    isn = draw(st.sampled_from([0, 1000, 0xFFFFFF00, 0xFFFFFFFF, draw(st.integers(0, 0xFFFFFFFF))]))
    cuts = _cuts(draw, len(data))
    parts = [(a, data[a:b]) for a, b in itertools.pairwise(cuts) if b > a]
    extra = draw(st.lists(st.tuples(st.integers(0, len(data) - 1), st.integers(1, 200)), max_size=4))
    parts += [(a, data[a : a + n]) for a, n in extra]  # retransmissions and overlaps, same bytes
    return data, isn, parts


@given(segmented(), st.randoms(use_true_random=False))
@settings(max_examples=150, deadline=None)
def test_any_segmentation_and_order_reassembles_to_the_stream(case: tuple[bytes, int, list[tuple[int, bytes]]],
                                                              rnd: random.Random) -> None:
    data, isn, parts = case
    rnd.shuffle(parts)
    segs = [seg(1, True, isn, flags=SYN)] + [seg(2 + i, True, isn + 1 + a, b) for i, (a, b) in enumerate(parts)]
    segs.append(seg(99, True, isn + 1 + len(data), flags=FIN | ACK))
    ev = run(segs, max_buffer=1 << 20)
    assert stream(ev) == data
    assert not gaps(ev) and not [e for e in ev if isinstance(e, Overlap)]
    assert [type(e) for e in ev].count(Fin) == 1


@given(segmented(), st.randoms(use_true_random=False), st.data())
@settings(max_examples=150, deadline=None)
def test_any_damage_gives_gaps_adding_up_to_what_was_removed(case: tuple[bytes, int, list[tuple[int, bytes]]],
                                                             rnd: random.Random, d: st.DataObject) -> None:
    data, isn, _ = case
    cuts = _cuts(d.draw, len(data))
    parts = [(a, data[a:b]) for a, b in itertools.pairwise(cuts) if b > a]
    drop = {i for i in range(len(parts)) if d.draw(st.booleans(), label=f"drop {i}")}
    kept = [p for i, p in enumerate(parts) if i not in drop]
    dup = [p for p in kept if d.draw(st.booleans(), label="dup")]
    sent = kept + dup
    rnd.shuffle(sent)
    segs = [seg(1, True, isn, flags=SYN)] + [seg(2 + i, True, isn + 1 + a, b) for i, (a, b) in enumerate(sent)]
    segs.append(seg(99, True, isn + 1 + len(data), flags=FIN | ACK))
    ev = run(segs, max_buffer=1 << 20)
    removed = sum(len(parts[i][1]) for i in drop)
    assert sum(gaps(ev)) == removed
    assert stream(ev) == b"".join(b for i, (_, b) in enumerate(parts) if i not in drop)
    assert [type(e) for e in ev].count(Fin) == 1
