"""TCP reassembly of captured segments: segments in, ordered byte chunks and connection events out (sans-IO).

How this works: `Reassembler.feed(segment)` returns the events the segment causes; `end()` returns what the
end of the capture settles. A connection is a 4-tuple seen in either order; it is numbered (`flow`, 1-based)
when its first segment is seen, and `Opened` says who sent the SYN (None: the connection was already open when
the capture started; then each direction starts at its first segment). Each direction is a stream of
sequence-number offsets from its start, unwrapped relative to the next expected byte, so wrap-around at 2**32
and streams longer than 4 GiB work. Bytes are delivered (`Data`) strictly in order:

- a segment at the next expected offset is delivered at once; one ahead of it waits in a per-direction buffer
  (out of order) until the hole before it fills;
- bytes already delivered or already buffered are dropped: the first copy wins. Where a later copy's bytes
  differ from the first copy's (compared over the last `tail` delivered bytes and the buffer), an `Overlap`
  says how many bytes disagreed;
- a hole becomes a `Gap` with its exact byte count when it cannot fill any more: the peer's ACK covers it (the
  receiver got bytes the capture missed), the buffer passed `max_buffer` bytes, the connection ended, or the
  capture did. A truncated packet (snap length) is a gap of its missing tail right away;
- SYN starts a direction, FIN ends one once every byte before it is delivered (`Fin`), RST ends the connection
  (`Reset`); `Closed` follows when both directions have ended. A new SYN on a finished 4-tuple is a new flow.

Memory is bounded per connection by `max_buffer` + `tail` per direction; flows are forgotten when closed.
No clock, no file: the caller owns both, as with `LineFramer`.
"""

from __future__ import annotations

from bisect import bisect_left
from collections import deque
from typing import NamedTuple

from analyzer.capture.pcap import Segment

FIN, SYN, RST, ACK = 0x01, 0x02, 0x04, 0x10
_MASK = 0xFFFFFFFF
_HALF = 1 << 31
MAX_BUFFER = 4 * 1024 * 1024
TAIL = 16 * 1024
_ACK_WINDOW = 1 << 30  # an ACK further ahead than this is not believed (a stray or a different flow)
CLOSED_KEPT = 10_000  # closed flows remembered, so late segments (the last ACK) do not look like new flows

Endpoint = tuple[str, int]

NOT_CAPTURED = "not in the capture"
TRUNCATED = "cut by the capture's snap length"
OVERFLOW = "not in the capture (reassembly buffer full)"


class Opened(NamedTuple):
    flow: int
    time_ns: int
    a: Endpoint  # the sender of the flow's first segment (side 0)
    b: Endpoint
    initiator: int | None  # the side that sent the SYN; None: already open when the capture started


class Data(NamedTuple):
    flow: int
    side: int  # 0: bytes a -> b, 1: b -> a
    time_ns: int
    data: bytes


class Gap(NamedTuple):
    flow: int
    side: int
    time_ns: int
    nbytes: int
    reason: str


class Overlap(NamedTuple):
    """A retransmitted or overlapping copy whose bytes differ from the first copy (which was kept)."""

    flow: int
    side: int
    time_ns: int
    nbytes: int


class Fin(NamedTuple):
    flow: int
    side: int
    time_ns: int


class Reset(NamedTuple):
    flow: int
    side: int
    time_ns: int


class Closed(NamedTuple):
    flow: int
    time_ns: int


# Events are NamedTuples, not frozen dataclasses: one is built per segment, and a frozen dataclass's
# object.__setattr__ per field costs more than the rest of the in-order path.
Event = Opened | Data | Gap | Overlap | Fin | Reset | Closed


class _Span:
    """Buffered bytes [start, end) of a direction; data None: known lost (the packet was truncated)."""

    __slots__ = ("data", "end", "start")

    def __init__(self, start: int, end: int, data: bytes | None) -> None:
        self.start = start
        self.end = end
        self.data = data


class _Stream:
    """One direction: offsets are bytes from the direction's start (the byte after the SYN, or the first
    segment seen)."""

    __slots__ = ("acked", "base", "buffered", "done", "fin", "nxt", "recent", "recent_len", "spans", "started")

    def __init__(self) -> None:
        self.started = False
        self.base = 0  # sequence number of offset 0
        self.nxt = 0  # next offset to deliver
        self.spans: list[_Span] = []  # sorted, not overlapping
        self.buffered = 0
        # The last delivered chunks (at least `tail` bytes when there are), for comparing retransmissions;
        # kept as references: copying them into one buffer per segment cost more than the rest of delivery.
        self.recent: deque[bytes] = deque()
        self.recent_len = 0
        self.fin: int | None = None  # offset of the FIN
        self.acked = 0  # highest offset the peer acknowledged
        self.done = False

    def offset(self, seq: int) -> int:
        d = (seq - self.base - self.nxt) & _MASK
        if d >= _HALF:
            d -= 1 << 32
        return self.nxt + d


class _Flow:
    __slots__ = ("closed", "endpoints", "id", "initiator", "key", "streams", "syn")

    def __init__(self, fid: int, key: tuple[bytes, int, bytes, int], initiator: int | None) -> None:
        self.id = fid
        self.key = key
        self.streams = (_Stream(), _Stream())
        self.initiator = initiator
        self.syn: list[int | None] = [None, None]  # ISN of each side's SYN
        self.closed = False


def _text(addr: bytes) -> str:
    import ipaddress

    return str(ipaddress.ip_address(addr))


class Reassembler:
    """See the module docstring. `feed()` one segment at a time, in capture order; `end()` once."""

    def __init__(self, max_buffer: int = MAX_BUFFER, tail: int = TAIL) -> None:
        self.max_buffer = max_buffer
        self.tail = tail
        self._flows: dict[tuple[bytes, int, bytes, int], _Flow] = {}
        self._next_id = 1
        self._out: list[Event] = []
        self._closed: deque[tuple[bytes, int, bytes, int]] = deque()
        self._now = 0
        self.flows_seen = 0

    # -- public ----------------------------------------------------------------------------------------------

    def feed(self, seg: Segment) -> list[Event]:
        out = self._out = []
        self._now = seg.time_ns
        key = (seg.src, seg.sport, seg.dst, seg.dport)
        flow = self._flows.get(key)
        side = 0
        if flow is None:
            flow = self._flows.get((seg.dst, seg.dport, seg.src, seg.sport))
            side = 1
        flags = seg.flags
        if flags & SYN:
            if flow is not None and (flow.closed or (flow.syn[side] is not None and flow.syn[side] != seg.seq)):
                self._finish(flow, seg.time_ns)  # the 4-tuple is reused by a new connection
                flow = None
            if flow is None:
                side = 0
                flow = self._open(key, seg, (0 if not flags & ACK else 1))
        elif flow is None:
            if not seg.wire_len:
                return out  # an ACK, FIN or RST of a connection not seen yet: it starts at its first data
            flow = self._open(key, seg, None)
            side = 0
        elif flow.closed:
            return out  # stray segments after the end (late retransmissions, the last ACK)
        st = flow.streams[side]
        peer = flow.streams[1 - side]
        t = seg.time_ns
        if flags & SYN:
            if flow.syn[side] is None:
                flow.syn[side] = seg.seq
                if not st.started or st.nxt == 0:
                    st.started = True
                    st.base = (seg.seq + 1) & _MASK
            seq = (seg.seq + 1) & _MASK
        else:
            seq = seg.seq
            if not st.started:
                st.started = True
                st.base = seq
        if flags & ACK and peer.started:
            a = peer.offset(seg.ack)
            if peer.nxt <= a < peer.nxt + _ACK_WINDOW and a > peer.acked:
                peer.acked = a
                self._acked(flow, 1 - side, t)
        if seg.wire_len:
            self._insert(flow, side, st.offset(seq), seg.payload, seg.wire_len, t)
        if flags & FIN and st.fin is None:
            st.fin = st.offset(seq) + seg.wire_len
            self._check_fin(flow, side, t)
        if flags & RST:
            self._reset(flow, side, t)
        return out

    def end(self) -> list[Event]:
        """The capture ended: settle every open flow (holes the peer acknowledged become gaps; no close)."""
        out = self._out = []
        for flow in list(self._flows.values()):
            if not flow.closed:
                self._finish(flow, None)
        self._flows.clear()
        return out

    # -- internals -------------------------------------------------------------------------------------------

    def _open(self, key: tuple[bytes, int, bytes, int], seg: Segment, initiator: int | None) -> _Flow:
        old = self._flows.pop(key, None) or self._flows.pop((key[2], key[3], key[0], key[1]), None)
        if old is not None and not old.closed:
            self._finish(old, seg.time_ns)
        flow = _Flow(self._next_id, key, initiator)
        self._next_id += 1
        self.flows_seen += 1
        self._flows[key] = flow
        self._out.append(Opened(flow.id, seg.time_ns, (_text(seg.src), seg.sport), (_text(seg.dst), seg.dport),
                                initiator))
        return flow

    def _deliver(self, flow: _Flow, side: int, st: _Stream, data: bytes, t: int) -> None:
        st.nxt += len(data)
        recent = st.recent
        recent.append(data)
        st.recent_len += len(data)
        while st.recent_len - len(recent[0]) >= self.tail:
            st.recent_len -= len(recent.popleft())
        self._out.append(Data(flow.id, side, t, data))

    def _gap(self, flow: _Flow, side: int, st: _Stream, upto: int, t: int, reason: str) -> None:
        n = upto - st.nxt
        if n <= 0:
            return
        st.nxt = upto
        st.recent.clear()  # the bytes before the hole cannot be compared with anything after it
        st.recent_len = 0
        self._out.append(Gap(flow.id, side, t, n, reason))

    def _insert(self, flow: _Flow, side: int, off: int, payload: bytes, wire_len: int, t: int) -> None:
        st = flow.streams[side]
        if st.done:
            return
        end = off + wire_len
        cap_end = off + len(payload)
        nxt = st.nxt
        if off < nxt:  # all or part already delivered: compare what the recent chunks still hold
            lo = max(off, nxt - st.recent_len)
            hi = min(cap_end, nxt)
            if lo < hi:
                tail = b"".join(st.recent)
                tl = len(tail)
                old = tail[tl - (nxt - lo) : tl - (nxt - hi)]
                if old != payload[lo - off : hi - off]:
                    self._out.append(Overlap(flow.id, side, t, hi - lo))
            if end <= nxt:
                return
            payload = payload[nxt - off :] if cap_end > nxt else b""
            off = nxt
        if off == st.nxt and not st.spans:  # the usual case: in order, nothing waiting
            if payload:
                self._deliver(flow, side, st, payload, t)
            if end > st.nxt:
                self._gap(flow, side, st, end, t, TRUNCATED)
            self._check_fin(flow, side, t)
            return
        self._buffer(flow, side, st, off, payload, end, t)
        self._drain(flow, side, st, t)
        if st.spans and st.acked >= st.spans[0].start:
            self._settle(flow, side, st.acked, t, NOT_CAPTURED)
        while st.buffered > self.max_buffer and st.spans:
            self._settle(flow, side, st.spans[0].start, t, OVERFLOW)
        self._check_fin(flow, side, t)

    def _buffer(self, flow: _Flow, side: int, st: _Stream, off: int, payload: bytes, end: int, t: int) -> None:
        """Add [off, end) to the out-of-order buffer, keeping bytes already there (first copy wins)."""
        pieces: list[_Span] = []
        if payload:
            pieces.append(_Span(off, off + len(payload), payload))
        if len(payload) < end - off:
            pieces.append(_Span(off + len(payload), end, None))
        spans = st.spans
        for p in pieces:
            cur = p.start
            i = bisect_left([s.end for s in spans], cur + 1)
            new: list[_Span] = []
            while cur < p.end:
                if i < len(spans) and spans[i].start <= cur:
                    old = spans[i]
                    hi = min(p.end, old.end)
                    if p.data is not None and old.data is not None and (
                            p.data[cur - p.start : hi - p.start] != old.data[cur - old.start : hi - old.start]):
                        self._out.append(Overlap(flow.id, side, t, hi - cur))
                    cur = hi
                    i += 1
                    continue
                hi = min(p.end, spans[i].start) if i < len(spans) else p.end
                new.append(_Span(cur, hi, p.data[cur - p.start : hi - p.start] if p.data is not None else None))
                cur = hi
            for piece in new:
                spans.insert(bisect_left([s.start for s in spans], piece.start), piece)
                if piece.data is not None:
                    st.buffered += piece.end - piece.start

    def _drain(self, flow: _Flow, side: int, st: _Stream, t: int) -> None:
        spans = st.spans
        while spans and spans[0].start <= st.nxt:
            sp = spans.pop(0)
            if sp.data is not None:
                st.buffered -= sp.end - sp.start
            if sp.end <= st.nxt:
                continue
            if sp.data is None:
                self._gap(flow, side, st, sp.end, t, TRUNCATED)
            else:
                self._deliver(flow, side, st, sp.data[st.nxt - sp.start :], t)

    def _settle(self, flow: _Flow, side: int, upto: int, t: int, reason: str) -> None:
        """Deliver everything up to offset `upto`, holes below it becoming gaps."""
        st = flow.streams[side]
        while True:
            self._drain(flow, side, st, t)
            if st.nxt >= upto:
                break
            if st.spans:
                self._gap(flow, side, st, min(st.spans[0].start, upto), t, reason)
            else:
                self._gap(flow, side, st, upto, t, reason)
        self._drain(flow, side, st, t)

    def _acked(self, flow: _Flow, side: int, t: int) -> None:
        """The peer acknowledged up to `acked` of `side`: bytes below it that never showed are not coming."""
        st = flow.streams[side]
        if st.done:
            return
        upto = st.acked
        if st.fin is not None and upto > st.fin:
            upto = st.fin  # the ACK of the FIN covers one sequence number that carries no byte
        if upto > st.nxt:
            self._settle(flow, side, upto, t, NOT_CAPTURED)
            self._check_fin(flow, side, t)

    def _check_fin(self, flow: _Flow, side: int, t: int) -> None:
        st = flow.streams[side]
        if st.fin is None or st.done or st.nxt < st.fin:
            return
        st.done = True
        st.spans.clear()
        st.buffered = 0
        self._out.append(Fin(flow.id, side, t))
        if flow.streams[1 - side].done:
            flow.closed = True
            self._out.append(Closed(flow.id, t))
            self._forget(flow)

    def _reset(self, flow: _Flow, side: int, t: int) -> None:
        for s in (side, 1 - side):
            st = flow.streams[s]
            if not st.done and st.spans:
                self._settle(flow, s, st.spans[-1].end, t, NOT_CAPTURED)
        flow.closed = True
        for st in flow.streams:
            st.done = True
        self._out.append(Reset(flow.id, side, t))
        self._out.append(Closed(flow.id, t))
        self._forget(flow)

    def _forget(self, flow: _Flow) -> None:
        """Closed flows stay in the table (stray late segments are recognised) until the 4-tuple is reused;
        their buffers are released now."""
        for st in flow.streams:
            st.spans = []
            st.recent = deque()
            st.recent_len = 0
        self._closed.append(flow.key)
        while len(self._closed) > CLOSED_KEPT:
            key = self._closed.popleft()
            old = self._flows.get(key)
            if old is not None and old.closed:
                del self._flows[key]

    def _finish(self, flow: _Flow, t: int | None) -> None:
        """End of capture or a reused 4-tuple: deliver what waits, holes the peer acknowledged become gaps."""
        when = self._now if t is None else t
        for s in (0, 1):
            st = flow.streams[s]
            if st.done or not st.started:
                continue
            last = st.spans[-1].end if st.spans else 0
            upto = st.fin if st.fin is not None else max(st.acked, last)
            self._settle(flow, s, upto, when, NOT_CAPTURED)
            self._check_fin(flow, s, when)
        flow.closed = True
