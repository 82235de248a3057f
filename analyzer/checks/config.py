"""Check configuration: which rules run, their severities and thresholds (`--config FILE.yaml`, `--select`,
`--ignore`, `--strict`).

Config file layout (every key optional):

    select: [RP1, RP2, connection-reset]   # codes, symbols or code prefixes; default: every rule
    ignore: [missing-crlf, RP116]
    severity: {RP214: error, unknown-argument: info}
    strict: false                          # do not cap findings on assumed facts at warning
    thresholds:
      slow_response_s: 1.0                 # RP214
      response_timeout_s: 5.0              # RP201 at the end of a capture / live: no Response after this
      delayed_timeout_s: 300.0             # RP205 at the end of a capture / live: no DelayedResponse after this

Selection works as in ruff: a selector is a full code (`RP113`), a symbol (`invalid-boolean`), a code prefix
(`RP1`, `RP21`) or `ALL`; a rule runs when some `select` entry matches it and no `ignore` entry does.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from analyzer.protocol.lifecycle import Thresholds
from analyzer.protocol.spec import RuleMeta, Severity


class ConfigError(Exception):
    """A configuration file or option is wrong; the message is one line naming it."""


@dataclass(frozen=True, slots=True)
class CheckConfig:
    select: tuple[str, ...] = ("ALL",)
    ignore: tuple[str, ...] = ()
    severity: Mapping[str, Severity] = field(default_factory=dict)  # code or symbol -> severity
    strict: bool = False
    thresholds: Thresholds = field(default_factory=Thresholds)

    def with_options(
        self,
        select: Iterable[str] | None = None,
        ignore: Iterable[str] | None = None,
        strict: bool | None = None,
    ) -> CheckConfig:
        """Command-line options on top of the file: --select replaces, --ignore adds."""
        out = self
        sel = [s for s in (select or []) if s]
        if sel:
            out = replace(out, select=tuple(_split(sel)))
        ign = [s for s in (ignore or []) if s]
        if ign:
            out = replace(out, ignore=(*out.ignore, *_split(ign)))
        if strict:
            out = replace(out, strict=True)
        return out

    def enabled(self, rule: RuleMeta) -> bool:
        return any(matches(s, rule) for s in self.select) and not any(matches(s, rule) for s in self.ignore)

    def severity_of(self, rule: RuleMeta) -> Severity:
        return self.severity.get(rule.code, self.severity.get(rule.symbol, rule.severity))

    def validate(self, rules: Iterable[RuleMeta]) -> None:
        """Every selector and severity key must name at least one rule (a typo must not silently pass)."""
        rules = list(rules)
        for what, items in (("select", self.select), ("ignore", self.ignore), ("severity", tuple(self.severity))):
            for s in items:
                if not any(matches(s, r) for r in rules):
                    raise ConfigError(f"{what}: {s!r} matches no rule (see `rapidplan-analyzer rules`)")


def _split(items: Iterable[str]) -> list[str]:
    return [p.strip() for s in items for p in s.split(",") if p.strip()]


def matches(selector: str, rule: RuleMeta) -> bool:
    s = selector.strip()
    if s.upper() == "ALL":
        return True
    if s.lower() == rule.symbol:
        return True
    up = s.upper()
    return up.startswith("RP") and rule.code.startswith(up)


def load_config(path: Path | str | None) -> CheckConfig:
    if path is None:
        return CheckConfig()
    p = Path(path)
    try:
        raw = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as e:
        raise ConfigError(f"{p}: cannot read ({e.strerror or e})") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{p}: not valid YAML ({getattr(e, 'problem', e)})") from None
    return config_from_mapping(raw or {}, str(p))


def config_from_mapping(raw: Any, where: str = "config") -> CheckConfig:
    if not isinstance(raw, dict):
        raise ConfigError(f"{where}: expected a mapping at the top")
    known = {"select", "ignore", "severity", "strict", "thresholds"}
    for k in raw:
        if k not in known:
            raise ConfigError(f"{where}: unknown key {k!r} (expected one of {', '.join(sorted(known))})")

    def names(key: str) -> tuple[str, ...] | None:
        v = raw.get(key)
        if v is None:
            return None
        if isinstance(v, str):
            v = [v]
        if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{where}: {key}: expected a list of codes, symbols or prefixes")
        return tuple(_split(v))

    sev: dict[str, Severity] = {}
    for k, v in (raw.get("severity") or {}).items():
        try:
            sev[str(k)] = Severity[str(v).upper()]
        except KeyError:
            raise ConfigError(f"{where}: severity.{k}: {v!r} is not error|warning|info") from None
    th = Thresholds()
    traw = raw.get("thresholds") or {}
    if not isinstance(traw, dict):
        raise ConfigError(f"{where}: thresholds: expected a mapping")
    for k, v in traw.items():
        if k not in Thresholds.__dataclass_fields__:
            raise ConfigError(f"{where}: thresholds.{k}: unknown threshold")
        if not isinstance(v, (int, float)) or isinstance(v, bool) or v < 0:
            raise ConfigError(f"{where}: thresholds.{k}: expected a non-negative number of seconds")
        th = replace(th, **{k: float(v)})
    strict = raw.get("strict", False)
    if not isinstance(strict, bool):
        raise ConfigError(f"{where}: strict: expected true or false")
    return CheckConfig(
        select=names("select") or ("ALL",),
        ignore=names("ignore") or (),
        severity=sev,
        strict=strict,
        thresholds=th,
    )
