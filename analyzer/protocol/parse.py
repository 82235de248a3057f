"""Turning one line into a `Request` or a `Reply`: the one parser every part of the product uses.

Requests are inline-YAML mappings (`inline_yaml.load_flow`). Replies are YAML mappings (starting with `{`) or CSV
(`Topic,code,...`, `TopicFeedback,code,...`, `TopicResult,code,...`). The vendor's own error example writes
`error: {code:1004,msg:FAILED_TO_CLEAR_FAULTS}` without spaces, which YAML reads as keys `code:1004` with empty
values; we split such keys back into key and value, as a real client must.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from analyzer.protocol.inline_yaml import Value, YamlFailure, load_flow, load_flow_fast
from analyzer.protocol.messages import (
    ParseError,
    Reply,
    ReplyFormat,
    ReplyKind,
    Request,
    new_reply,
    new_request,
)

if TYPE_CHECKING:
    from analyzer.protocol.spec import ApiSpec

_REQUEST_KEYS = ("topic", "type", "id", "data")
_REQUEST_KEY_SET = frozenset(_REQUEST_KEYS)
_KIND_BY_WIRE = {**{k.value.lower(): k for k in ReplyKind}, **{k.value: k for k in ReplyKind}}
_CSV_SUFFIXES = (("Feedback", ReplyKind.FEEDBACK), ("Result", ReplyKind.DELAYED))


def decode(data: bytes) -> str:
    """Bytes of a line as text. Non-ASCII bytes are a formation finding of their own (non-ascii); here they
    only must not stop parsing, so undecodable bytes become U+FFFD."""
    try:
        return data.decode("ascii")
    except UnicodeDecodeError:
        return data.decode("utf-8", "replace")


def parse_request(text: str) -> Request | ParseError:
    value = load_flow(text)
    if isinstance(value, YamlFailure):
        return ParseError("not-inline-yaml", value.reason, value.column)
    if not isinstance(value, dict):
        return ParseError("not-inline-yaml", "not a mapping")
    get = value.get
    extra = () if value.keys() <= _REQUEST_KEY_SET else tuple(k for k in value if k not in _REQUEST_KEY_SET)
    return new_request(get("topic"), get("type"), get("id"), get("data"), extra)


def _fix_colon_pairs(mapping: dict[str, Value]) -> dict[str, Value]:
    """`{code:1004,msg:X}` reads as {'code:1004': '', 'msg:X': ''}: split those keys (vendor quirk Q1)."""
    if not any(v == "" and ":" in k for k, v in mapping.items()):
        return mapping
    out: dict[str, Value] = {}
    for k, v in mapping.items():
        if v == "" and ":" in k:
            key, _, val = k.partition(":")
            out[key.strip()] = val.strip()
        else:
            out[k] = v
    return out


def _digits(s: str) -> bool:
    """Only ASCII digits: str.isdigit() is also true for '²' and other digits int() refuses."""
    return s.isascii() and s.isdigit()


def _int(value: Value | None) -> int | None:
    if not isinstance(value, str):
        return None
    s = value.strip()
    if s[:1] in "+-":
        return int(s) if _digits(s[1:]) else None
    return int(s) if _digits(s) else None


def parse_reply(text: str, spec: ApiSpec | None = None) -> Reply | ParseError:
    """Parse one controller line. With a spec, CSV fields are named and CSV topics are resolved exactly."""
    stripped = text.lstrip(" ")
    if stripped.startswith("{"):
        return _parse_yaml_reply(text, spec)
    return _parse_csv_reply(text, spec)


# A key written right after '{' or ',' with no space after its colon: the vendor's `{code:1004,msg:X}`.
_TIGHT_KEY = re.compile(r"([{,] ?[A-Za-z_][A-Za-z0-9_]*):(?! )")


def _parse_yaml_reply(text: str, spec: ApiSpec | None) -> Reply | ParseError:
    value: Value | YamlFailure | None = load_flow_fast(text)
    quirk = False
    if value is None:  # not the fast path's subset: perhaps the vendor quirk, else the full reader
        quirk = text.count(":") != text.count(": ")
        if quirk:
            # Give such keys their space back, so the line reads as the controller meant it (and takes the
            # fast path); whatever the rewrite does not cover is split by _fix_colon_pairs below.
            text = _TIGHT_KEY.sub(r"\1: ", text)
        value = load_flow(text)
    if isinstance(value, YamlFailure):
        return ParseError("malformed-response", value.reason, value.column)
    if not isinstance(value, dict):
        return ParseError("malformed-response", "not a mapping")
    if quirk:
        value = _fix_colon_pairs(value)
    get = value.get
    topic = get("topic")
    if not isinstance(topic, str) or not topic:
        return ParseError("malformed-response", "no topic")
    wire_kind = get("type")
    kind = (_KIND_BY_WIRE.get(wire_kind) or _KIND_BY_WIRE.get(wire_kind.lower())) if isinstance(wire_kind, str) \
        else None
    if kind is None:
        return ParseError("malformed-response", f"type is {wire_kind!r}, not Response/Feedback/DelayedResponse")
    code = 0
    msg: str | None = None
    error = value.get("error")
    if error is not None:
        if not isinstance(error, dict):
            return ParseError("malformed-response", "error is not a mapping")
        if quirk:
            error = _fix_colon_pairs(error)
        parsed = _int(error.get("code"))
        if parsed is None:
            return ParseError("malformed-response", "error.code is not an integer")
        code = parsed
        m = error.get("msg")
        msg = m if isinstance(m, str) else None
    data = value.get("data")
    if data is None:
        data = {}
    if not isinstance(data, dict):
        return ParseError("malformed-response", "data is not a mapping")
    seq_value = data.get("seq") if "seq" in data else get("seq")
    seq = int(seq_value) if type(seq_value) is str and _digits(seq_value) else _int(seq_value)
    if seq_value is not None and seq is None:
        return ParseError("malformed-response", "seq is not an integer")
    name = topic
    if spec is not None:
        cmd = spec.command(topic)
        if cmd is not None:
            name = cmd.name
    return new_reply(name, kind, ReplyFormat.YAML, code, msg, value.get("id"), seq, data, (), topic)


def _parse_csv_reply(text: str, spec: ApiSpec | None) -> Reply | ParseError:
    parts = text.split(",")
    if " " in text or "\t" in text:
        parts = [p.strip() for p in parts]
    if len(parts) < 2:
        return ParseError("malformed-response", "neither a YAML mapping nor Topic,code CSV")
    wire_topic = parts[0]
    raw_code = parts[1]
    code = int(raw_code) if _digits(raw_code) else _int(raw_code)
    if code is None or not wire_topic.isidentifier() or not wire_topic.isascii():
        return ParseError("malformed-response", "neither a YAML mapping nor Topic,code CSV")
    fields = tuple(parts[2:])
    resolved = spec.csv_topic(wire_topic) if spec is not None else None
    if resolved is None:
        topic, kind = _resolve_csv_topic(wire_topic)
        return new_reply(topic, kind, ReplyFormat.CSV, code, None, None, None, {}, fields, wire_topic)
    cmd, kind = resolved
    reply_spec = cmd.replies.get(kind)
    names = reply_spec.csv_fields if reply_spec is not None else ()
    if code != 0 and kind is not ReplyKind.RESPONSE and fields and "seq" in names:
        names = ("seq",)  # a failed Feedback/DelayedResponse keeps only its seq
    data = _name_fields(names, fields) if fields else {}
    raw_seq = data.get("seq")
    seq = _int(raw_seq) if isinstance(raw_seq, str) else None
    return new_reply(cmd.name, kind, ReplyFormat.CSV, code, None, None, seq, data, fields, wire_topic)


def _resolve_csv_topic(wire_topic: str) -> tuple[str, ReplyKind]:
    """Without a spec (or for a topic it does not know): go by the suffix alone."""
    for suffix, kind in _CSV_SUFFIXES:
        if wire_topic.endswith(suffix) and len(wire_topic) > len(suffix):
            return wire_topic[: -len(suffix)], kind
    return wire_topic, ReplyKind.RESPONSE


def _name_fields(names: tuple[str, ...], fields: tuple[str, ...]) -> dict[str, Value]:
    out: dict[str, Value] = {}
    for i, name in enumerate(names):
        if name.endswith("*"):
            out[name[:-1]] = list(fields[i:])
            break
        if i < len(fields):
            out[name] = fields[i]
    return out
