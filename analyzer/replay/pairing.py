"""Requests and the replies they got, per connection: the pairing rule of `analyzer.client`, sans-IO.

How this works: `Pairer` is the rule `analyzer.client.LineClient` applies on its socket, without the socket, so
replay's driver (while it waits) and the offline diff (over two captures) pair the same way: the next Response
(or unparsable controller line) on a connection answers the oldest request of that connection still without one;
a Response carrying `seq` announces it; Feedback and DelayedResponse follow by `seq`. Two additions the client does
not need: lines the controller drops unanswered (blank lines; a line of 2 KB or more, after which it closes the
connection) never join the queue, and an error DelayedResponse without `seq` is matched by topic and id on its
connection. `pair_records()` runs a Pairer over a capture's records.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass, field

from analyzer.capture.records import (
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
    Record,
)
from analyzer.protocol.framer import Line
from analyzer.protocol.messages import ParseError, Reply, ReplyKind, Request
from analyzer.protocol.parse import decode, parse_reply, parse_request
from analyzer.protocol.spec import ApiSpec

MOVE_TOPICS = frozenset({"Move", "CombinedMove"})


def _text(data: bytes) -> str:
    return decode(data) if data.isascii() else data.decode("latin-1")


def _id_text(value: object) -> str | None:
    return value if isinstance(value, str) else None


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


class Pairer:
    """Pairs one session's lines; feed client lines with `request()` and controller lines with `reply()`."""

    def __init__(self, spec: ApiSpec, conversation: Conversation | None = None) -> None:
        self.spec = spec
        self.conversation = conversation or Conversation()
        self._waiting: dict[int, deque[RequestLine]] = {}
        self._by_seq: dict[tuple[int, int], RequestLine] = {}  # (connection, seq): seqs are per session
        self._pieces: dict[int, list[Line]] = {}  # a long line's earlier pieces, per connection
        self._piece_ns: dict[int, int] = {}

    def request(self, connection: int, line: Line, time_ns: int) -> RequestLine | None:
        """A client line (or piece); returns the RequestLine once the line is complete."""
        conv = self.conversation
        if conv.start_ns is None:
            conv.start_ns = time_ns
        log = conv.connection(connection)
        log.last_ns = time_ns
        if not line.complete:
            self._pieces.setdefault(connection, []).append(line)
            self._piece_ns.setdefault(connection, time_ns)
            return None
        pieces = self._pieces.pop(connection, [])
        wire = b"".join(p.wire for p in pieces) + line.wire
        data = wire[: len(wire) - len(line.terminator.value)]
        topic: str | None = None
        rid: str | None = None
        if not line.oversize:
            req = parse_request(_text(data))
            if isinstance(req, Request):
                topic = req.topic_str
                cmd = self.spec.command(topic) if topic else None
                if cmd is not None:
                    topic = cmd.name
                rid = _id_text(req.id)
        answerable = not line.oversize and bool(data.strip())
        start_ns = self._piece_ns.pop(connection, time_ns)  # a long line was being sent from its first piece
        rl = RequestLine(connection, line.index, start_ns, wire, topic, rid, answerable, line.oversize)
        self.add(rl)
        return rl

    def add(self, rl: RequestLine) -> None:
        """A request line sent (the replay driver builds its RequestLines from the plan)."""
        conv = self.conversation
        if conv.start_ns is None:
            conv.start_ns = rl.time_ns
        log = conv.connection(rl.connection)
        log.last_ns = rl.time_ns
        log.requests.append(rl)
        if rl.answerable:
            self._waiting.setdefault(rl.connection, deque()).append(rl)

    def reply(self, connection: int, text: str, time_ns: int) -> RequestLine | None:
        """A controller line; returns the request it belongs to (None: an orphan)."""
        conv = self.conversation
        if conv.start_ns is None:
            conv.start_ns = time_ns
        log = conv.connection(connection)
        log.last_ns = time_ns
        reply = parse_reply(text, self.spec)
        if isinstance(reply, ParseError) or reply.kind is ReplyKind.RESPONSE:
            waiting = self._waiting.get(connection)
            if not waiting:
                log.orphans += 1
                return None
            rl = waiting.popleft()
            rl.response, rl.response_text, rl.response_ns = reply, text, time_ns
            if isinstance(reply, Reply) and reply.seq is not None:
                self._by_seq[(connection, reply.seq)] = rl
            return rl
        target = self._by_seq.get((connection, reply.seq)) if reply.seq is not None else None
        if target is None and reply.kind is ReplyKind.DELAYED:
            target = self._by_topic_id(log, reply)
        if target is None:
            log.orphans += 1
            return None
        if reply.kind is ReplyKind.FEEDBACK:
            target.feedback_ns.append(time_ns)
        elif target.delayed is None:
            target.delayed, target.delayed_text, target.delayed_ns = reply, text, time_ns
        else:
            log.orphans += 1  # a second DelayedResponse for one seq
        return target

    @staticmethod
    def _by_topic_id(log: ConnectionLog, reply: Reply) -> RequestLine | None:
        rid = _id_text(reply.id)
        for rl in reversed(log.requests):
            if rl.response is not None and rl.delayed is None and rl.topic == reply.topic and rl.id == rid:
                return rl
        return None

    def event(self, event: ConnectionEvent) -> None:
        conv = self.conversation
        if conv.start_ns is None:
            conv.start_ns = event.time_ns
        log = conv.connection(event.connection)
        if event.kind is ConnectionEventKind.OPEN:
            log.open_ns = event.time_ns
        elif event.kind is ConnectionEventKind.CLOSE:
            log.close_ns = event.time_ns
            log.closed_by, log.reason = event.closed_by, event.reason


def pair_records(records: Iterable[Record], spec: ApiSpec) -> Conversation:
    """Every connection's requests with the replies they got, from records in capture order."""
    pairer = Pairer(spec)
    pending_text: dict[int, list[bytes]] = {}
    for rec in records:
        if isinstance(rec, LineRecord):
            if rec.direction is Direction.CLIENT:
                pairer.request(rec.connection, rec.line, rec.time_ns)
            else:
                if not rec.line.complete:
                    pending_text.setdefault(rec.connection, []).append(rec.line.data)
                    continue
                data = b"".join(pending_text.pop(rec.connection, [])) + rec.line.data
                pairer.reply(rec.connection, _text(data), rec.time_ns)
        elif isinstance(rec, ConnectionEvent):
            pairer.event(rec)
    return pairer.conversation
