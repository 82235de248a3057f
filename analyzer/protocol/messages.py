"""Protocol values of the RapidPlan 2.4 ASCII API: requests, replies and their closed vocabularies."""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import NamedTuple

from analyzer.protocol.inline_yaml import Value

# The commands that move a robot (sections 7.14 and 7.15): what the replay, the observer, the RP3xx rules and
# the diff mean by "a move".
MOVE_TOPICS: frozenset[str] = frozenset({"Move", "CombinedMove"})


class ReplyKind(Enum):
    """The three reply types of section 3.3."""

    RESPONSE = "Response"
    FEEDBACK = "Feedback"
    DELAYED = "DelayedResponse"


class ReplyFormat(Enum):
    """Reply encoding chosen per connection by SetResponseType."""

    YAML = "yaml"
    CSV = "csv"


class Mode(Enum):
    """Controller modes as GetMode spells them on the wire."""

    CONFIG = "CONFIG"
    OPERATION = "OPERATION"
    FAULT = "FAULT"
    CALIBRATION = "CALIBRATION"


# Request and Reply are immutable NamedTuples rather than frozen dataclasses: one is built for every line of a
# capture, and a frozen dataclass sets each field through object.__setattr__ (a 10-field Reply cost about a
# third of parsing its line). Build them with keywords or in field order; copy with `_replace`.


class Request(NamedTuple):
    """One client line read as an inline-YAML mapping. Every scalar is still the string the client wrote."""

    topic: Value | None  # None: no `topic` key
    type: Value | None = None
    id: Value | None = None
    data: Value | None = None  # normally a mapping; anything else is a formation violation
    extra_keys: tuple[str, ...] = ()  # top-level keys other than topic/type/id/data (ignored by the controller)

    @property
    def topic_str(self) -> str | None:
        return self.topic if isinstance(self.topic, str) else None

    @property
    def args(self) -> dict[str, Value]:
        return self.data if isinstance(self.data, dict) else {}


class Reply(NamedTuple):
    """One controller line read as a YAML or CSV reply.

    `topic` is the request topic the reply belongs to (a CSV `MoveResult` has topic `Move`, kind DELAYED).
    `code` is 0 for success (a YAML reply without `error`). `data` holds the YAML data mapping, or for CSV
    the fields named by the spec (unnamed extra fields are only in `fields`).
    """

    topic: str
    kind: ReplyKind
    format: ReplyFormat
    code: int
    error_msg: str | None = None
    id: Value | None = None
    seq: int | None = None
    data: dict[str, Value] = {}  # noqa: RUF012  (never mutated; parse_reply always passes its own dict)
    fields: tuple[str, ...] = ()  # CSV only: the fields after `Topic,code`
    wire_topic: str = ""  # the topic exactly as written (CSV: with its Feedback/Result suffix)


def new_request(topic: Value | None, type: Value | None, id: Value | None, data: Value | None,
                extra_keys: tuple[str, ...]) -> Request:
    """`Request(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(Request, (topic, type, id, data, extra_keys))


def new_reply(topic: str, kind: ReplyKind, format: ReplyFormat, code: int, error_msg: str | None, id: Value | None,
              seq: int | None, data: dict[str, Value], fields: tuple[str, ...], wire_topic: str) -> Reply:
    """`Reply(...)` in one C call (see `framer.new_line`)."""
    return tuple.__new__(Reply, (topic, kind, format, code, error_msg, id, seq, data, fields, wire_topic))


@dataclass(frozen=True, slots=True)
class ParseError:
    """A line that is not a request (rule `not-inline-yaml`) or not a reply (`malformed-response`)."""

    rule: str
    reason: str
    column: int | None = None
