"""What the reply lifecycle (lifecycle.py) hands to rule units: small records of one request, one reply, one close.

`PendingRequest` and `SeqState` are the lifecycle's own mutable state (slots classes, one per outstanding
request / seq); events are frozen snapshots given to rules, which must not keep them beyond the call.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Any, NamedTuple

from analyzer.protocol.framer import Line
from analyzer.protocol.messages import ParseError, Reply, ReplyFormat
from analyzer.protocol.records import ConnectionEvent
from analyzer.protocol.spec import CommandSpec, Confidence
from analyzer.protocol.validate import CheckedRequest, Violation

# PendingRequest and SeqState are plain slots classes, not dataclasses: one is built per request and per seq, and
# a dataclass's generated __init__ stays interpreted Python even in the compiled core (analyzer/native.py).
# They are the lifecycle's mutable state, compared by identity.


class PendingRequest:
    """A request waiting for (or linked to) its immediate Response."""

    __slots__ = ("answer_conf", "args", "command", "connection", "deferred", "id", "line", "rejecting", "reported",
                 "text", "time_ns", "topic")

    def __init__(self, connection: int, line: int, time_ns: int, topic: str | None, id: str | None, text: str,
                 command: CommandSpec | None, rejecting: tuple[Violation, ...], args: dict[str, Any] | None = None,
                 reported: bool = False, answer_conf: Confidence = Confidence.DOCUMENTED) -> None:
        self.connection = connection
        self.line = line
        self.time_ns = time_ns
        self.topic = topic  # canonical command name when known, else the topic as written
        self.id = id
        self.text = text
        self.command = command
        self.rejecting = rejecting  # formation violations that make the controller refuse it
        self.args: dict[str, Any] = {} if args is None else args  # the coerced arguments (shared, read-only)
        self.reported = reported  # a live timeout already reported it as missing its Response
        self.answer_conf = answer_conf  # how sure we are that it gets a Response at all
        # Rejecting violations of facts we only inferred or assumed: reported once the controller has answered,
        # because its acceptance outweighs our guess (analyzer.checks.checker.Checker.settle).
        self.deferred: tuple[ViolationEvent, ...] = ()

    def __repr__(self) -> str:
        return f"PendingRequest(connection={self.connection}, line={self.line}, topic={self.topic!r}, id={self.id!r})"


class SeqState:
    """An announced seq: its request, the Response that announced it, Feedback seen, the DelayedResponse."""

    __slots__ = ("connection", "delayed_code", "delayed_line", "feedback", "reported", "request", "response_line",
                 "response_ns", "response_text", "seq")

    def __init__(self, seq: int, connection: int, request: PendingRequest | None, response_line: int,
                 response_ns: int, response_text: str = "", feedback: list[int] | None = None,
                 delayed_line: int | None = None, delayed_code: int | None = None, reported: bool = False) -> None:
        self.seq = seq
        self.connection = connection
        self.request = request
        self.response_line = response_line
        self.response_ns = response_ns
        self.response_text = response_text  # the Response that announced the seq (evidence of RP205)
        self.feedback: list[int] = [] if feedback is None else feedback
        self.delayed_line = delayed_line
        self.delayed_code = delayed_code
        self.reported = reported

    def __repr__(self) -> str:
        return f"SeqState(seq={self.seq}, connection={self.connection}, response_line={self.response_line})"


class SeqStatus(Enum):
    NONE = "none"  # no seq involved (a Response without seq)
    NEW = "new"  # a Response announcing a seq not seen before
    DUPLICATE = "duplicate"  # a Response announcing a seq already announced (RP207)
    KNOWN = "known"  # Feedback / DelayedResponse for an outstanding seq
    ORPHAN = "orphan"  # Feedback / DelayedResponse for a seq never announced (RP206)
    AFTER_DELAYED = "after-delayed"  # Feedback / DelayedResponse after the seq's DelayedResponse


# The three events built per line are NamedTuples (immutable like the rest, but built in one C call: a frozen
# dataclass sets each field through object.__setattr__, which cost more than some rules).


class RequestEvent(NamedTuple):
    connection: int
    line: Line
    time_ns: int
    text: str
    checked: CheckedRequest
    topic: str | None
    id: str | None


class ViolationEvent(NamedTuple):
    request: RequestEvent
    violation: Violation
    accepted: bool = False  # the controller accepted the request (code 0) although the violation rejects it


class SettingEvent(NamedTuple):
    """A connection setting the lifecycle applied without a request on that connection: a new connection from an
    IP whose SetUnits or SetResponseType set_ip_default is in force (section 6.1/6.3)."""

    connection: int
    time_ns: int
    name: str  # "units" | "response_type"
    value: tuple[str, ...]  # ("mm", "deg") | ("csv",)


class ReplyEvent(NamedTuple):
    connection: int
    line: int
    time_ns: int
    text: str
    reply: Reply
    request: PendingRequest | None  # the request it answers (by order for a Response, by seq otherwise)
    seq_state: SeqState | None
    seq_status: SeqStatus
    expected_format: ReplyFormat | None  # None: either is fine (the reply to SetResponseType itself)
    format_confidence: Confidence
    after_oversize: PendingRequest | None = None  # an oversize request earlier on this still-open connection


def new_request_event(connection: int, line: Line, time_ns: int, text: str, checked: CheckedRequest,
                      topic: str | None, id: str | None) -> RequestEvent:
    """`RequestEvent(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(RequestEvent, (connection, line, time_ns, text, checked, topic, id))


def new_reply_event(connection: int, line: int, time_ns: int, text: str, reply: Reply, request: PendingRequest | None,
                    seq_state: SeqState | None, seq_status: SeqStatus, expected_format: ReplyFormat | None,
                    format_confidence: Confidence, after_oversize: PendingRequest | None) -> ReplyEvent:
    """`ReplyEvent(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(ReplyEvent, (connection, line, time_ns, text, reply, request, seq_state, seq_status,
                                      expected_format, format_confidence, after_oversize))


@dataclass(frozen=True, slots=True)
class MalformedEvent:
    connection: int
    line: int
    time_ns: int
    text: str
    error: ParseError
    request: PendingRequest | None


@dataclass(frozen=True, slots=True)
class UnansweredEvent:
    request: PendingRequest
    why: str  # "closed" | "timeout" | "skipped" (a later request was answered first) | "end"
    time_ns: int


@dataclass(frozen=True, slots=True)
class UndelayedEvent:
    seq: SeqState
    why: str
    time_ns: int


@dataclass(frozen=True, slots=True)
class ConnectionSeen:
    event: ConnectionEvent
    unanswered: int = 0  # requests without Response when it closed
    undelayed: int = 0  # announced seqs without DelayedResponse when it closed
    errored: bool = False  # an error event on this connection came before this close
