"""The typed model of `rules/`: the API spec (`ApiSpec`: commands, arguments, replies, formation, modes, error
codes), its rule catalog (`Catalog`: `ApiSpec.catalog`) and the confidence every fact carries.

Everything here is a frozen dataclass built once by the loader (`analyzer.protocol.loader.load_spec`) and read
by everyone else; nothing here reads a file. The layout of the files is in docs/rules.md.
"""

from __future__ import annotations

import copyreg
import dataclasses
import difflib
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from enum import Enum, IntEnum
from pathlib import Path
from typing import Any, Generic, TypeVar

from mypy_extensions import mypyc_attr

from analyzer.protocol.messages import ReplyKind

T = TypeVar("T")


class SpecError(Exception):
    """A rules file is malformed; the message names the file and the key."""


class Confidence(IntEnum):
    """How sure we are of a spec fact. Ordered: the weakest of several facts is their min()."""

    ASSUMED = 0
    INFERRED = 1
    # A site's own controller did it (a rules overlay written by `spec-diff --write-overlay`): better evidence
    # than our inference for that firmware, still below the vendor's text.
    OBSERVED = 2
    DOCUMENTED = 3

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def parse(cls, text: object, where: str) -> Confidence:
        try:
            return cls[str(text).upper()]
        except KeyError:
            raise SpecError(f"{where}: confidence {text!r} is not documented|observed|inferred|assumed") from None


class Severity(IntEnum):
    INFO = 0
    WARNING = 1
    ERROR = 2

    @property
    def label(self) -> str:
        return self.name.lower()

    @classmethod
    def parse(cls, text: object, where: str) -> Severity:
        try:
            return cls[str(text).upper()]
        except KeyError:
            raise SpecError(f"{where}: severity {text!r} is not error|warning|info") from None


@mypyc_attr(native_class=False)  # mypyc: a native generic dataclass fails at import
@dataclass(frozen=True, slots=True)
class Fact(Generic[T]):
    value: T
    confidence: Confidence
    source: str | None = None
    note: str | None = None


class ArgType(Enum):
    NAME = "name"
    TEXT = "text"
    BOOL = "bool"
    INT = "int"
    FLOAT = "float"
    ENUM = "enum"
    POSE = "pose"
    FLOATS = "floats"
    NAMES = "names"
    MAPPING = "mapping"
    SEGMENTS = "segments"  # a list of mappings, each validated as the data of another command (CombinedMove)
    ANY = "any"


@dataclass(frozen=True, slots=True)
class ArgSpec:
    key: str
    type: ArgType
    required: bool
    confidence: Confidence
    default: Any = None
    allowed: tuple[str, ...] | None = None
    aliases: Mapping[str, str] = field(default_factory=dict)
    range: tuple[float | None, float | None] | None = None
    units: str | None = None
    length: int | None = None
    args: tuple[ArgSpec, ...] = ()
    field_confidence: Mapping[str, Confidence] = field(default_factory=dict)
    note: str | None = None
    segment_of: str | None = None  # SEGMENTS: the command whose arguments describe one segment
    segment_without: tuple[str, ...] = ()  # ... minus these keys (given once for the whole list)
    segment_optional: tuple[str, ...] = ()  # ... and these keys optional in a segment (the whole list's apply)
    max_items: int | None = None  # SEGMENTS / lists: at most this many elements
    accepted: frozenset[str] = frozenset()  # values a controller accepted although the row's type rejects them

    def conf(self, what: str) -> Confidence:
        """Confidence of one field of this row (`range`, `default`, `allowed`, `type`), else the row's."""
        return self.field_confidence.get(what, self.confidence)

    def arg(self, key: str) -> ArgSpec | None:
        for a in self.args:
            if a.key == key:
                return a
        return None


@dataclass(frozen=True, slots=True)
class ReplySpec:
    yaml_keys: tuple[str, ...]
    csv_fields: tuple[str, ...]
    confidence: Confidence

    @property
    def csv_field_count(self) -> int | None:
        """Fields after Topic,code; None when a trailing `name*` makes the count variable."""
        if any(f.endswith("*") for f in self.csv_fields):
            return None
        return len(self.csv_fields)


@dataclass(frozen=True, slots=True)
class Combination:
    """A move_type x goal combination the API version does not support (rule RP118)."""

    keys: tuple[str, ...]
    values: Mapping[str, str]
    confidence: Confidence
    note: str | None = None


@dataclass(frozen=True, slots=True)
class Example:
    kind: str  # request | yaml_response | csv_response | ...
    text: str
    valid: bool | None = None
    violation: str | None = None


@dataclass(frozen=True, slots=True)
class CommandSpec:
    name: str
    section: str
    group: str
    args: tuple[ArgSpec, ...]
    seq: Fact[bool]
    feedback: Fact[bool]
    replies: Mapping[ReplyKind, ReplySpec]
    modes: Fact[frozenset[str]]
    requires: Fact[frozenset[str]]
    persisted: Fact[bool]
    deprecated: Fact[bool]
    replaced_by: str | None = None
    since: str | None = None
    one_of: Fact[tuple[tuple[str, ...], ...]] | None = None
    unsupported: tuple[Combination, ...] = ()
    examples: tuple[Example, ...] = ()
    notes: str | None = None
    # How sure we are that `args` lists every key the controller knows: RP115 (unknown-argument) rests on it.
    args_complete: Fact[bool] = field(default_factory=lambda: Fact(True, Confidence.ASSUMED))
    # The longest an immediate Response may take before RP214, when this command is known to take longer than
    # the general threshold (Connect, EnterOperationMode); None: the configured threshold alone.
    slow_response_s: Fact[float] | None = None
    only_in: str | None = None  # a topic of another API version (e.g. '2.0'): named, not in this version
    _by_key: Mapping[str, ArgSpec] = field(default_factory=dict, repr=False)

    def arg(self, key: str) -> ArgSpec | None:
        return self._by_key.get(key)


@dataclass(frozen=True, slots=True)
class ErrorCode:
    code: int
    name: str
    confidence: Confidence
    meaning: str | None = None


@dataclass(frozen=True, slots=True)
class Formation:
    max_request_bytes: Fact[int]
    string_pattern: Fact[re.Pattern[str]]
    true_values: frozenset[str]
    false_values: frozenset[str]
    booleans_confidence: Confidence
    null_like: Fact[frozenset[str]]
    request_types: Fact[tuple[str, ...]]


@dataclass(frozen=True, slots=True)
class RuleMeta:
    code: str
    symbol: str
    severity: Severity
    rationale: str
    section: str
    live: bool
    bad: Any
    good: Any
    cell: str | None = None  # the cell model the examples run with (`demo`: the shipped demo cell)
    responsibility: str = "client"  # a key of Catalog.responsibilities: who must act on its findings


@dataclass(frozen=True, slots=True)
class Responsibility:
    """Who must act on a finding (catalog.yaml `responsibilities`): `client`, `controller`, `cell-model`, ..."""

    name: str
    label: str  # "the PLC / robot program"
    text: str  # one sentence: what it means that a finding is theirs


@dataclass(frozen=True, slots=True)
class Catalog:
    rules: tuple[RuleMeta, ...]
    by_code: Mapping[str, RuleMeta]
    by_symbol: Mapping[str, RuleMeta]
    responsibilities: Mapping[str, Responsibility] = field(default_factory=dict)

    def get(self, code_or_symbol: str) -> RuleMeta | None:
        return self.by_code.get(code_or_symbol.upper()) or self.by_symbol.get(code_or_symbol.lower())


@dataclass(frozen=True, slots=True)
class ApiSpec:
    version: str
    commands: Mapping[str, CommandSpec]
    formation: Formation
    conventions: Mapping[str, Fact[Any]]
    modes: tuple[Fact[str], ...]
    error_codes: Mapping[int, ErrorCode]
    error_policy: Mapping[str, Fact[int]]
    catalog: Catalog
    source_dir: Path
    overlay: str | None = None  # the rules overlay applied over rules/, if any (its path as given)
    _by_lower: Mapping[str, CommandSpec] = field(default_factory=dict, repr=False)
    _csv_topics: Mapping[str, tuple[CommandSpec, ReplyKind]] = field(default_factory=dict, repr=False)

    def command(self, topic: str) -> CommandSpec | None:
        """The command for a topic, case-insensitively (formation rule: topics are case-insensitive)."""
        return self._by_lower.get(topic.lower())

    def csv_topic(self, wire_topic: str) -> tuple[CommandSpec, ReplyKind] | None:
        """What a CSV reply's first field names: `Move` (Response), `MoveFeedback`, `MoveResult`."""
        return self._csv_topics.get(wire_topic.lower())

    def suggest_topic(self, topic: str) -> str | None:
        match = difflib.get_close_matches(topic.lower(), list(self._by_lower), n=1, cutoff=0.6)
        return self._by_lower[match[0]].name if match else None

    def error_name(self, code: int) -> str | None:
        e = self.error_codes.get(code)
        return e.name if e else None

    def policy_code(self, situation: str) -> int:
        fact = self.error_policy.get(situation)
        if fact is None:
            raise KeyError(f"rules: error_policy.{situation} is not defined")
        return fact.value

    def convention(self, name: str) -> Fact[Any] | None:
        return self.conventions.get(name)


def _reduce_frozen(obj: Any) -> tuple[Any, tuple[Any, ...]]:
    """Pickle by constructor: compiled (mypyc) frozen dataclasses refuse the field-by-field __setstate__, and the
    live checker sends the spec to its process by pickle."""
    return type(obj), tuple(getattr(obj, f.name) for f in dataclasses.fields(obj))


for _cls in [v for v in list(globals().values()) if isinstance(v, type) and v.__module__ == __name__
             and dataclasses.is_dataclass(v) and v.__dataclass_params__.frozen]:  # type: ignore[attr-defined]
    copyreg.pickle(_cls, _reduce_frozen)
