"""The offline and live rule checker: registry, Finding, the incremental Checker and report formats.

Public API:
- `Checker(spec, config, observer=None)`: `feed(record) -> list[Finding]`, `tick(now_ns)`, `finish(report)`
- `Finding`, `FindingGroup`, `FindingGroups` (grouping of repeated findings)
- `registry()`, `rule(symbol, hook)`, `verify_registry(spec)`
- `CheckConfig`, `load_config(path)`
- `check_capture(paths, spec, config) -> CheckResult` (Session + grouped findings in one pass)
"""

from analyzer.checks.checker import Checker
from analyzer.checks.config import CheckConfig, ConfigError, Thresholds, load_config
from analyzer.checks.context import Context
from analyzer.checks.finding import Finding, FindingGroup, FindingGroups
from analyzer.checks.registry import RegistryError, registry, rule, verify_registry

__all__ = [
    "CheckConfig",
    "Checker",
    "ConfigError",
    "Context",
    "Finding",
    "FindingGroup",
    "FindingGroups",
    "RegistryError",
    "Thresholds",
    "load_config",
    "registry",
    "rule",
    "verify_registry",
]
