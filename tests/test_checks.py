"""The rule checker: registry vs catalog, every catalog example (bad and good, through a real MCAP file), each
rule and a near miss."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from analyzer.capture.reader import ReadReport, read_records
from analyzer.checks import CheckConfig, Checker, FindingGroups, registry, verify_registry
from analyzer.checks.config import ConfigError, Thresholds, config_from_mapping
from analyzer.checks.finding import Finding
from analyzer.checks.script import Script, StepError, write_capture
from analyzer.protocol.loader import load_spec
from analyzer.protocol.records import Direction
from analyzer.protocol.spec import ApiSpec, Confidence, RuleMeta, Severity
from tests.harness import expect, finding, reply, run_checker, send


def codes(findings: list[Finding]) -> set[str]:
    return {f.code for f in findings}


def conv(spec: ApiSpec, steps: list[dict[str, str]], config: CheckConfig | None = None) -> list[Finding]:
    s = Script().open(1).conversation(1, steps).wait(10).close(1)
    return run_checker(spec, s, config)


def test_registry_matches_catalog(spec: ApiSpec) -> None:
    verify_registry(spec)
    impls = registry()
    for m in spec.catalog.rules:
        if m.code[:3] in ("RP1", "RP2", "RP5"):
            assert m.symbol in impls, m.code


_SPEC = load_spec()
_CATALOG = _SPEC.catalog.rules
# The keys of a catalog entry; anything else (such as the old `kind: description`) is a mistake.
_ENTRY_KEYS = {"code", "symbol", "severity", "rationale", "section", "live", "bad", "good", "cell", "responsibility"}


@pytest.fixture(scope="module")
def cells() -> dict[str, Any]:
    """Cell models by the name a catalog rule's `cell:` gives, loaded on first use."""
    return {}


def _cell(cells: dict[str, Any], name: str | None) -> Any:
    if name is None:
        return None
    if name not in cells:
        from analyzer.cell import load_cell

        assert name == "demo", f"unknown cell {name!r} (only `demo`, the shipped demo cell)"
        cells[name] = load_cell()
    return cells[name]


def example_script(meta: RuleMeta, example: Any) -> Script:
    """A catalog example as records: an RP1xx request line (the capture ends right after it: only the line is
    judged), or a conversation of steps (format: rules/catalog.yaml)."""
    if isinstance(example, str) and meta.code.startswith("RP1"):
        return Script().open(1).client(1, example.encode("utf-8") if example.endswith("\n") else example)
    if not isinstance(example, list) or not example:
        raise StepError(f"{meta.code}: an example is a list of steps, not {example!r} (a prose example?)")
    return Script().play(example).end()


def example_findings(spec: ApiSpec, meta: RuleMeta, example: Any, path: Path, cell: Any = None) -> list[Finding]:
    """Play the example, write it with the real writer, read it back with the real reader, check it."""
    s = example_script(meta, example)
    write_capture(path, s.records, killed_at=s.killed_at)
    report = ReadReport()
    ch = Checker(spec, cell=cell)
    out = [f for r in read_records([path], report) for f in ch.feed(r)]
    return out + ch.finish(report)


@pytest.mark.parametrize("meta", _CATALOG, ids=[m.code for m in _CATALOG])
def test_catalog_examples(spec: ApiSpec, meta: RuleMeta, tmp_path: Path, cells: dict[str, Any]) -> None:
    cell = _cell(cells, meta.cell)
    bad = example_findings(spec, meta, meta.bad, tmp_path / "bad.mcap", cell)
    assert meta.code in codes(bad), [(f.code, f.message) for f in bad]
    good = example_findings(spec, meta, meta.good, tmp_path / "good.mcap", cell)
    assert meta.code not in codes(good), [(f.code, f.message) for f in good]
    assert not [f for f in good if f.severity >= Severity.WARNING], [(f.code, f.message) for f in good]


def test_catalog_entries_have_no_prose_kind() -> None:
    raw = yaml.load((_SPEC.source_dir / "catalog.yaml").read_text(encoding="utf-8"),
                    Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    for e in raw["rules"]:
        assert set(e) <= _ENTRY_KEYS, (e["code"], set(e) - _ENTRY_KEYS)
        assert "bad" in e and "good" in e, e["code"]


def test_a_prose_example_fails(spec: ApiSpec, tmp_path: Path) -> None:
    prose = RuleMeta("RP501", "connection-reset", Severity.WARNING, "", "transport", True,
                     "the client sends Move and the connection is reset", "an orderly close")
    with pytest.raises(StepError, match="prose"):
        example_findings(spec, prose, prose.bad, tmp_path / "p.mcap")
    with pytest.raises(StepError, match="step 1"):
        example_findings(spec, prose, ["the client sends Move"], tmp_path / "p.mcap")
    with pytest.raises(StepError, match="unknown event"):
        example_findings(spec, prose, [{"event": "explode"}], tmp_path / "p.mcap")
    with pytest.raises(StepError, match="unknown key"):
        example_findings(spec, prose, [{"dir": "client", "line": "{topic: GetMode}", "delay": 3}], tmp_path / "p.mcap")
    with pytest.raises(StepError, match="connection 1 is closed"):
        example_findings(spec, prose, [{"event": "close"}, {"dir": "client", "line": "{topic: GetMode}"}],
                         tmp_path / "p.mcap")


def test_slow_response_threshold(spec: ApiSpec) -> None:
    def s(delay: float) -> Script:
        return (Script().open(1).client(1, "{topic: GetMode, id: 1}")
                .controller(1, "{topic: GetMode, type: Response, id: 1, data: {mode: CONFIG}}", after=delay).close(1))

    assert "RP214" in codes(run_checker(spec, s(3.0)))
    assert "RP214" not in codes(run_checker(spec, s(0.004)))
    cfg = CheckConfig(thresholds=Thresholds(slow_response_s=5.0))
    assert "RP214" not in codes(run_checker(spec, s(3.0), cfg))


def test_accepted_invalid_request_and_near_miss(spec: ApiSpec) -> None:
    move = "{topic: Move, id: 4, data: {robot_name: robot1, target: pick, speed: 1.5}}"
    # Speed's range is inferred: the controller that ran the move is the better witness. One warning once the
    # move is done, no RP211.
    expect(spec,
           send(move),
           reply("{topic: Move, type: Response, id: 4, data: {seq: 1}}"),
           reply("{topic: Move, type: DelayedResponse, id: 4, data: {seq: 1}}"),
           finding("RP111", line=1, severity=Severity.WARNING, confidence=Confidence.INFERRED, in_message="accepted"))
    # A documented fact (3.2.2 booleans) keeps the client's error and the controller's RP211.
    expect(spec,
           send("{topic: ClearFaults, id: 5, data: {reset_connection: maybe}}"),
           finding("RP113", severity=Severity.ERROR),
           reply("{topic: ClearFaults, type: Response, id: 5}"),
           finding("RP211", direction="controller", in_message="invalid-boolean"))
    # The controller agreed: refused. The client's RP111 is an error, the failure itself information.
    expect(spec,
           send(move),
           reply("{topic: Move, type: Response, id: 4, error: {code: 2003, msg: ARGUMENTS_INVALID}}"),
           finding("RP212", severity=Severity.INFO, in_message="ARGUMENTS_INVALID"),
           finding("RP111", line=1, severity=Severity.ERROR))


def test_set_ip_default_applies_to_later_connections_from_same_ip(spec: ApiSpec) -> None:
    def session(ip_default: str, second_ip: str, keep_first_open: bool) -> list[Finding]:
        s = Script().open(1, "10.1.1.1:4000")
        s.client(1, f"{{topic: SetResponseType, data: {{response_type: csv, set_ip_default: {ip_default}}}}}")
        s.controller(1, "SetResponseType,0")
        if not keep_first_open:
            s.close(1)
        s.open(2, f"{second_ip}:4001").client(2, "{topic: GetMode}").controller(2, "GetMode,0,CONFIG").close(2)
        if keep_first_open:
            s.close(1)
        return [f for f in run_checker(spec, s) if f.code == "RP209"]

    assert not session("yes", "10.1.1.1", True)  # inherits CSV: no finding
    assert session("no", "10.1.1.1", True)  # no ip default: YAML expected, CSV came
    assert session("yes", "10.1.1.2", True)  # other IP
    assert session("yes", "10.1.1.1", False)  # the IP had no open connection left: the default lapsed


def test_pairing_resyncs_over_a_dropped_request(spec: ApiSpec) -> None:
    expect(spec,
           send("{topic: GetMode, id: 1}"),
           send("{topic: GetUnits, id: 2}"),
           reply("{topic: GetUnits, type: Response, id: 2, data: {length: mm, angle: deg}}"),
           finding("RP201", line=1, severity=Severity.ERROR, in_message="a later request was answered first"))


def test_client_close_right_after_request_is_not_missing_response(spec: ApiSpec) -> None:
    expect(spec, send("{topic: GetMode, id: 1}"), {"event": "close", "by": "client", "after": 0.01},
           finding("RP501", severity=Severity.WARNING, in_message="closed by the client"))
    expect(spec, send("{topic: GetMode, id: 1}"), {"event": "close", "by": "controller", "after": 0.01},
           finding("RP501", in_message="closed by the controller"), finding("RP201", line=1))


def test_capture_end_spares_young_requests_and_live_tick_reports_old_ones(spec: ApiSpec) -> None:
    s = Script().open(1).client(1, "{topic: GetMode, id: 1}")
    ch = Checker(spec)
    ch.feed_all(s.records)
    assert not ch.tick(s.t + 1_000_000)
    late = ch.tick(s.t + 6_000_000_000)
    assert codes(late) == {"RP201"}
    assert not ch.tick(s.t + 7_000_000_000)  # once
    assert "RP201" not in codes(ch.finish())


def test_reset_gap_and_oversize(spec: ApiSpec) -> None:
    s = (Script().open(1).client(1, "{topic: Move, id: 1, data: {robot_name: robot1, target: pick}}")
         .controller(1, "{topic: Move, type: Response, id: 1, data: {seq: 7}}").error(1).close(1, "controller", "reset"))
    out = run_checker(spec, s)
    assert [f.code for f in out].count("RP501") == 1 and "RP205" in codes(out)
    clean = (Script().open(1).client(1, "{topic: GetMode}").controller(1, "{topic: GetMode, type: Response}")
             .close(1))
    assert not run_checker(spec, clean)
    g = Script().open(1).gap(1, Direction.CONTROLLER).close(1)
    assert codes(run_checker(spec, g)) == {"RP502"}
    big = "{topic: UserLog, data: {message: " + "x" * 3000 + "}}"
    closed = Script().open(1).client(1, big).close(1, "controller")
    out = run_checker(spec, closed)
    assert "RP102" in codes(out) and "RP213" not in codes(out)
    assert next(f for f in out if f.code == "RP102").severity is Severity.ERROR  # well over 2 KB: documented


def test_assumed_facts_capped_unless_strict(spec: ApiSpec) -> None:
    # UserLog's `message` key is ours (assumed); no reply came, so nothing outweighs the guess.
    steps = [{"dir": "client", "line": "{topic: UserLog, id: 2, data: {text: hello}}"}]
    f = next(x for x in conv(spec, steps) if x.code == "RP109")
    assert f.confidence.label == "assumed" and f.severity is Severity.WARNING
    f = next(x for x in conv(spec, steps, CheckConfig(strict=True)) if x.code == "RP109")
    assert f.severity is Severity.ERROR


def test_select_ignore_and_severity_config(spec: ApiSpec) -> None:
    s = Script().open(1).client(1, b"{topic: GetMode, dat: 1}\n").controller(1, "{topic: GetMode, type: Response}")
    s.close(1)
    assert codes(run_checker(spec, s)) == {"RP101", "RP115"}
    assert codes(run_checker(spec, s, CheckConfig().with_options(ignore=["missing-crlf"]))) == {"RP115"}
    assert codes(run_checker(spec, s, CheckConfig().with_options(select=["RP10"]))) == {"RP101"}
    cfg = config_from_mapping({"severity": {"RP115": "error"}, "ignore": ["RP1"], "select": ["RP11"]})
    assert codes(run_checker(spec, s, cfg)) == set()
    cfg = config_from_mapping({"severity": {"unknown-argument": "error"}})
    assert {f.code: f.severity for f in run_checker(spec, s, cfg)}["RP115"] is Severity.ERROR
    with pytest.raises(ConfigError):
        config_from_mapping({"select": ["RP9"]}).validate(spec.catalog.rules)
    with pytest.raises(ConfigError):
        config_from_mapping({"thresholds": {"slow": 1}})


def test_grouping_repeated_findings(spec: ApiSpec) -> None:
    s = Script().open(1)
    for i in range(50):
        s.client(1, f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: pick, sped: 0.{i % 9 + 1}}}}}")
        s.controller(1, f"{{topic: Move, type: Response, id: {i}, error: {{code: 3102, msg: TARGET_NOT_FOUND}}}}")
    s.close(1)
    groups = FindingGroups()
    groups.extend(run_checker(spec, s))
    assert groups.total == 100
    assert sorted((g.first.code, g.count) for g in groups) == [("RP115", 50), ("RP212", 50)]
    g = next(g for g in groups if g.first.code == "RP115")
    assert g.first.line == 1 and g.last.line == 50
