"""Every example string of the spec is a test case: requests validate as the doc says, replies parse."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
import yaml

from analyzer.protocol.framer import LineFramer
from analyzer.protocol.loader import load_spec
from analyzer.protocol.messages import Reply
from analyzer.protocol.parse import parse_reply
from analyzer.protocol.validate import CheckedRequest, check_line
from tests.conftest import SHARED_SPEC

SPEC = load_spec()


def check(text: str) -> CheckedRequest:
    (line,) = LineFramer().feed(text.encode() + b"\r\n")
    return check_line(line, SPEC)


def _rules_examples() -> Iterator[Any]:
    for cmd in SPEC.commands.values():
        for i, ex in enumerate(cmd.examples):
            yield pytest.param(cmd.name, ex, id=f"{cmd.name}[{i}]")


@pytest.mark.parametrize(("topic", "example"), list(_rules_examples()))
def test_rules_examples(topic: str, example: Any) -> None:
    if example.kind == "request":
        checked = check(example.text)
        assert checked.command is not None and checked.command.name == topic
        rules = [v.rule for v in checked.violations]
        if example.valid is True:
            assert not checked.rejected, rules
        if example.valid is False:
            assert checked.rejected, example.text
        if example.violation:
            assert example.violation in rules
    elif example.kind.endswith("response"):
        reply = parse_reply(example.text, SPEC)
        assert isinstance(reply, Reply), reply
        assert reply.topic == topic


def _walk_examples(node: object) -> Iterator[tuple[str, str]]:
    """Every {kind:, text:} pair anywhere in a spec file."""
    if isinstance(node, dict):
        if isinstance(node.get("kind"), str) and isinstance(node.get("text"), str):
            yield node["kind"], node["text"]
        for v in node.values():
            yield from _walk_examples(v)
    elif isinstance(node, list):
        for v in node:
            yield from _walk_examples(v)


def _shared_examples() -> Iterator[Any]:
    if not SHARED_SPEC.is_dir():  # a checkout without ../shared beside it: rules/ carries the same examples
        yield pytest.param("", "", id="no-shared-spec", marks=pytest.mark.skip(reason=f"{SHARED_SPEC} not found"))
        return
    for path in sorted(SHARED_SPEC.glob("*.yaml")):
        for i, (kind, text) in enumerate(_walk_examples(yaml.safe_load(path.read_text()))):
            if "<value>" not in text and kind in ("request", "yaml_response", "csv_response"):
                yield pytest.param(kind, text, id=f"{path.stem}[{i}]")


@pytest.mark.parametrize(("kind", "text"), list(_shared_examples()))
def test_shared_spec_examples(kind: str, text: str) -> None:
    if kind == "request":
        checked = check(text)
        assert checked.command is not None, text
        assert not checked.rejected, [v.message for v in checked.violations]
    else:
        assert isinstance(parse_reply(text, SPEC), Reply), text


def _formation_rules() -> Iterator[Any]:
    for rule in SPEC.catalog.rules:
        if rule.code.startswith("RP1"):
            yield pytest.param(rule, id=rule.code)


@pytest.mark.parametrize("rule", list(_formation_rules()))
def test_catalog_formation_examples(rule: Any) -> None:
    """Each RP1xx rule's bad example raises that rule; its good example is spotless.

    A bad example that ends in its own terminator (RP101) is sent as written; others get CRLF.
    """
    bad = rule.bad if isinstance(rule.bad, str) else rule.bad["line"]
    good = rule.good if isinstance(rule.good, str) else rule.good["line"]
    raw = bad.encode() if bad.endswith(("\n", "\r")) else bad.encode() + b"\r\n"
    framer = LineFramer()
    lines = framer.feed(raw) + framer.close()
    assert rule.symbol in [v.rule for v in check_line(lines[0], SPEC).violations]
    assert check(good).violations == ()
