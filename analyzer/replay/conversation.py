"""Requests and the replies they got, per connection, as the reply lifecycle pairs them (sans-IO).

How this works: there is one pairing, `analyzer.protocol.lifecycle.Lifecycle` (the oldest pending request of a
connection gets the next Response, resynchronising by topic over requests the controller dropped; Feedback and
DelayedResponse follow by the session-wide `seq`). This module only *listens* to it: `ConversationBuilder` is
the lifecycle's observer (`on_line` / `on_link`, like `analyzer.capture.session.SessionBuilder`, plus
`on_announce` for a Response that announced a seq, so a live wait learns of it before the DelayedResponse) and
turns what it hears into the `Conversation` the diff and the replay plan read: per connection the requests in
order with their Response / Feedback times / DelayedResponse, texts and times.

- `pair_records()`: a capture's records through the lifecycle with a builder; so `diff`, `replay`
  and `check` pair one capture the same way (a request the controller skipped is unanswered in all three).
- `LivePairing`: the same lifecycle fed incrementally by a live client (replay's driver, `analyzer.replay.client`):
  `sent()` for each line written, `received()` for each line framed from the socket; the `RequestLine`s fill
  in as the lifecycle links replies.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.lifecycle import Lifecycle
from analyzer.protocol.messages import MOVE_TOPICS, ParseError, Reply
from analyzer.protocol.parse import parse_reply
from analyzer.protocol.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
    Record,
)
from analyzer.protocol.spec import ApiSpec

if TYPE_CHECKING:
    from analyzer.protocol.events import PendingRequest, SeqState

_OVERLONG = ParseError("malformed-response", "reply longer than 64 KiB")  # the checker's verdict on such a line


@dataclass(slots=True)
class RequestLine:
    """One client line (all pieces of it) and the replies it got. Filled in while pairing; read after."""

    connection: int
    index: int  # 1-based line index within the connection's client direction
    time_ns: int
    wire: bytes  # the exact bytes sent, terminator included
    topic: str | None  # canonical command name when known, else the topic as written
    id: str | None
    answerable: bool  # False: the controller drops it (blank, or 2 KB+) and sends nothing back
    oversize: bool = False
    response: Reply | ParseError | None = None
    response_text: str | None = None
    response_ns: int | None = None
    feedback_ns: list[int] = field(default_factory=list)
    delayed: Reply | None = None
    delayed_text: str | None = None
    delayed_ns: int | None = None
    settled: bool = False  # the checker linked it for good: no further reply will be paired with it

    @property
    def seq(self) -> int | None:
        return self.response.seq if isinstance(self.response, Reply) else None

    @property
    def announced(self) -> bool:
        return self.seq is not None

    @property
    def is_move(self) -> bool:
        return self.topic in MOVE_TOPICS


@dataclass(slots=True)
class ConnectionLog:
    number: int
    requests: list[RequestLine] = field(default_factory=list)
    open_ns: int | None = None
    close_ns: int | None = None
    closed_by: ClosedBy | None = None
    reason: str | None = None
    orphans: int = 0  # controller lines that answered nothing (no request waiting, unknown seq)
    last_ns: int | None = None  # last line of either direction


@dataclass(slots=True)
class Conversation:
    """A capture as requests with their replies, per connection (numbers as in the capture)."""

    connections: dict[int, ConnectionLog] = field(default_factory=dict)
    start_ns: int | None = None  # first record of the capture

    def connection(self, number: int) -> ConnectionLog:
        log = self.connections.get(number)
        if log is None:
            log = self.connections[number] = ConnectionLog(number)
        return log


class ConversationBuilder:
    """The checker's observer: a `Conversation` from the lines it sees and the links it makes."""

    def __init__(self, spec: ApiSpec, conversation: Conversation | None = None) -> None:
        self.spec = spec
        self.conversation = conversation or Conversation()
        self.requests: dict[tuple[int, int], RequestLine] = {}  # (connection, line index)
        self._replies: dict[tuple[int, int], tuple[str, int, bool]] = {}  # controller lines not yet used
        self.limit = spec.formation.max_request_bytes.value  # the controller drops a line this long and closes

    # -- Observer ---------------------------------------------------------------------------------------

    def on_line(self, connection: int, direction: str, line: Line, time_ns: int, text: str, kind: str | None,
                topic: str | None, fmt: str | None, code: int | None, id: str | None, seq: int | None) -> None:
        log = self.conversation.connection(connection)
        if direction == "client":
            rl = self.requests.get((connection, line.index))
            if rl is None:  # a live client registers its line before feeding it (exact bytes, `answerable`)
                # answerable: set when the checker links it (it links every request it waits a Response for)
                oversize = not line.complete or len(line.data) >= self.limit
                rl = RequestLine(connection, line.index, time_ns, line.wire, topic, id, False, oversize)
                self.requests[(connection, line.index)] = rl
                log.requests.append(rl)
            else:
                rl.topic, rl.id = rl.topic or topic, rl.id or id
            return
        if text.strip():
            self._replies[(connection, line.index)] = (text, time_ns, line.complete)

    def on_announce(self, request: PendingRequest, seq: SeqState) -> None:
        rl = self.requests.get((request.connection, request.line))
        if rl is not None:
            self._response(rl, seq.response_line)

    def on_link(self, request: PendingRequest, response_line: int | None, response_ns: int | None,
                response_code: int | None, seq: SeqState | None) -> None:
        rl = self.requests.get((request.connection, request.line))
        if rl is None:
            return
        rl.answerable = True  # it was waiting for a Response: the checker links every such request once
        if response_line is not None and rl.response is None:
            self._response(rl, response_line)
        if seq is not None:
            c = request.connection
            rl.feedback_ns = [t for t in (self._take(c, n) for n in seq.feedback) if t is not None]
            if seq.delayed_line is not None:
                got = self._replies.pop((c, seq.delayed_line), None)
                if got is not None:
                    parsed = parse_reply(got[0], self.spec)
                    rl.delayed = parsed if isinstance(parsed, Reply) else None
                    rl.delayed_text, rl.delayed_ns = got[0], got[1]
        rl.settled = True

    def on_connection(self, event: ConnectionEvent) -> None:
        log = self.conversation.connection(event.connection)
        if event.kind is ConnectionEventKind.OPEN:
            log.open_ns = event.time_ns
        elif event.kind is ConnectionEventKind.CLOSE:
            log.close_ns = event.time_ns
            log.closed_by, log.reason = event.closed_by, event.reason

    def on_setting(self, connection: int, time_ns: int, line: int, name: str, value: str) -> None:
        pass

    # -- helpers ----------------------------------------------------------------------------------------

    def _response(self, rl: RequestLine, line: int) -> None:
        got = self._replies.pop((rl.connection, line), None)
        if got is None:
            return
        text, t, complete = got
        rl.response = parse_reply(text, self.spec) if complete else _OVERLONG
        rl.response_text, rl.response_ns = text, t

    def _take(self, connection: int, line: int) -> int | None:
        got = self._replies.pop((connection, line), None)
        return None if got is None else got[1]

    def count_orphans(self) -> None:
        """After the run: controller lines the checker paired with nothing."""
        for c, _ in self._replies:
            self.conversation.connection(c).orphans += 1
        self._replies.clear()


def pair_records(records: Iterable[Record], spec: ApiSpec) -> Conversation:
    """Every connection's requests with the replies they got, from records in capture order."""
    builder = ConversationBuilder(spec)
    lifecycle = Lifecycle(spec, observer=builder)
    conv = builder.conversation
    for rec in records:
        if isinstance(rec, LineRecord):
            if conv.start_ns is None:
                conv.start_ns = rec.time_ns
            conv.connection(rec.connection).last_ns = rec.time_ns
            lifecycle.feed(rec)
            if rec.direction is Direction.CLIENT and rec.line.offset:
                rl = builder.requests.get((rec.connection, rec.line.index))
                if rl is not None:  # a later piece of a line longer than 64 KiB: the replay sends it too
                    rl.wire += rec.line.wire
        else:
            if isinstance(rec, ConnectionEvent) and conv.start_ns is None:
                conv.start_ns = rec.time_ns
            lifecycle.feed(rec)
    lifecycle.finish()
    builder.count_orphans()
    return conv


def _line(index: int, wire: bytes, limit: int) -> Line:
    for t in (Terminator.CRLF, Terminator.LF, Terminator.CR):
        if wire.endswith(t.value):
            data = wire[: len(wire) - len(t.value)]
            return Line(index, data, t, len(data) >= limit)
    return Line(index, wire, Terminator.NONE, len(wire) >= limit)


class LivePairing:
    """The reply lifecycle fed as a live client sends and receives, for waits while sending."""

    def __init__(self, spec: ApiSpec) -> None:
        self.builder = ConversationBuilder(spec)
        self.lifecycle = Lifecycle(spec, observer=self.builder)

    @property
    def conversation(self) -> Conversation:
        return self.builder.conversation

    def sent(self, connection: int, index: int, wire: bytes, time_ns: int, topic: str | None = None,
             answerable: bool | None = None) -> RequestLine:
        """One whole line written (`wire`, terminator included) as line `index` of `connection`."""
        line = _line(index, wire, self.builder.limit)
        rl = RequestLine(connection, index, time_ns, wire, topic, None,
                         bool(line.data.strip()) and not line.oversize if answerable is None else answerable,
                         line.oversize)
        key = (connection, index)
        self.builder.requests[key] = rl
        log = self.conversation.connection(connection)
        log.requests.append(rl)
        log.last_ns = time_ns
        self.lifecycle.feed(LineRecord(connection, Direction.CLIENT, time_ns, line))
        return rl

    def received(self, connection: int, line: Line, time_ns: int) -> None:
        """One controller line (or piece) framed from the socket."""
        self.conversation.connection(connection).last_ns = time_ns
        self.lifecycle.feed(LineRecord(connection, Direction.CONTROLLER, time_ns, line))
