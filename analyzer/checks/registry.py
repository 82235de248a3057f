"""The rule registry: every rule the checker implements, registered in one place, described by the catalog.

A rule's code, symbol, default severity, rationale and section come from `rules/catalog.yaml` (`RuleMeta`); the
code here only says *which hook* implements it. Rule modules register units with the `@rule(symbol, hook)`
decorator; `RULE_MODULES` is the one explicit list of those modules (as mitmproxy's addon list), which
`registry()` imports; `verify_registry(spec)` checks that every catalog rule of the families in
`IMPLEMENTED_FAMILIES` has exactly one implementation and that nothing is implemented that the catalog lacks.

Hooks (what a rule function receives, see analyzer/protocol/events.py):
- `violation`  — formation rules: a `Violation` of `check_line` on a client line (RequestEvent + Violation)
- `request`    — every client request (RequestEvent)
- `reply`      — every parsed controller reply, linked to its request and seq (ReplyEvent)
- `malformed`  — a controller line that is not a reply (MalformedEvent)
- `unanswered` — a request whose Response never came (UnansweredEvent: at close, timeout or end)
- `undelayed`  — an announced seq whose DelayedResponse never came (UndelayedEvent)
- `connection` — a connection event, with what was left outstanding on a close (ConnectionSeen)
- `gap`        — a GapRecord;  `capture` — the ReadReport at the end of reading
- `setting`    — a connection setting applied without a request on it (SettingEvent: set_ip_default)

A rule that follows several events (the RP4xx replay) registers its symbol on each of those hooks: `registry()`
then holds one entry per hook, the first under the symbol and each further one under `symbol@hook`; a
dispatcher reads `impl.symbol` and `impl.hook`, never the key, and calls a function once per event however many
symbols it implements.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from analyzer.protocol.spec import ApiSpec

HOOKS = ("violation", "request", "reply", "malformed", "unanswered", "undelayed", "connection", "gap", "capture",
         "setting")

# The modules that hold rule units.
RULE_MODULES = ("analyzer.checks.formation", "analyzer.checks.pairing", "analyzer.checks.transport",
                "analyzer.checks.cellmodel", "analyzer.checks.modes", "analyzer.checks.robots",
                "analyzer.checks.identity")

# Catalog families this build must implement completely.
IMPLEMENTED_FAMILIES = ("RP1", "RP2", "RP3", "RP4", "RP5")  # RP4 runs only with a cell (check --cell)

RuleFn = Callable[[Any, Any], None]


class RegistryError(Exception):
    """The implementation and the catalog disagree; the message lists what is missing or extra."""


@dataclass(frozen=True, slots=True)
class RuleImpl:
    symbol: str
    hook: str
    fn: RuleFn
    module: str


_IMPLS: dict[str, RuleImpl] = {}


def rule(symbol: str, hook: str) -> Callable[[RuleFn], RuleFn]:
    """Register `fn(ctx, event)` as the implementation of catalog rule `symbol` on `hook`."""
    if hook not in HOOKS:
        raise ValueError(f"unknown hook {hook!r}")

    def deco(fn: RuleFn) -> RuleFn:
        first = _IMPLS.get(symbol)
        key = symbol if first is None else f"{symbol}@{hook}"
        if first is not None and (first.module != fn.__module__ or first.hook == hook or key in _IMPLS):
            raise RegistryError(f"rule {symbol} registered twice ({first.module}, {fn.__module__})")
        _IMPLS[key] = RuleImpl(symbol, hook, fn, fn.__module__)
        return fn

    return deco


def registry() -> dict[str, RuleImpl]:
    """symbol (or symbol@hook, see above) -> implementation, after importing every module of RULE_MODULES."""
    for m in RULE_MODULES:
        importlib.import_module(m)
    return dict(_IMPLS)


def verify_registry(spec: ApiSpec) -> None:
    impls = registry()
    problems = []
    for meta in spec.catalog.rules:
        if meta.code.startswith(IMPLEMENTED_FAMILIES) and meta.symbol not in impls:
            problems.append(f"{meta.code} {meta.symbol}: in the catalog, not implemented")
    for key, impl in impls.items():
        if key == impl.symbol and spec.catalog.get(impl.symbol) is None:
            problems.append(f"{impl.symbol}: implemented in {impl.module}, not in the catalog")
    if problems:
        raise RegistryError("; ".join(problems))
