"""The incremental checker: records in, findings out, as soon as they are certain.

How this works: `Checker.feed(record)` takes the capture records in capture order (offline from
`read_records`, live from the proxy's taps) and returns the findings that record makes certain; `tick(now_ns)`
reports timeouts (live); `finish(report)` reports what is still outstanding at the end. Everything that
affects the reply lifecycle lives in this file:

- client line -> `check_line` (the one validator) -> formation findings; unless the line is dropped by the
  controller (empty, or 2 KB+ which also closes the connection) it joins the connection's FIFO of pending
  requests, because one socket's commands are processed in order: the i-th Response answers the i-th request.
- controller line -> `parse_reply` (the one parser). A Response pops the oldest pending request of its
  connection. If its topic does not match but a later pending request's does (a controller that silently
  dropped requests), the skipped ones are reported as missing their Response and pairing resynchronises.
  A Response with `seq` announces it (seq is globally unique across the session); Feedback and
  DelayedResponse are matched by seq (by topic and id on the same connection when an error reply has none).
- the expected reply format per connection: YAML until a successful SetResponseType; `set_ip_default` makes
  the format the default for later connections from the same IP while that IP keeps a connection open.
- a close reports requests left without Response / seqs left without DelayedResponse: all of them when the
  controller closed or the connection broke; when the client closed, requests younger than the slow-response
  threshold are spared (it may close right after sending); when the proxy shut down or the capture just ends,
  only what is older than the response / delayed timeouts.

Rule units (formation.py, pairing.py, transport.py) see the events of events.py and call `ctx.emit()`;
the `Context` fills in code and severity from the catalog and configuration and caps findings that rest on
an `assumed` fact at warning unless strict. An optional `observer` (the Session builder) gets every line,
link and connection so the tables for the report are built in the same pass.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from typing import Any, Protocol

from mypy_extensions import mypyc_attr

from analyzer.capture.reader import ReadReport
from analyzer.capture.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    GapRecord,
    LineRecord,
    Record,
)
from analyzer.checks.config import CheckConfig
from analyzer.checks.events import (
    ConnectionSeen,
    MalformedEvent,
    PendingRequest,
    ReplyEvent,
    RequestEvent,
    SeqState,
    SeqStatus,
    SettingEvent,
    UnansweredEvent,
    UndelayedEvent,
    ViolationEvent,
)
from analyzer.checks.finding import Finding
from analyzer.checks.registry import RuleImpl, registry
from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.messages import ParseError, Reply, ReplyFormat, ReplyKind
from analyzer.protocol.parse import decode, parse_reply
from analyzer.protocol.spec import ApiSpec, Confidence, RuleMeta, Severity
from analyzer.protocol.validate import CheckedRequest, check_line

EVIDENCE_CHARS = 300
_LOOKAHEAD = 8  # how far a Response may skip ahead over dropped requests to resynchronise
_CACHE_MAX = 65536
_SETTINGS = frozenset({"SetResponseType", "SetUnits"})  # connection settings the lifecycle itself follows
_CACHEABLE_BYTES = 4096  # longer lines are not cached (a 64 KiB piece or reply per entry adds up to GBs)
# Bounds for days-long live runs: requests a silent controller never answers (reported, then dropped past this
# many per connection), and how many recent seqs duplicate detection remembers.
_PENDING_MAX = 10_000
_SEQ_WINDOW = 1_000_000
_NS = 1_000_000_000


def shorten(text: str, n: int = EVIDENCE_CHARS) -> str:
    return text if len(text) <= n else text[: n - 3] + "..."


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
    a live client waiting for that Response (analyzer.replay.pairing.LivePairing). Optional: looked up once."""

    def on_announce(self, request: PendingRequest, seq: SeqState) -> None: ...


class Context:
    """What a rule unit gets: the spec, the configuration and `emit()`."""

    __slots__ = ("_meta", "_sev", "cell", "config", "kinematics", "out", "spec", "state", "strict")

    def __init__(self, spec: ApiSpec, config: CheckConfig, enabled: Iterable[RuleMeta]) -> None:
        self.spec = spec
        self.config = config
        self.strict = config.strict
        self.out: list[Finding] = []
        self.cell: Any = None  # analyzer.cell.Cell when RP4xx runs (check --cell)
        self.kinematics: Any = None  # the RP4xx replay state (analyzer.checks.kinematics)
        self.state: dict[str, Any] = {}  # per-run state of rule modules, by module (e.g. the RP3xx tracker)
        self._meta: dict[str, RuleMeta] = {m.symbol: m for m in enabled}
        self._sev: dict[str, Severity] = {m.symbol: config.severity_of(m) for m in self._meta.values()}

    def enabled(self, symbol: str) -> bool:
        return symbol in self._meta

    def emit(
        self,
        symbol: str,
        message: str,
        *,
        confidence: Confidence = Confidence.DOCUMENTED,
        connection: int | None = None,
        line: int | None = None,
        direction: str | None = None,
        time_ns: int | None = None,
        topic: str | None = None,
        id: str | None = None,
        evidence: str | None = None,
        key: str = "",
        related_line: int | None = None,
        related_direction: str | None = None,
        max_severity: Severity | None = None,
    ) -> None:
        meta = self._meta.get(symbol)
        if meta is None:
            return
        sev = self._sev[symbol]
        if confidence is Confidence.ASSUMED and not self.strict and sev > Severity.WARNING:
            sev = Severity.WARNING
        if max_severity is not None and sev > max_severity and not self.strict:
            sev = max_severity  # the controller's own answer outweighs a guess; --strict trusts rules/ entirely
        self.out.append(
            Finding(symbol, meta.code, sev, message, confidence, connection, line, direction, time_ns, topic, id,
                    None if evidence is None else shorten(evidence), key, related_line, related_direction)
        )


class _Conn:
    __slots__ = ("closed", "fmt", "fmt_conf", "id", "ip", "oversize", "pending", "reset_reported", "resync")

    def __init__(self, cid: int, ip: str | None, fmt: ReplyFormat, fmt_conf: Confidence) -> None:
        self.id = cid
        self.ip = ip
        self.fmt = fmt
        self.fmt_conf = fmt_conf
        self.pending: deque[PendingRequest] = deque()
        self.oversize: PendingRequest | None = None
        self.closed = False
        self.reset_reported = False
        self.resync = False  # after a gap: the next unmatched Response is not a finding


def _ip(hostport: str) -> str:
    host = hostport.rsplit(":", 1)[0] if ":" in hostport else hostport
    return host.strip("[]")


def _id_text(v: object) -> str | None:
    return v if isinstance(v, str) else None


@mypyc_attr(allow_interpreted_subclasses=True)  # the live-check tests subclass it
class Checker:
    """Feed capture records, get findings. One instance per session (offline) or per proxy run (live)."""

    def __init__(self, spec: ApiSpec, config: CheckConfig | None = None, observer: Observer | None = None,
                 cell: Any = None) -> None:
        self.spec = spec
        self.config = config or CheckConfig()
        impls = registry()
        enabled = [m for m in spec.catalog.rules if m.symbol in impls and self.config.enabled(m)]
        self.ctx = Context(spec, self.config, enabled)
        on = {m.symbol for m in enabled}
        self._hooks: dict[str, list[Callable[[Context, Any], None]]] = {}
        self._violation: dict[str, Callable[[Context, Any], None]] = {}
        impl: RuleImpl
        for impl in impls.values():
            if impl.symbol not in on:
                continue
            if impl.hook == "violation":
                self._violation[impl.symbol] = impl.fn
            else:
                # One function may implement several symbols (the RP3xx state machine): call it once per event.
                fns = self._hooks.setdefault(impl.hook, [])
                if impl.fn not in fns:
                    fns.append(impl.fn)
        if cell is not None:  # RP4xx: the kinematic replay collects from every request and reply
            from analyzer.checks.kinematics import install

            self.ctx.cell = cell
            install(self.ctx, self._hooks)
        self.observer = observer
        self._on_announce: Callable[[PendingRequest, SeqState], None] | None = getattr(
            observer, "on_announce", None)  # optional (AnnounceObserver)
        self._conns: dict[int, _Conn] = {}
        self._ip_open: dict[str, int] = {}
        self._ip_default: dict[str, tuple[ReplyFormat, Confidence]] = {}
        self._ip_units: dict[str, tuple[str, str]] = {}  # SetUnits with set_ip_default, per client IP
        self._outstanding: dict[int, SeqState] = {}  # seq -> state, until its DelayedResponse
        self._seen_seqs: set[int] = set()
        self._seen_order: deque[int] = deque()  # the same seqs, oldest first (for the window)
        self._req_cache: dict[object, CheckedRequest] = {}
        self._rep_cache: dict[str, Reply | ParseError] = {}
        self._t = th = self.config.thresholds
        self._slow_ns = int(th.slow_response_s * _NS)
        self._resp_timeout_ns = int(th.response_timeout_s * _NS)
        self._delayed_timeout_ns = int(th.delayed_timeout_s * _NS)
        self.last_time_ns = 0
        self.lines = 0
        self.requests = 0
        self.connections: set[int] = set()

    # ------------------------------------------------------------------------------------------ public

    @property
    def slow_response_ns(self) -> int:
        return self._slow_ns

    def feed(self, record: Record) -> list[Finding]:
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
        return self._take()

    def feed_all(self, records: Iterable[Record]) -> list[Finding]:
        out: list[Finding] = []
        for r in records:
            f = self.feed(r)
            if f:
                out.extend(f)
        return out

    def tick(self, now_ns: int) -> list[Finding]:
        """Live use: report Responses and DelayedResponses overdue at `now_ns` (each once)."""
        for c in self._conns.values():
            for p in c.pending:
                if not p.reported and now_ns - p.time_ns > self._resp_timeout_ns:
                    p.reported = True
                    self._dispatch("unanswered", UnansweredEvent(p, "timeout", now_ns))
        for s in self._outstanding.values():
            if not s.reported and now_ns - s.response_ns > self._delayed_timeout_ns:
                s.reported = True
                self._dispatch("undelayed", UndelayedEvent(s, "timeout", now_ns))
        return self._take()

    def finish(self, report: ReadReport | None = None) -> list[Finding]:
        """End of the capture (or of the proxy run): what is still outstanding, and capture damage."""
        end = self.last_time_ns
        for c in list(self._conns.values()):
            if not c.closed:
                self._close_outstanding(c, end, self._resp_timeout_ns, self._delayed_timeout_ns, "end")
        if report is not None:
            self._dispatch("capture", report)
        return self._take()

    # ------------------------------------------------------------------------------------------ lifecycle

    def _take(self) -> list[Finding]:
        out = self.ctx.out
        if out:
            self.ctx.out = []
        return out

    def _settle(self, p: PendingRequest | None, accepted: bool) -> None:
        """Report a request's deferred violations, now that the controller has answered (or never will):
        accepted -> each as a warning saying the controller accepted it; otherwise as the rule says."""
        if p is None or not p.deferred:
            return
        for ve in p.deferred:
            fn = self._violation.get(ve.violation.rule)
            if fn is not None:
                fn(self.ctx, ViolationEvent(ve.request, ve.violation, accepted))
        p.deferred = ()

    def _dispatch(self, hook: str, event: object) -> None:
        for fn in self._hooks.get(hook, ()):
            fn(self.ctx, event)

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

    def _client(self, rec: LineRecord) -> None:
        line = rec.line
        if line.offset:
            return  # a later piece of a line longer than 64 KiB: the first piece carried the checks
        conn = self._conn(rec.connection)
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
        deferred: list[ViolationEvent] = []
        if checked.violations:
            ev = RequestEvent(rec.connection, line, rec.time_ns, text, checked, topic, rid)
            vio = self._violation
            for v in checked.violations:
                fn = vio.get(v.rule)
                if fn is not None:
                    if v.rejects and v.confidence < Confidence.DOCUMENTED and not checked.dropped:
                        deferred.append(ViolationEvent(ev, v))  # the controller's answer decides (_settle)
                    else:
                        fn(self.ctx, ViolationEvent(ev, v))
        else:
            ev = None
        if "request" in self._hooks:
            self._dispatch("request", ev or RequestEvent(rec.connection, line, rec.time_ns, text, checked, topic, rid))
        if checked.dropped:
            conn.oversize = PendingRequest(rec.connection, line.index, rec.time_ns, topic, rid, text, cmd, ())
            return  # dropped by the controller, which closes the connection
        if req is None and not checked.violations:
            return  # an empty line: nothing to answer
        if req is None and not line.data.strip():
            return
        self.requests += 1
        args = checked.args  # the coerced arguments (a reference): the rules read them instead of validating again
        p = PendingRequest(rec.connection, line.index, rec.time_ns, topic, rid, text, cmd,
                           checked.rejecting if checked.violations else (), args,
                           answer_conf=Confidence.DOCUMENTED if req is not None else Confidence.ASSUMED)
        if deferred:
            p.deferred = tuple(deferred)
        conn.pending.append(p)
        if len(conn.pending) > _PENDING_MAX:  # the controller stopped answering long ago: keep memory bounded
            old = conn.pending.popleft()
            self._settle(old, False)
            if not old.reported:
                old.reported = True
                self._dispatch("unanswered", UnansweredEvent(old, "timeout", rec.time_ns))
            if self.observer is not None:
                self.observer.on_link(old, None, None, None, None)  # settled: it will never be paired

    def _parse(self, text: str) -> Reply | ParseError:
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
        self.lines += 1
        data = line.data
        text = decode(data) if data.isascii() else data.decode("latin-1")
        if not text.strip():
            if self.observer is not None:
                self.observer.on_line(rec.connection, "controller", line, rec.time_ns, text, None, None, None,
                                      None, None, None)
            return
        parsed = self._parse(text) if line.complete else ParseError("malformed-response", "reply longer than 64 KiB")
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
            p = conn.pending.popleft()
            self._settle(p, False)
            if self.observer is not None:
                self.observer.on_link(p, rec.line.index, rec.time_ns, None, None)
        self._dispatch("malformed", MalformedEvent(rec.connection, rec.line.index, rec.time_ns, text, err, p))

    def _response(self, conn: _Conn, rec: LineRecord, text: str, r: Reply) -> None:
        pend = conn.pending
        p: PendingRequest | None = None
        if pend:
            low = r.topic.lower()
            head = pend[0]
            if head.topic is None or head.topic.lower() == low:
                p = pend.popleft()
            else:
                k = next((i for i in range(1, min(len(pend), _LOOKAHEAD)) if (pend[i].topic or "").lower() == low),
                         0)
                for _ in range(k):
                    s = pend.popleft()
                    self._settle(s, False)
                    if not s.reported:
                        self._dispatch("unanswered", UnansweredEvent(s, "skipped", rec.time_ns))
                    if self.observer is not None:
                        self.observer.on_link(s, None, None, None, None)
                p = pend.popleft()
        elif conn.resync:
            conn.resync = False
            return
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
                                                          response_text=text)
            else:
                state = existing
        expected: ReplyFormat | None = conn.fmt
        if p is not None and p.command is not None and p.command.name == "SetResponseType":
            expected = None  # the switch's own reply may come in either format
        self._dispatch("reply", ReplyEvent(rec.connection, rec.line.index, rec.time_ns, text, r, p, state, status,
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
        self._dispatch("reply", ReplyEvent(rec.connection, rec.line.index, rec.time_ns, text, r,
                                           state.request if state is not None else None, state, status, conn.fmt,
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
            ip = _ip(ev.client)
            fmt, conf = ReplyFormat.YAML, Confidence.DOCUMENTED
            inherit_units = self._ip_units.get(ip) if self._ip_open.get(ip, 0) > 0 else None
            if self._ip_open.get(ip, 0) > 0 and ip in self._ip_default:
                fmt, conf = self._ip_default[ip]
            old = self._conns.get(ev.connection)
            c = _Conn(ev.connection, ip, fmt, conf)
            if old is not None:  # lines seen before the open event (should not happen): keep their state
                c.pending = old.pending
            self._conns[ev.connection] = c
            self.connections.add(ev.connection)
            self._ip_open[ip] = self._ip_open.get(ip, 0) + 1
            self._dispatch("connection", ConnectionSeen(ev))
            if inherit_units is not None:  # "only new connections will be affected by set_ip_default" (6.3)
                self._dispatch("setting", SettingEvent(ev.connection, ev.time_ns, "units", inherit_units))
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
            n_pending = sum(1 for p in c.pending if not p.reported)
            n_seq = sum(1 for s in self._outstanding.values() if s.connection == c.id and not s.reported)
            self._dispatch("connection", ConnectionSeen(ev, n_pending, n_seq, c.reset_reported))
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
            self._dispatch("connection", ConnectionSeen(ev))

    def _close_outstanding(self, c: _Conn, now: int, resp_grace: int, delayed_grace: int, why: str) -> None:
        """Report what `c` leaves outstanding at `now`, except what is younger than the grace periods."""
        for p in c.pending:
            self._settle(p, False)
            if not p.reported and now - p.time_ns >= resp_grace:
                p.reported = True
                self._dispatch("unanswered", UnansweredEvent(p, why, now))
            if self.observer is not None:
                self.observer.on_link(p, None, None, None, None)
        c.pending.clear()
        for s in [s for s in self._outstanding.values() if s.connection == c.id]:
            self._settle(s.request, True)  # its Response said code 0; the work's outcome is RP205's matter
            if not s.reported and now - s.response_ns >= delayed_grace:
                s.reported = True
                self._dispatch("undelayed", UndelayedEvent(s, why, now))
            if self.observer is not None and s.request is not None:
                self.observer.on_link(s.request, s.response_line, s.response_ns, 0, s)
            del self._outstanding[s.seq]
        c.oversize = None

    def _gap(self, g: GapRecord) -> None:
        self._dispatch("gap", g)
        c = self._conns.get(g.connection)
        if c is not None and g.direction is not None:
            # lines were lost: pairing on this connection cannot be trusted; start over quietly
            for p in c.pending:
                self._settle(p, False)
                if self.observer is not None:
                    self.observer.on_link(p, None, None, None, None)
            c.pending.clear()
            c.resync = True
