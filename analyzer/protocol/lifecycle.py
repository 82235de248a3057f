"""The reply lifecycle: capture records in, requests paired with their replies out, as events.

How this works: `Lifecycle.feed(record)` takes the records of a session in capture order (offline from the
capture reader, live from the proxy's taps); `tick(now_ns)` reports timeouts (live); `finish()` closes what is
still outstanding at the end. It is the one place that knows how a reply answers a request:

- client line -> `check_line` (the one validator); unless the controller drops the line (empty, or 2 KB+ which
  also closes the connection) it joins the connection's FIFO of pending requests, because one socket's commands
  are processed in order: the i-th Response answers the i-th request.
- controller line -> `parse_reply` (the one parser). A Response pops the oldest pending request of its
  connection. If its topic does not match but a later pending request's does (a controller that silently
  dropped requests), the skipped ones are reported as missing their Response and pairing resynchronises.
  A Response with `seq` announces it (seq is unique across the session); Feedback and DelayedResponse are
  matched by seq (by topic and id on the same connection when an error reply has none).
- the expected reply format per connection: YAML until a successful SetResponseType; `set_ip_default` makes the
  format (and SetUnits' units) the default for later connections from the same IP while that IP keeps a
  connection open.
- a close settles requests left without Response / seqs left without DelayedResponse: all of them when the
  controller closed or the connection broke; when the client closed, requests younger than the slow-response
  threshold are spared (it may close right after sending); when the proxy shut down or the capture just ends,
  only what is older than the response / delayed timeouts.
- a gap (lines nobody saw) suspends pairing findings on its connection until a Response's id matches a pending
  request again, or the connection goes quiet; the pending FIFO is bounded for days-long live runs.

Two listeners hear it. `Rules` (the rule checker, analyzer.checks.checker) gets the events rules judge
(events.py); its `request()` may defer a request's violations until the controller has answered, and `settle()`
hands them back with the answer. An `Observer` (the Session tables, diff's conversations, the joint observer)
gets every line, link and connection. Nothing here knows a rule.

Over 500 lines because the pairing, resynchronisation after gaps and the close rules are one state machine over
the same per-connection FIFO; split, each part would reach into the others' state.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Protocol

from mypy_extensions import mypyc_attr

from analyzer.protocol.events import (
    ConnectionSeen,
    MalformedEvent,
    PendingRequest,
    RequestEvent,
    SeqState,
    SeqStatus,
    SettingEvent,
    UnansweredEvent,
    UndelayedEvent,
    ViolationEvent,
    new_reply_event,
    new_request_event,
)
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.messages import ParseError, Reply, ReplyFormat, ReplyKind
from analyzer.protocol.parse import decode, parse_reply
from analyzer.protocol.records import (
    MIDSTREAM,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)
from analyzer.protocol.spec import ApiSpec, Confidence
from analyzer.protocol.validate import CheckedRequest, check_line

_LOOKAHEAD = 8  # how far a Response may skip ahead over dropped requests to resynchronise
_CACHE_MAX = 65536
_SETTINGS = frozenset({"SetResponseType", "SetUnits"})  # connection settings the lifecycle itself follows
_CACHEABLE_BYTES = 4096  # longer lines are not cached (a 64 KiB piece or reply per entry adds up to GBs)
# Bounds for days-long live runs: requests tracked per connection (the oldest beyond this are folded into an
# exact count, a `_Hole`, whose Responses are consumed unchecked), and how many recent seqs duplicate detection
# remembers.
_PENDING_MAX = 10_000
_RESYNC_SCAN = 4096  # how far an id is looked up among the pending requests after a gap
_SEQ_WINDOW = 1_000_000
_NS = 1_000_000_000


@dataclass(frozen=True, slots=True)
class Thresholds:
    """When a reply is late: slow (RP214), missing its Response, missing its DelayedResponse."""

    slow_response_s: float = 1.0
    response_timeout_s: float = 5.0
    delayed_timeout_s: float = 300.0


class Observer(Protocol):
    """Receives what the lifecycle sees, to build tables (analyzer.capture.session.SessionBuilder)."""

    def on_line(self, connection: int, direction: str, line: Line, time_ns: int, text: str, kind: str | None,
                topic: str | None, fmt: str | None, code: int | None, id: str | None, seq: int | None) -> None: ...

    def on_link(self, request: PendingRequest, response_line: int | None, response_ns: int | None,
                response_code: int | None, seq: SeqState | None) -> None: ...

    def on_connection(self, event: ConnectionEvent) -> None: ...

    def on_setting(self, connection: int, time_ns: int, line: int, name: str, value: str) -> None: ...


class AnnounceObserver(Observer, Protocol):
    """An observer that also hears when a Response announced a seq (its `on_link` waits for the DelayedResponse):
    a live client waiting for that Response (analyzer.replay.conversation.LivePairing). Optional: looked up once."""

    def on_announce(self, request: PendingRequest, seq: SeqState) -> None: ...


@mypyc_attr(allow_interpreted_subclasses=True)
class Rules:
    """What the lifecycle tells the rules (analyzer.checks.checker.Checker). This base hears nothing: pairing
    alone (tables, diff, the joint observer) needs no rule."""

    def __init__(self) -> None:
        self.requests_wanted = False  # every request as a RequestEvent, not only the ones with violations

    def request(self, event: RequestEvent) -> tuple[ViolationEvent, ...]:
        """A client request (with its violations, if any). Returns the violations to hold until the controller
        has answered: they come back through `settle`."""
        return ()

    def settle(self, request: PendingRequest, accepted: bool) -> None:
        """The controller answered a request that has deferred violations (`request.deferred`), or never will:
        accepted is True for a code 0 Response (and a successful DelayedResponse where one was due)."""

    def event(self, hook: str, event: object) -> None:
        """Every other event, by the registry's hook name (analyzer.checks.registry.HOOKS)."""


class _Hole:
    """Requests in the pending FIFO that are counted, not kept: the next `count` Responses at its place answer
    them and are consumed unchecked. Exact when the pending bound folded requests we saw; an estimate when a gap
    record says client lines were lost: such a hole is trusted only as a place (the connection is suspended when
    it reaches the head of the FIFO, until an id resynchronises it), never as a count of replies to skip."""

    __slots__ = ("count", "exact")

    def __init__(self, count: int, exact: bool = True) -> None:
        self.count = count
        self.exact = exact


class _Conn:
    __slots__ = ("closed", "fmt", "fmt_conf", "fragment", "gapped", "id", "ip", "last_ns", "oversize", "pending",
                 "reset_reported", "suspended")

    def __init__(self, cid: int, ip: str | None, fmt: ReplyFormat, fmt_conf: Confidence) -> None:
        self.id = cid
        self.ip = ip
        self.fmt = fmt
        self.fmt_conf = fmt_conf
        self.pending: deque[PendingRequest | _Hole] = deque()
        self.oversize: PendingRequest | None = None
        self.closed = False
        self.reset_reported = False
        # After a gap (lines we did not see): no pairing finding on this connection until a Response's id matches
        # a pending request's again, or the connection goes quiet with nothing pending.
        self.suspended = False
        self.gapped = False  # a gap happened on it once: a Feedback/DelayedResponse whose seq we never saw is no finding
        self.last_ns = 0  # the last line or gap on it
        # Directions (bit 1 client, 2 controller) whose lines up to the next terminated one are fragments of
        # lines a gap cut (or that began before a passive capture did): not requests or replies to check.
        # Bit 4: a passive capture joined this connection late (seqs announced before it are unknowable);
        # bit 8: and its reply format is unknown until a SetResponseType is seen.
        self.fragment = 0


def _ip(hostport: str) -> str:
    host = hostport.rsplit(":", 1)[0] if ":" in hostport else hostport
    return host.strip("[]")


def _id_text(v: object) -> str | None:
    return v if isinstance(v, str) else None



class Lifecycle:
    """Feed records, hear pairs and events. One instance per session (offline) or per proxy run (live)."""

    def __init__(self, spec: ApiSpec, thresholds: Thresholds | None = None, observer: Observer | None = None,
                 rules: Rules | None = None) -> None:
        self.spec = spec
        self.thresholds = th = thresholds or Thresholds()
        self.observer = observer
        self._rules = rules if rules is not None else Rules()
        self._on_announce = getattr(observer, "on_announce", None)  # optional (AnnounceObserver)
        self._conns: dict[int, _Conn] = {}
        self._ip_open: dict[str, int] = {}
        self._ip_default: dict[str, tuple[ReplyFormat, Confidence]] = {}
        self._ip_units: dict[str, tuple[str, str]] = {}  # SetUnits with set_ip_default, per client IP
        self._one_address = False  # describe_capture: every client reached the controller from one address
        self._outstanding: dict[int, SeqState] = {}  # seq -> state, until its DelayedResponse
        self._seen_seqs: set[int] = set()
        self._seen_order: deque[int] = deque()  # the same seqs, oldest first (for the window)
        self._req_cache: dict[object, CheckedRequest] = {}
        self._rep_cache: dict[str, Reply | ParseError] = {}
        self._slow_ns = int(th.slow_response_s * _NS)
        self._resp_timeout_ns = int(th.response_timeout_s * _NS)
        self._delayed_timeout_ns = int(th.delayed_timeout_s * _NS)
        self.last_time_ns = 0
        self.lines = 0
        self.requests = 0
        self.connections: set[int] = set()
        # Requests whose Response is consumed unchecked (the pending bound folded them): pairing for them is
        # suspended, not reported. Callers may say so once (the live checker does).
        self.unpaired = 0

    # ------------------------------------------------------------------------------------------ public

    @property
    def slow_response_ns(self) -> int:
        return self._slow_ns

    def feed(self, record: Record) -> None:
        t = type(record)
        if t is LineRecord:
            assert isinstance(record, LineRecord)
            if record.time_ns > self.last_time_ns:
                self.last_time_ns = record.time_ns
            if record.direction is Direction.CLIENT:
                self._client(record)
            else:
                self._controller(record)
        elif t is ConnectionEvent:
            assert isinstance(record, ConnectionEvent)
            self.last_time_ns = max(self.last_time_ns, record.time_ns)
            self._connection(record)
        elif t is GapRecord:
            assert isinstance(record, GapRecord)
            self._gap(record)

    def feed_all(self, records: Iterable[Record]) -> None:
        for r in records:
            self.feed(r)

    def describe_capture(self, metadata: Mapping[str, str]) -> None:
        """What the capture's metadata says about where it was taken. Through `record` (without
        --per-client-source) the controller saw the proxy's one address for every client: set_ip_default then
        applies across clients, and the expected reply format follows that."""
        self._one_address = metadata.get("client_source") == "shared"

    def tick(self, now_ns: int) -> None:
        """Live use: report Responses and DelayedResponses overdue at `now_ns` (each once)."""
        for c in self._conns.values():
            for p in c.pending:
                if type(p) is _Hole:
                    continue
                assert isinstance(p, PendingRequest)
                if not p.reported and now_ns - p.time_ns > self._resp_timeout_ns:
                    p.reported = True
                    self._rules.event("unanswered", UnansweredEvent(p, "timeout", now_ns))
        for s in self._outstanding.values():
            if not s.reported and now_ns - s.response_ns > self._delayed_timeout_ns:
                s.reported = True
                self._rules.event("undelayed", UndelayedEvent(s, "timeout", now_ns))

    def finish(self) -> None:
        """End of the capture (or of the proxy run): settle what is still outstanding."""
        end = self.last_time_ns
        for c in list(self._conns.values()):
            if not c.closed:
                self._close_outstanding(c, end, self._resp_timeout_ns, self._delayed_timeout_ns, "end")

    # ------------------------------------------------------------------------------------------ lifecycle

    def _settle(self, p: PendingRequest | None, accepted: bool) -> None:
        if p is None or not p.deferred:
            return
        self._rules.settle(p, accepted)
        p.deferred = ()

    def _conn(self, cid: int) -> _Conn:
        c = self._conns.get(cid)
        if c is None:
            c = self._conns[cid] = _Conn(cid, None, ReplyFormat.YAML, Confidence.DOCUMENTED)
            self.connections.add(cid)
        return c

    def _check(self, line: Line) -> CheckedRequest:
        if len(line.data) > _CACHEABLE_BYTES:
            return check_line(line, self.spec)
        # The usual line is keyed by its bytes alone; hashing the Terminator enum runs Enum.__hash__ in Python.
        key: object = line.data if line.terminator is Terminator.CRLF and not line.oversize else (
            line.data, line.terminator.label, line.oversize)
        cache = self._req_cache
        c = cache.get(key)
        if c is None:
            c = check_line(line, self.spec)
            if len(cache) >= _CACHE_MAX:
                cache.clear()
            cache[key] = c
        return c

    def _fragment(self, conn: _Conn, rec: LineRecord, bit: int) -> None:
        line = rec.line
        if line.terminator is not Terminator.NONE:
            conn.fragment &= ~bit
        self.lines += 1
        if self.observer is not None:
            self.observer.on_line(rec.connection, rec.direction.value, line, rec.time_ns,
                                  line.data.decode("latin-1"), "fragment", None, None, None, None, None)

    def _client(self, rec: LineRecord) -> None:
        line = rec.line
        if line.offset:
            return  # a later piece of a line longer than 64 KiB: the first piece carried the checks
        conn = self._conn(rec.connection)
        if conn.fragment & 1:
            self._fragment(conn, rec, 1)
            return
        self.lines += 1
        text = decode(line.data) if line.data.isascii() else line.data.decode("latin-1")
        checked = self._check(line)
        req = checked.request
        cmd = checked.command
        topic = cmd.name if cmd is not None else (req.topic_str if req is not None else None)
        rid = _id_text(req.id) if req is not None else None
        if self.observer is not None:
            self.observer.on_line(rec.connection, "client", line, rec.time_ns, text, "request", topic, None,
                                  None, rid, None)
        deferred: tuple[ViolationEvent, ...] = ()
        if checked.violations or self._rules.requests_wanted:
            deferred = self._rules.request(new_request_event(rec.connection, line, rec.time_ns, text, checked, topic, rid))
        if checked.dropped:
            conn.oversize = PendingRequest(rec.connection, line.index, rec.time_ns, topic, rid, text, cmd, ())
            return  # dropped by the controller, which closes the connection
        if req is None and not checked.violations:
            return  # an empty line: nothing to answer
        if req is None and not line.data.strip():
            return
        self.requests += 1
        if conn.suspended and rec.time_ns - conn.last_ns >= self._resp_timeout_ns:
            self._quiet(conn)
        conn.last_ns = rec.time_ns
        args = checked.args  # the coerced arguments (a reference): the rules read them instead of validating again
        p = PendingRequest(rec.connection, line.index, rec.time_ns, topic, rid, text, cmd,
                           checked.rejecting if checked.violations else (), args,
                           answer_conf=Confidence.DOCUMENTED if req is not None else Confidence.ASSUMED)
        if deferred:
            p.deferred = deferred
        if conn.suspended:
            p.reported = True  # its pairing may be off until resynchronised: never a missing-response
        conn.pending.append(p)
        if len(conn.pending) > _PENDING_MAX:
            self._fold(conn)

    def _suspend(self, conn: _Conn) -> None:
        for p in conn.pending:
            if type(p) is PendingRequest:
                p.reported = True
        for s in self._outstanding.values():
            if s.connection == conn.id:
                s.reported = True
        conn.suspended = True

    def _quiet(self, conn: _Conn) -> None:
        """A suspended connection was quiet for a response timeout: whatever it still holds from before will not
        be answered now (and was never going to be reported); the conversation starts in step again."""
        for p in conn.pending:
            if type(p) is PendingRequest:
                self._settle(p, False)
                if self.observer is not None:
                    self.observer.on_link(p, None, None, None, None)
        conn.pending.clear()
        conn.suspended = False

    def _fold(self, conn: _Conn) -> None:
        """Keep memory bounded (a controller that stopped answering, a deep pipeline): the oldest tracked request
        becomes a count in the FIFO, so every later Response still pairs with its own request. Its own Response is
        then consumed unchecked, and if none ever comes that is not reported: a missed finding, never a false one."""
        pend = conn.pending
        i = 1 if type(pend[0]) is _Hole else 0
        old = pend[i]
        del pend[i]
        exact = True
        if type(old) is _Hole:  # two holes in a row: merge
            assert isinstance(old, _Hole)
            n = old.count
            exact = old.exact
        else:
            assert isinstance(old, PendingRequest)
            n = 1
            self._settle(old, False)
            if self.observer is not None:
                self.observer.on_link(old, None, None, None, None)  # settled: it will never be paired
        head = pend[0] if i == 1 else None
        if isinstance(head, _Hole):
            head.count += n
            head.exact = head.exact and exact
        else:
            pend.appendleft(_Hole(n, exact))
        self.unpaired += n

    def parse(self, text: str) -> Reply | ParseError:
        """`parse_reply`, cached: an observer that re-reads the line it was just told of gets the same reply."""
        if len(text) > _CACHEABLE_BYTES:  # long replies (GetTargets of a big project) are not kept
            return parse_reply(text, self.spec)
        cache = self._rep_cache
        r = cache.get(text)
        if r is None:
            r = parse_reply(text, self.spec)
            if len(cache) >= _CACHE_MAX:
                cache.clear()
            cache[text] = r
        return r

    def _controller(self, rec: LineRecord) -> None:
        line = rec.line
        if line.offset:
            return
        conn = self._conn(rec.connection)
        if conn.fragment & 2:
            self._fragment(conn, rec, 2)
            return
        self.lines += 1
        conn.last_ns = rec.time_ns
        data = line.data
        text = decode(data) if data.isascii() else data.decode("latin-1")
        if not text.strip():
            if self.observer is not None:
                self.observer.on_line(rec.connection, "controller", line, rec.time_ns, text, None, None, None,
                                      None, None, None)
            return
        parsed = self.parse(text) if line.complete else ParseError("malformed-response", "reply longer than 64 KiB")
        if type(parsed) is ParseError:
            self._malformed(conn, rec, text, parsed)
            return
        assert isinstance(parsed, Reply)
        r = parsed
        if self.observer is not None:
            self.observer.on_line(rec.connection, "controller", line, rec.time_ns, text, r.kind.value, r.topic,
                                  r.format.value, r.code, _id_text(r.id), r.seq)
        if r.kind is ReplyKind.RESPONSE:
            self._response(conn, rec, text, r)
        else:
            self._later(conn, rec, text, r)

    def _malformed(self, conn: _Conn, rec: LineRecord, text: str, err: ParseError) -> None:
        if self.observer is not None:
            self.observer.on_line(rec.connection, "controller", rec.line, rec.time_ns, text, "malformed", None,
                                  None, None, None, None)
        # A broken line most likely is the Response of the oldest pending request, unless it names a later
        # reply kind; consuming it keeps pairing in step (heuristic).
        p: PendingRequest | None = None
        if conn.pending and not any(w in text for w in ("Feedback", "DelayedResponse", "Result,")):
            head = conn.pending[0]
            if type(head) is _Hole:
                self._consume_hole(conn)  # the answer to a request we only counted
            else:
                assert isinstance(head, PendingRequest)
                p = head
                conn.pending.popleft()
                self._settle(p, False)
                if self.observer is not None:
                    self.observer.on_link(p, rec.line.index, rec.time_ns, None, None)
        if conn.suspended:
            return  # next to a gap a line may be a fragment
        self._rules.event("malformed", MalformedEvent(rec.connection, rec.line.index, rec.time_ns, text, err, p))

    def _consume_hole(self, conn: _Conn) -> None:
        hole = conn.pending[0]
        assert isinstance(hole, _Hole)
        hole.count -= 1
        if hole.count <= 0:
            conn.pending.popleft()

    def _resync(self, conn: _Conn, r: Reply, rec: LineRecord) -> PendingRequest | None:
        """A Response on a suspended connection: the request it answers when its id says so for certain (the
        requests before it lost their replies in the gap: settled quietly, and the connection is in step again);
        else None, and the Response is consumed unchecked (by a hole, or by the head request of its topic)."""
        pend = conn.pending
        rid = _id_text(r.id)
        low = r.topic.lower()
        if rid is not None:
            for i, e in enumerate(pend):
                if i >= _RESYNC_SCAN:
                    break
                if type(e) is PendingRequest and e.id == rid and (e.topic is None or e.topic.lower() == low):
                    for _ in range(i):
                        s = pend.popleft()
                        if type(s) is PendingRequest:
                            self._settle(s, False)
                            if self.observer is not None:
                                self.observer.on_link(s, None, None, None, None)
                    conn.suspended = False
                    p = pend.popleft()
                    assert isinstance(p, PendingRequest)
                    return p
        if rid is not None:  # it answers a request we did not see (in a gap), or one dropped in the gap's wake
            return None
        if pend:
            head = pend[0]
            if type(head) is _Hole:
                self._consume_hole(conn)
            else:
                assert isinstance(head, PendingRequest)
                if head.topic is None or head.topic.lower() == low:
                    pend.popleft()
                    self._settle(head, False)
                    if self.observer is not None:
                        self.observer.on_link(head, rec.line.index, rec.time_ns, r.code, None)
        return None

    def _announce(self, conn: _Conn, rec: LineRecord, text: str, r: Reply, p: PendingRequest | None,
                  quiet: bool) -> tuple[SeqStatus, SeqState | None]:
        status = SeqStatus.NONE
        state: SeqState | None = None
        if r.seq is not None and r.code == 0:
            seq = r.seq
            existing = self._outstanding.get(seq)
            status = SeqStatus.DUPLICATE if seq in self._seen_seqs else SeqStatus.NEW
            if status is SeqStatus.NEW:
                self._seen_seqs.add(seq)
                self._seen_order.append(seq)
                if len(self._seen_order) > _SEQ_WINDOW:
                    self._seen_seqs.discard(self._seen_order.popleft())
            if existing is None:  # track it, so its DelayedResponse pairs (even after a duplicate)
                state = self._outstanding[seq] = SeqState(seq, conn.id, p, rec.line.index, rec.time_ns,
                                                          response_text=text, reported=quiet)
            else:
                state = existing
        return status, state

    def _response(self, conn: _Conn, rec: LineRecord, text: str, r: Reply) -> None:
        pend = conn.pending
        p: PendingRequest | None = None
        if not conn.suspended and pend and type(pend[0]) is _Hole and not pend[0].exact:  # type: ignore[union-attr]
            self._suspend(conn)  # the replies to a gap's lost requests come now: how many is not known
        if conn.suspended:
            p = self._resync(conn, r, rec)
            if p is None:  # not certain which request this answers: no pairing finding, but follow its seq
                self._announce(conn, rec, text, r, None, True)
                return
        elif pend:
            low = r.topic.lower()
            head = pend[0]
            if type(head) is _Hole:
                self._consume_hole(conn)
                self._announce(conn, rec, text, r, None, True)
                return
            assert isinstance(head, PendingRequest)
            if head.topic is None or head.topic.lower() == low:
                pend.popleft()
                p = head
            else:
                k = 0
                for i in range(1, min(len(pend), _LOOKAHEAD)):
                    e = pend[i]
                    if type(e) is _Hole:
                        break  # never skip over requests we only counted
                    assert isinstance(e, PendingRequest)
                    if (e.topic or "").lower() == low:
                        k = i
                        break
                for _ in range(k):
                    s = pend.popleft()
                    assert isinstance(s, PendingRequest)
                    self._settle(s, False)
                    if not s.reported:
                        self._rules.event("unanswered", UnansweredEvent(s, "skipped", rec.time_ns))
                    if self.observer is not None:
                        self.observer.on_link(s, None, None, None, None)
                q = pend.popleft()
                assert isinstance(q, PendingRequest)
                p = q
        status, state = self._announce(conn, rec, text, r, p, False)
        expected: ReplyFormat | None = None if conn.fragment & 8 else conn.fmt
        if p is not None and p.command is not None and p.command.name == "SetResponseType":
            expected = None  # the switch's own reply may come in either format
        self._rules.event("reply", new_reply_event(rec.connection, rec.line.index, rec.time_ns, text, r, p, state, status,
                                           expected, conn.fmt_conf, conn.oversize))
        conn.oversize = None
        if p is None:
            return
        if p.deferred and not (r.code == 0 and state is not None and state.request is p):
            self._settle(p, r.code == 0)  # else at its DelayedResponse
        if r.code == 0 and p.args and not p.rejecting and p.command is not None and p.command.name in _SETTINGS:
            self._setting(conn, rec, p)
        if self.observer is not None and (state is None or state.request is not p):
            self.observer.on_link(p, rec.line.index, rec.time_ns, r.code, None)
        elif self._on_announce is not None and state is not None:
            self._on_announce(p, state)

    def _setting(self, conn: _Conn, rec: LineRecord, p: PendingRequest) -> None:
        a = p.args
        if p.command is not None and p.command.name == "SetResponseType":
            value = str(a.get("response_type", "")).lower()
            if value not in ("csv", "yaml"):
                return
            fmt = ReplyFormat(value)
            arg = p.command.arg("response_type")
            conf = min(Confidence.INFERRED, arg.confidence if arg is not None else Confidence.ASSUMED)
            conn.fmt, conn.fmt_conf = fmt, conf
            conn.fragment &= ~8
            if a.get("set_ip_default") and conn.ip is not None:
                self._ip_default[conn.ip] = (fmt, conf)
            if self.observer is not None:
                self.observer.on_setting(conn.id, rec.time_ns, rec.line.index, "response_type", value)
        else:
            length, angle = str(a.get("length", "mm")), str(a.get("angle", "deg"))
            if a.get("set_ip_default") and conn.ip is not None:
                self._ip_units[conn.ip] = (length, angle)
            if self.observer is not None:
                self.observer.on_setting(conn.id, rec.time_ns, rec.line.index, "units", f"{length}/{angle}")

    def _later(self, conn: _Conn, rec: LineRecord, text: str, r: Reply) -> None:
        """Feedback or DelayedResponse: matched by seq (or, for an error reply without seq, by topic and id)."""
        seq = r.seq
        state: SeqState | None = None
        if seq is None:
            rid = _id_text(r.id)
            low = r.topic.lower()
            for s in self._outstanding.values():
                if s.connection == conn.id and s.request is not None and (s.request.topic or "").lower() == low and (
                    rid is None or s.request.id == rid
                ):
                    state = s
                    break
            status = SeqStatus.KNOWN if state is not None else SeqStatus.ORPHAN
        else:
            state = self._outstanding.get(seq)
            if state is not None:
                status = SeqStatus.KNOWN
            elif seq in self._seen_seqs:
                status = SeqStatus.AFTER_DELAYED
            else:
                status = SeqStatus.ORPHAN
        if status is SeqStatus.ORPHAN and (conn.gapped or conn.fragment & 4):
            return  # its Response may have been in a gap, or announced before a passive capture began
        self._rules.event("reply", new_reply_event(rec.connection, rec.line.index, rec.time_ns, text, r,
                                           state.request if state is not None else None, state, status,
                                           None if conn.fragment & 8 else conn.fmt,
                                           conn.fmt_conf, None))
        if state is None or status is not SeqStatus.KNOWN:
            return
        if r.kind is ReplyKind.FEEDBACK:
            state.feedback.append(rec.line.index)
        else:
            state.delayed_line = rec.line.index
            state.delayed_code = r.code
            self._settle(state.request, r.code == 0)
            del self._outstanding[state.seq]
            if self.observer is not None and state.request is not None:
                self.observer.on_link(state.request, state.response_line, state.response_ns, 0, state)

    # ------------------------------------------------------------------------------------------ connections

    def _connection(self, ev: ConnectionEvent) -> None:
        kind = ev.kind
        if self.observer is not None:
            self.observer.on_connection(ev)
        if kind is ConnectionEventKind.OPEN:
            ip = "proxy" if self._one_address else _ip(ev.client)
            fmt, conf = ReplyFormat.YAML, Confidence.DOCUMENTED
            inherit_units = self._ip_units.get(ip) if self._ip_open.get(ip, 0) > 0 else None
            if self._ip_open.get(ip, 0) > 0 and ip in self._ip_default:
                fmt, conf = self._ip_default[ip]
            old = self._conns.get(ev.connection)
            c = _Conn(ev.connection, ip, fmt, conf)
            if old is not None:  # lines seen before the open event (should not happen): keep their state
                c.pending = old.pending
            if ev.reason == MIDSTREAM:  # a passive capture began inside this connection
                c.fragment = 15
                c.suspended = c.gapped = True  # as after a gap: replies may answer requests it never saw
            self._conns[ev.connection] = c
            self.connections.add(ev.connection)
            self._ip_open[ip] = self._ip_open.get(ip, 0) + 1
            self._rules.event("connection", ConnectionSeen(ev))
            if inherit_units is not None:  # "only new connections will be affected by set_ip_default" (6.3)
                self._rules.event("setting", SettingEvent(ev.connection, ev.time_ns, "units", inherit_units))
                if self.observer is not None:
                    self.observer.on_setting(ev.connection, ev.time_ns, 0, "units", "/".join(inherit_units))
        elif kind is ConnectionEventKind.CLOSE:
            c = self._conn(ev.connection)
            if c.closed:
                return
            if ev.closed_by is ClosedBy.PROXY or ev.reason == "shutdown":  # the recording stopped, not the peers
                grace = (self._resp_timeout_ns, self._delayed_timeout_ns)
            elif ev.closed_by is ClosedBy.CLIENT:  # the client may close right after a request: allow the usual
                grace = (self._slow_ns, 0)  # response time; an announced seq should have been completed
            else:
                grace = (0, 0)
            n_pending = sum(1 for p in c.pending if type(p) is PendingRequest and not p.reported)
            n_seq = sum(1 for s in self._outstanding.values() if s.connection == c.id and not s.reported)
            self._rules.event("connection", ConnectionSeen(ev, n_pending, n_seq, c.reset_reported))
            self._close_outstanding(c, ev.time_ns, grace[0], grace[1], "closed")
            c.closed = True
            if c.ip is not None:
                n = self._ip_open.get(c.ip, 1) - 1
                if n <= 0:
                    self._ip_open.pop(c.ip, None)
                    self._ip_default.pop(c.ip, None)
                    self._ip_units.pop(c.ip, None)
                else:
                    self._ip_open[c.ip] = n
        else:
            self.connections.add(ev.connection)
            if kind is ConnectionEventKind.ERROR:
                self._conn(ev.connection).reset_reported = True
            self._rules.event("connection", ConnectionSeen(ev))

    def _close_outstanding(self, c: _Conn, now: int, resp_grace: int, delayed_grace: int, why: str) -> None:
        """Report what `c` leaves outstanding at `now`, except what is younger than the grace periods."""
        for p in c.pending:
            if type(p) is _Hole:
                continue
            assert isinstance(p, PendingRequest)
            self._settle(p, False)
            if not p.reported and now - p.time_ns >= resp_grace:
                p.reported = True
                self._rules.event("unanswered", UnansweredEvent(p, why, now))
            if self.observer is not None:
                self.observer.on_link(p, None, None, None, None)
        c.pending.clear()
        for s in [s for s in self._outstanding.values() if s.connection == c.id]:
            self._settle(s.request, True)  # its Response said code 0; the work's outcome is RP205's matter
            if not s.reported and now - s.response_ns >= delayed_grace:
                s.reported = True
                self._rules.event("undelayed", UndelayedEvent(s, why, now))
            if self.observer is not None and s.request is not None:
                self.observer.on_link(s.request, s.response_line, s.response_ns, 0, s)
            del self._outstanding[s.seq]
        c.oversize = None

    def _gap(self, g: GapRecord) -> None:
        """Lines we did not see (a recorder or live-checker overflow, a pcap's missing segments): nothing that
        was outstanding on the connection can be called missing, and pairing findings are suspended until a
        Response's id matches a pending request again (`_resync`) or the connection goes quiet."""
        self._rules.event("gap", g)
        if g.connection not in self._conns and g.direction is None:
            return
        c = self._conn(g.connection)
        self._suspend(c)
        if g.direction is Direction.CLIENT and g.lines_lost > 0:
            c.pending.append(_Hole(g.lines_lost, exact=False))  # their Responses come here, in order
        c.gapped = True
        c.last_ns = max(c.last_ns, g.time_ns)
        c.oversize = None
        if g.direction is not None and g.lines_lost == 0:  # a hole in the bytes (a pcap's): a line was cut
            c.fragment |= 1 if g.direction is Direction.CLIENT else 2
