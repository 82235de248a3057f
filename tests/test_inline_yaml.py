from __future__ import annotations

import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from analyzer.protocol.inline_yaml import (
    MAX_DEPTH,
    YamlFailure,
    load_flow,
    load_flow_fallback,
    load_flow_fast,
)

# Scalars of the kinds RapidPlan traffic carries, including YAML 1.1 traps that must keep their spelling.
scalars = st.one_of(
    st.sampled_from(["null", "~", "yes", "No", "on", "OFF", "0x10", "1e3", "-0.5", "007", "true", "", "a b",
                     "robot_1", "home-2", "'q'", "'null'", '"dq"', ".5", "+3", "-", "1:2", "x#y"]),
    st.from_regex(r"[A-Za-z0-9_.+\-~/ ]{1,12}", fullmatch=True),
    st.floats(allow_nan=False, allow_infinity=False, width=32).map(lambda f: f"{f:g}"),
)
keys = st.from_regex(r"[a-z_][a-z0-9_]{0,10}", fullmatch=True)


def render(value: object) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k}: {render(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(render(v) for v in value) + "]"
    return str(value)


values = st.recursive(
    scalars,
    lambda inner: st.one_of(st.lists(inner, max_size=6), st.dictionaries(keys, inner, max_size=5)),
    max_leaves=20,
)
requests = st.dictionaries(keys, values, min_size=1, max_size=6)


@settings(max_examples=1000, deadline=None)
@given(requests, st.sampled_from(["", " ", ","]))
def test_fast_path_agrees_with_fallback_and_cbaseloader(mapping: dict, tail: str) -> None:
    text = render(mapping)
    if tail == ",":
        text = text[:-1] + ",}" if text != "{}" else text
    elif tail:
        text = text + tail
    fast = load_flow_fast(text)
    slow = load_flow_fallback(text)
    if fast is not None:
        assert fast == slow
        assert fast == yaml.load(text, Loader=yaml.CBaseLoader)


def test_fast_path_takes_typical_traffic() -> None:
    for line in [
        "{topic: Move, id: 7, data: {robot_name: robot1, target: home, speed: 0.5}}",
        "{topic: Move, type: Response, id: 7, data: {seq: 12}}",
        "{topic: GetJointConfiguration, type: Response, data: {joints: [0, -90.5, 90, 0, 1e-3, 0]}}",
        "{topic: SetResponseType,data: {response_type: csv}}",
    ]:
        assert load_flow_fast(line) is not None, line


def test_yaml_11_spellings_stay_strings() -> None:
    assert load_flow("{a: yes, b: on, c: 0x10, d: 1e3, e: ~, f: null, g: ''}") == {
        "a": "yes", "b": "on", "c": "0x10", "d": "1e3", "e": "~", "f": "null", "g": ""}


def test_hostile_inputs_are_refused_not_raised() -> None:
    laughs = "{a: &a [x, x], b: &b [*a, *a], c: &c [*b, *b], d: [*c, *c]}"
    assert isinstance(load_flow(laughs), YamlFailure)
    assert isinstance(load_flow("{a: !!python/object/apply:os.system [ls]}"), YamlFailure)
    deep = "{a: " * (MAX_DEPTH + 5) + "x" + "}" * (MAX_DEPTH + 5)
    assert isinstance(load_flow(deep), YamlFailure)
    assert isinstance(load_flow("[" * 10_000), YamlFailure)
    assert isinstance(load_flow("{a: b}{c: d}"), YamlFailure)
    assert isinstance(load_flow("\x00\x01\x02"), (YamlFailure, str))


@pytest.mark.parametrize("text", ["{target: p{}1}", "{a{}a: }", "{-: a[{}--}", "{a: x[]}", "{a: []x}"])
def test_an_empty_container_glued_to_a_scalar_is_what_yaml_says(text: str) -> None:
    """The fast path once read `{target: p{}1}` as target 'p{}1'; YAML refuses it (found by a review)."""
    assert load_flow_fast(text) is None
    assert load_flow(text) == load_flow_fallback(text)


def test_every_short_line_over_the_indicators_reads_as_the_fallback_does() -> None:
    """Exhaustive over '{}[],: a-' up to 6 characters: wherever the fast path answers, the fallback agrees."""
    import itertools

    for n in range(1, 7):
        for chars in itertools.product("{}[],: a-", repeat=n):
            text = "{" + "".join(chars)
            fast = load_flow_fast(text)
            if fast is not None:
                assert fast == load_flow_fallback(text), text
