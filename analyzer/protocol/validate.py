"""Formation validation of a request against the spec: the RP1xx rules, as data for checker and simulator.

`check_line(line, spec)` takes a framed client line (terminator, size, bytes) and returns a `CheckedRequest`:
the parsed `Request` (or None), its `CommandSpec`, the arguments coerced to Python values with defaults filled
in (what the controller would act on), and every `Violation`. `Violation.rejects` says whether the controller
refuses the request for it (formation rules 2, 4 and 6 of section 3.2.1); the rest (an unknown key that is
ignored, a missing CR, a deprecated topic) are accepted but worth a warning.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from analyzer.protocol.framer import Line, Terminator
from analyzer.protocol.inline_yaml import Value
from analyzer.protocol.messages import ParseError, Request
from analyzer.protocol.parse import decode, parse_request
from analyzer.protocol.spec import ApiSpec, ArgSpec, ArgType, CommandSpec, Confidence, Fact

# Every catalog rule a Violation of check_line can carry (the RP1xx family), and of those, the ones whose
# violation makes the controller refuse the request (RP102: it drops it and closes the connection).
FORMATION_RULES = (
    "missing-crlf",
    "request-too-long",
    "not-inline-yaml",
    "missing-topic",
    "unknown-topic",
    "invalid-request-type",
    "invalid-id",
    "missing-required-argument",
    "invalid-argument-value",
    "argument-out-of-range",
    "invalid-string-characters",
    "invalid-boolean",
    "null-like-string",
    "unknown-argument",
    "deprecated-topic",
    "non-ascii",
    "unsupported-move-combination",
)
_ACCEPTED_ANYWAY = frozenset({"missing-crlf", "null-like-string", "unknown-argument", "deprecated-topic"})
REJECTING = frozenset(FORMATION_RULES) - _ACCEPTED_ANYWAY


@dataclass(frozen=True, slots=True)
class Violation:
    rule: str  # the catalog symbol, e.g. "invalid-boolean"
    message: str
    key: str | None = None  # dotted path of the offending key, e.g. "data.trigger.enable"
    expected: str | None = None
    got: str | None = None
    confidence: Confidence = Confidence.DOCUMENTED

    @property
    def rejects(self) -> bool:
        return self.rule in REJECTING


@dataclass(frozen=True, slots=True)
class CheckedRequest:
    request: Request | None
    command: CommandSpec | None
    args: dict[str, Any] = field(default_factory=dict)
    violations: tuple[Violation, ...] = ()

    @property
    def rejected(self) -> bool:
        return any(v.rejects for v in self.violations)

    @property
    def dropped(self) -> bool:
        """Too long: the controller discards it unanswered and closes the connection (section 3.1)."""
        return any(v.rule == "request-too-long" for v in self.violations)

    @property
    def rejecting(self) -> tuple[Violation, ...]:
        return tuple(v for v in self.violations if v.rejects)


_NUM_CHARS = frozenset("0123456789+-.eE")
_PRINTABLE_ASCII = bytes(range(32, 127))


def _as_int(s: str) -> int | None:
    t = s[1:] if s[:1] in "+-" else s
    if t.isdigit() and t.isascii():
        return int(s)
    return None


def _as_float(s: str) -> float | None:
    if not s or not set(s) <= _NUM_CHARS or not any(c.isdigit() for c in s):
        return None  # also keeps out 'nan', 'inf', '.inf', '0x10'
    try:
        return float(s)
    except ValueError:
        return None


def _show(v: Value) -> str:
    text = v if isinstance(v, str) else repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


class _Validator:
    __slots__ = ("out", "spec")

    def __init__(self, spec: ApiSpec) -> None:
        self.spec = spec
        self.out: list[Violation] = []

    def add(self, rule: str, message: str, key: str | None = None, expected: str | None = None,
            got: str | None = None, confidence: Confidence = Confidence.DOCUMENTED) -> None:
        self.out.append(Violation(rule, message, key, expected, got, confidence))

    # -- arguments -------------------------------------------------------------------------------------

    def args(self, provided: dict[str, Value], specs: tuple[ArgSpec, ...], by_key: dict[str, ArgSpec] | None,
             prefix: str, complete: Fact[bool] | None = None, optional: tuple[str, ...] = ()) -> dict[str, Any]:
        """`complete`: how sure we are that `specs` is every key there is (RP115 rests on it; a list known to be
        incomplete reports no unknown key). `optional`: keys not required here (a CombinedMove segment's)."""
        by_key = by_key if by_key is not None else {a.key: a for a in specs}
        out: dict[str, Any] = {}
        unknown = [k for k in provided if k not in by_key]
        for a in specs:
            if a.key in provided:
                value = self.value(provided[a.key], a, f"{prefix}{a.key}")
                if value is not _INVALID:
                    out[a.key] = value
            elif a.required and a.key not in optional:
                near = difflib.get_close_matches(a.key, unknown, n=1, cutoff=0.6)
                hint = f" ('{near[0]}' looks like a misspelling)" if near else ""
                self.add("missing-required-argument", f"required argument '{a.key}' is missing{hint}",
                         f"{prefix}{a.key}", a.type.value, near[0] if near else None, a.conf("required"))
            elif a.default is not None:
                out[a.key] = a.default
        if complete is not None and not complete.value:
            return out
        # "Irrelevant keys are ignored" is documented; that this key is irrelevant rests on our argument list.
        conf = min(Confidence.DOCUMENTED, complete.confidence) if complete is not None else Confidence.ASSUMED
        for k in unknown:
            near = difflib.get_close_matches(k, list(by_key), n=1, cutoff=0.6)
            hint = f"; did you mean '{near[0]}'? It falls back to its default" if near else ""
            self.add("unknown-argument", f"'{k}' is not an argument of this topic and is ignored{hint}",
                     f"{prefix}{k}", near[0] if near else None, k, conf)
        return out

    def value(self, v: Value, a: ArgSpec, key: str) -> Any:
        t = a.type
        conf_type = a.conf("type")
        if t is ArgType.ANY:
            return v
        if a.accepted and isinstance(v, str) and v in a.accepted:
            return v  # a site's controller accepted exactly this value (rules overlay)
        if t is ArgType.MAPPING:
            if not isinstance(v, dict):
                self.add("invalid-argument-value", f"'{key}' must be a mapping", key, "mapping", _show(v), conf_type)
                return _INVALID
            return self.args(v, a.args, None, f"{key}.", Fact(True, a.conf("type"))) if a.args else v
        if t is ArgType.SEGMENTS:
            return self.segments(v, a, key)
        if t in (ArgType.POSE, ArgType.FLOATS, ArgType.NAMES):
            return self.listing(v, a, key)
        if not isinstance(v, str):
            self.add("invalid-argument-value", f"'{key}' must be a single value", key, t.value, _show(v), conf_type)
            return _INVALID
        if t is ArgType.NAME:
            return self.name(v, a, key)
        if t is ArgType.TEXT:
            return v
        if t is ArgType.BOOL:
            f = self.spec.formation
            low = v.lower()  # section 3.2.2: "integers or case insensitive strings"
            if low in f.true_values:
                return True
            if low in f.false_values:
                return False
            conf = f.booleans_confidence
            if _as_int(v) is not None:
                # Integers are accepted; the seed lists only 1 and 0, so what another integer means is our guess.
                conf = min(conf, Confidence.INFERRED)
            self.add("invalid-boolean", f"'{key}' is {v!r}, not an accepted boolean spelling", key,
                     "y|yes|true|on|1 or n|no|false|off|0 (any case)", v, conf)
            return _INVALID
        if t is ArgType.ENUM:
            low = v.lower()
            for allowed in a.allowed or ():
                if allowed.lower() == low:
                    return allowed
            if low in a.aliases:
                return a.aliases[low]
            self.add("invalid-argument-value", f"'{key}' is {v!r}, not one of {', '.join(a.allowed or ())}",
                     key, "|".join(a.allowed or ()), v, a.conf("allowed"))
            return _INVALID
        if t is ArgType.INT:
            n: float | int | None = _as_int(v)
            if n is None:
                self.add("invalid-argument-value", f"'{key}' is {v!r}, not an integer", key, "int", v, conf_type)
                return _INVALID
        else:  # FLOAT
            n = _as_float(v)
            if n is None:
                self.add("invalid-argument-value", f"'{key}' is {v!r}, not a number", key, "number", v, conf_type)
                return _INVALID
        if a.range is not None:
            lo, hi = a.range
            if (lo is not None and n < lo) or (hi is not None and n > hi):
                span = f"[{'' if lo is None else _num(lo)}, {'' if hi is None else _num(hi)}]"
                self.add("argument-out-of-range", f"'{key}' is {v}, outside {span}", key, span, v, a.conf("range"))
                return _INVALID
        return n

    def name(self, v: str, a: ArgSpec, key: str) -> Any:
        f = self.spec.formation
        if v in f.null_like.value:
            self.add("null-like-string", f"'{key}' is {v!r}: looked up literally as a name, so it fails *_NOT_FOUND",
                     key, "a name", v, f.null_like.confidence)
            return v
        if not f.string_pattern.value.match(v):
            bad = "".join(sorted({c for c in v if not (c.isascii() and (c.isalnum() or c in "-_"))}))
            self.add("invalid-string-characters", f"'{key}' contains {bad!r}: strings may hold only letters, "
                     "digits, '-' and '_'", key, "[A-Za-z0-9_-]", v, f.string_pattern.confidence)
            return _INVALID
        if a.allowed and v not in a.allowed:
            self.add("invalid-argument-value", f"'{key}' is {v!r}, not one of {', '.join(a.allowed)}", key,
                     "|".join(a.allowed), v, a.conf("allowed"))
            return _INVALID
        return v

    def segments(self, v: Value, a: ArgSpec, key: str) -> Any:
        """Each element is the data of another command (CombinedMove's moves are Move segments)."""
        cmd = self.spec.command(a.segment_of or "")
        if not isinstance(v, list) or not v:
            self.add("invalid-argument-value", f"'{key}' must be a non-empty list of segments", key,
                     "[{...}, ...]", _show(v), a.conf("type"))
            return _INVALID
        if cmd is None:  # the loader rejects a segment_of that names no command
            return v
        if a.max_items is not None and len(v) > a.max_items:
            self.add("argument-out-of-range", f"'{key}' has {len(v)} segments, at most {a.max_items} are accepted",
                     key, f"<= {a.max_items} segments", str(len(v)), a.conf("max_items"))
            return _INVALID
        specs = tuple(x for x in cmd.args if x.key not in a.segment_without)
        out = []
        for i, seg in enumerate(v):
            where = f"{key}[{i}]"
            if not isinstance(seg, dict):
                self.add("invalid-argument-value", f"'{where}' must be a mapping of {cmd.name} arguments", where,
                         "mapping", _show(seg), a.conf("type"))
                return _INVALID
            coerced = self.args(seg, specs, None, f"{where}.", cmd.args_complete, a.segment_optional)
            self.command_rules(cmd, seg, coerced, f"{where}.")
            out.append(coerced)
        return out

    def command_rules(self, cmd: CommandSpec, provided: Mapping[str, Value], args: Mapping[str, Any],
                      prefix: str) -> None:
        """The command-level rules: exactly one key of each `one_of` group; no unsupported combination."""
        if cmd.one_of is not None:
            for group in cmd.one_of.value:
                present = [k for k in group if k in provided]
                if not present:
                    self.add("missing-required-argument", f"one of {', '.join(group)} is required",
                             prefix + group[0], " | ".join(group), None, cmd.one_of.confidence)
                elif len(present) > 1:
                    self.add("invalid-argument-value", f"exactly one of {', '.join(group)} may be given, got "
                             f"{', '.join(present)}", prefix + present[1], " | ".join(group), ", ".join(present),
                             cmd.one_of.confidence)
        for combo in cmd.unsupported:
            if all(k in provided for k in combo.keys) and all(
                str(args.get(k, "")).lower() == val.lower() for k, val in combo.values.items()
            ):
                what = ", ".join([*combo.keys, *(f"{k}: {val}" for k, val in combo.values.items())])
                note = f" ({combo.note})" if combo.note else ""
                self.add("unsupported-move-combination", f"{cmd.name} does not support {what} in 2.4{note}",
                         prefix + combo.keys[0] if combo.keys else None, None, what, combo.confidence)

    def listing(self, v: Value, a: ArgSpec, key: str) -> Any:
        t = a.type
        if not isinstance(v, list):
            self.add("invalid-argument-value", f"'{key}' must be a list", key, t.value, _show(v), a.conf("type"))
            return _INVALID
        length = 6 if t is ArgType.POSE else a.length
        if length is not None and len(v) != length:
            self.add("invalid-argument-value", f"'{key}' has {len(v)} values, expected {length}", key,
                     f"{length} values", str(len(v)), a.conf("length"))
            return _INVALID
        if t is ArgType.NAMES:
            names = []
            for i, item in enumerate(v):
                if not isinstance(item, str):
                    self.add("invalid-argument-value", f"'{key}[{i}]' must be a name", f"{key}[{i}]", "name",
                             _show(item), a.conf("type"))
                    return _INVALID
                r = self.name(item, a, f"{key}[{i}]")
                if r is _INVALID:
                    return _INVALID
                names.append(r)
            return names
        nums = []
        for i, item in enumerate(v):
            x = _as_float(item) if isinstance(item, str) else None
            if x is None:
                self.add("invalid-argument-value", f"'{key}[{i}]' is {_show(item)}, not a number", f"{key}[{i}]",
                         "number", _show(item), a.conf("type"))
                return _INVALID
            nums.append(x)
        return nums


class _Invalid:
    __slots__ = ()


_INVALID: Any = _Invalid()


def _num(x: float) -> str:
    return str(int(x)) if x == int(x) else str(x)


def validate_request(req: Request, spec: ApiSpec) -> CheckedRequest:
    """Formation rules of section 3.2 for one parsed request."""
    v = _Validator(spec)
    topic = req.topic
    if topic is None:
        v.add("missing-topic", "the request has no 'topic' key", "topic")
        return CheckedRequest(req, None, {}, tuple(v.out))
    if not isinstance(topic, str) or not topic:
        v.add("missing-topic", "'topic' is not a topic name", "topic", "a topic name", _show(topic))
        return CheckedRequest(req, None, {}, tuple(v.out))
    cmd = spec.command(topic)
    if cmd is not None and cmd.only_in is not None:
        # That it is gone rests on the 2.4 contents not listing it; a controller that still answers it outweighs us.
        v.add("unknown-topic", f"{cmd.name} is a {cmd.only_in} topic, not in the {spec.version} API", "topic", None,
              topic, Confidence.INFERRED)
        return CheckedRequest(req, None, {}, tuple(v.out))
    if cmd is None:
        near = spec.suggest_topic(topic)
        hint = f"; did you mean {near}?" if near else ""
        v.add("unknown-topic", f"topic '{topic}' is not in the {spec.version} API{hint}", "topic", near, topic)
        return CheckedRequest(req, None, {}, tuple(v.out))
    if cmd.deprecated.value:
        by = f"; use {cmd.replaced_by}" if cmd.replaced_by else ""
        v.add("deprecated-topic", f"{cmd.name} is deprecated{by}", "topic", cmd.replaced_by, topic,
              cmd.deprecated.confidence)
    if req.type is not None:
        types = spec.formation.request_types
        if not (isinstance(req.type, str) and req.type.lower() in {t.lower() for t in types.value}):
            v.add("invalid-request-type", f"type is {_show(req.type)}, the only request type is Command", "type",
                  "Command", _show(req.type), types.confidence)
    if req.id is not None and not isinstance(req.id, str):
        v.add("invalid-id", "id must be an int or a string", "id", "int or string", _show(req.id))
    for k in req.extra_keys:
        v.add("unknown-argument", f"top-level key '{k}' is not part of a request and is ignored", k, None, k)
    data = req.data
    provided: dict[str, Value]
    if data is None or data == "":
        provided = {}
    elif isinstance(data, dict):
        provided = data
    else:
        v.add("invalid-argument-value", "'data' must be a mapping of arguments", "data", "mapping", _show(data))
        return CheckedRequest(req, cmd, {}, tuple(v.out))
    args = v.args(provided, cmd.args, dict(cmd._by_key), "data.", cmd.args_complete)
    v.command_rules(cmd, provided, args, "data.")
    return CheckedRequest(req, cmd, args, tuple(v.out))


def check_line(line: Line, spec: ApiSpec) -> CheckedRequest:
    """All formation rules for one framed client line: transport-level ones, then parse, then arguments."""
    early: list[Violation] = []
    f = spec.formation
    if not line.complete or line.offset + len(line.data) >= f.max_request_bytes.value:
        # Decided from the size against rules/, not from the recording framer's flag (its default limit).
        limit = f.max_request_bytes
        early.append(Violation("request-too-long", f"request of {line.offset + len(line.data)}+ bytes: the "
                               f"controller drops requests of {limit.value} bytes or more and closes the connection",
                               None, f"< {limit.value} bytes", str(line.offset + len(line.data)),
                               # "less than 2KB" is documented; only where between 2000 and 2048 bytes the
                               # limit falls is assumed, and a line flagged here is past both readings.
                               Confidence.DOCUMENTED))
        return CheckedRequest(None, None, {}, tuple(early))
    if line.terminator is not Terminator.CRLF:
        how = {Terminator.LF: "LF only", Terminator.CR: "CR only", Terminator.NONE: "no terminator before close"}
        early.append(Violation("missing-crlf", f"line ends with {how[line.terminator]}, not CRLF", None, "CRLF",
                               line.terminator.label, Confidence.DOCUMENTED))
    data = line.data
    outside = data.translate(None, _PRINTABLE_ASCII)
    if outside:
        bad = sorted(set(outside))
        shown = " ".join(f"0x{b:02x}" for b in bad[:6])
        early.append(Violation("non-ascii", f"bytes outside printable ASCII: {shown}", None, "printable ASCII",
                               shown, Confidence.INFERRED))
    if not data.strip():
        return CheckedRequest(None, None, {}, tuple(early))  # an empty line: nothing to parse or answer
    parsed = parse_request(decode(data))
    if isinstance(parsed, ParseError):
        early.append(Violation("not-inline-yaml", f"not one inline-YAML mapping ({parsed.reason})", None,
                               "{topic: ..., data: {...}}", _show(decode(data))))
        return CheckedRequest(None, None, {}, tuple(early))
    checked = validate_request(parsed, spec)
    if early:
        return CheckedRequest(checked.request, checked.command, checked.args, (*early, *checked.violations))
    return checked
