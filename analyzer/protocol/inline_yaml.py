"""Inline-YAML reading for RapidPlan lines: every scalar stays the exact string the peer wrote.

How this works: `load_flow(text)` first tries a hand-written parser for the flat flow mappings that make up
nearly all traffic (`{topic: Move, id: 7, data: {robot_name: r1, pose: [1, 2, 3, 0, 0, 0]}}`). It accepts only
a conservative subset (plain scalars of safe characters, simple quoted scalars, nested flow mappings and
sequences) and gives up on anything else. Then PyYAML's C parser reads the line as *events* and we build the
value ourselves: that keeps PyYAML's YAML 1.1 typing out (`yes`, `on`, `0x10`, `~` stay strings, as with
CBaseLoader), and lets us refuse what a request never needs and an attacker likes: anchors and aliases
(billion laughs), tags (`!!python/object`), nesting deeper than `MAX_DEPTH`, more than one document.

The fast path and the fallback agree on every input the fast path accepts (tests/test_inline_yaml.py proves it
with hypothesis). Errors are returned as `YamlFailure` values; no exception leaves this module.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Union

import yaml

Value = Union[str, list["Value"], dict[str, "Value"]]  # noqa: UP007  (a runtime alias; | cannot take strings)

MAX_DEPTH = 16

try:
    _LOADER: type = yaml.CBaseLoader
except AttributeError:  # PyYAML without libyaml: same events, slower
    _LOADER = yaml.BaseLoader


@dataclass(frozen=True, slots=True)
class YamlFailure:
    """The text is not a single inline-YAML value we accept; `reason` says why in a few words."""

    reason: str
    column: int | None = None


class _Bail(Exception):
    """Internal: the fast path does not handle this input; use the fallback."""


# The fast path turns a line made only of safe characters into JSON with C-speed string operations, then reads
# it with json.loads: drop the single spaces around flow indicators, put a quote on both sides of every
# indicator (so every scalar is quoted and empty mapping values become ""), and take the quotes off again next
# to '{', '}', '[' and ']'. Anything outside the subset (quotes, ':' without a space, '#', '&', '*', '!', tabs,
# runs of spaces, trailing commas, empty entries, '- ', more than MAX_DEPTH containers, non-ASCII) goes to the
# fallback, and so does any text json.loads refuses. Within the subset, YAML's flow rules and JSON's coincide
# once scalars are quoted; the agreement test (tests/test_inline_yaml.py) checks it on generated inputs.
#
# Every check is one C-level pass, ordered so the common line pays for as few as possible (this function is
# most of the cost of reading a line): the character set by bytes.translate, a ': ' becomes a \x01 marker (so
# one search finds any ':' without its space), the space checks run only when spaces survive compaction, and
# the empty-entry checks only when the JSON form holds an empty string, which each of them produces.
_SAFE_BYTES = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_.+-~/ {}[],:"
# In the JSON form, an empty container is `{""}` / `[""]`, standing where a value may: after ':', ',' or '['
# (or at the start), before ',', '}' or ']' (or at the end).
_STUCK_EMPTY = re.compile(r'(?<=[^:,\[])[{\[]""[}\]]|[{\[]""[}\]](?=[^,}\]])')
_json_loads: Callable[[str], Any]
try:  # orjson reads the JSON form about 4x faster than the standard library; either gives the same values
    from orjson import loads as _json_loads
except ImportError:  # pragma: no cover
    _json_loads = json.loads


def _fast(text: str) -> Value:
    if not text.isascii() or text.encode().translate(None, _SAFE_BYTES):
        raise _Bail
    if text.count("{") + text.count("[") > MAX_DEPTH:
        raise _Bail
    c = text.strip(" ")
    if c[:1] != "{":
        raise _Bail
    c = c.replace(": ", "\x01")
    if ":" in c:  # a ':' without its space: not a key indicator in YAML (the vendor's {code:1004} among them)
        raise _Bail
    c = c.replace(", ", ",")
    if " " in c:  # spaces left: around brackets, or inside scalars (those stay)
        # A run of spaces (in `text`: compaction shortens it) or '- ' (PyYAML reads '-' as a scalar's start whenever a non-space follows; only
        # '- ', a block-sequence entry, needs the fallback) always leaves a space behind compaction.
        if "  " in text or "- " in c:
            raise _Bail
        c = c.replace(" ,", ",").replace(" \x01", "\x01").replace("{ ", "{").replace(" }", "}").replace(
            "[ ", "[").replace(" ]", "]")
    js = (c.replace("{", '{"').replace("}", '"}').replace("[", '["').replace("]", '"]')
          .replace(",", '","').replace("\x01", '":"')
          .replace('"{', "{").replace('}"', "}").replace('"[', "[").replace(']"', "]"))
    if '""' in js:  # an empty value, an empty container, or an empty entry the fallback must judge
        if ",}" in c or ",]" in c or "[," in c or "{," in c or ",," in c or "{\x01" in c or ",\x01" in c:
            raise _Bail
        if _STUCK_EMPTY.search(js):  # `p{}1`: an empty container glued to a scalar, which YAML refuses
            raise _Bail
        js = js.replace('{""}', "{}").replace('[""]', "[]")
    try:
        out = _json_loads(js)
    except ValueError:
        raise _Bail from None
    if not isinstance(out, dict):
        raise _Bail
    return out


def _fallback(text: str) -> Value | YamlFailure:
    stack: list[list[Value] | dict[str, Value]] = []
    keys: list[str | None] = []
    root: Value | None = None
    documents = 0
    try:
        for ev in yaml.parse(text, Loader=_LOADER):
            if isinstance(ev, yaml.AliasEvent):
                return YamlFailure("aliases are not allowed")
            anchor = getattr(ev, "anchor", None)
            tag = getattr(ev, "tag", None)
            if anchor is not None:
                return YamlFailure("anchors are not allowed")
            if tag is not None and tag != "!":
                return YamlFailure(f"tags are not allowed ({tag})")
            value: Value | None = None
            if isinstance(ev, yaml.DocumentStartEvent):
                documents += 1
                if documents > 1:
                    return YamlFailure("more than one document")
                continue
            if isinstance(ev, yaml.ScalarEvent):
                value = ev.value
            elif isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                if len(stack) >= MAX_DEPTH:
                    return YamlFailure(f"nested deeper than {MAX_DEPTH} levels")
                container: list[Value] | dict[str, Value] = (
                    {} if isinstance(ev, yaml.MappingStartEvent) else []
                )
                if not stack and not ev.flow_style:
                    return YamlFailure("not an inline (flow) mapping")
                err = _attach(stack, keys, container)
                if err:
                    return err
                if not stack:
                    root = container
                stack.append(container)
                keys.append(None)
                continue
            elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                stack.pop()
                keys.pop()
                continue
            else:
                continue
            if not stack:
                root = value
                continue
            err = _attach(stack, keys, value)
            if err:
                return err
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        problem = getattr(exc, "problem", None) or "invalid YAML"
        return YamlFailure(str(problem), None if mark is None else mark.column + 1)
    except (RecursionError, MemoryError, ValueError):  # pragma: no cover - defensive
        return YamlFailure("unreadable YAML")
    if root is None:
        return YamlFailure("empty line")
    return root


def _attach(
    stack: list[list[Value] | dict[str, Value]], keys: list[str | None], value: Value
) -> YamlFailure | None:
    if not stack:
        return None
    top = stack[-1]
    if isinstance(top, list):
        top.append(value)
        return None
    k = keys[-1]
    if k is None:
        if not isinstance(value, str):
            return YamlFailure("a mapping key must be a scalar")
        keys[-1] = value
        return None
    top[k] = value
    keys[-1] = None
    return None


def load_flow(text: str) -> Value | YamlFailure:
    """Read one inline-YAML value, every scalar as its exact string; a YamlFailure when it is not one."""
    try:
        return _fast(text)
    except _Bail:
        pass
    except RecursionError:  # pragma: no cover - MAX_DEPTH makes this unreachable
        pass
    return _fallback(text)


def load_flow_fallback(text: str) -> Value | YamlFailure:
    """The fallback path alone (for tests and the benchmark's baseline comparison)."""
    return _fallback(text)


def load_flow_fast(text: str) -> Value | None:
    """The fast path alone: None where it gives up (for tests)."""
    try:
        return _fast(text)
    except _Bail:
        return None
