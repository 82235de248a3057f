from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from analyzer.protocol.loader import API_FILE, CATALOG_FILE, load_spec
from analyzer.protocol.spec import ApiSpec, Confidence, SpecError
from tests.conftest import ROOT

SEED_TOPICS = [
    "SetResponseType", "GetUnits", "SetUnits", "GetMode", "ClearFaults", "LoadProject",
    "GetLoadedProject", "UnloadProject", "SetDefaultProject", "EnterOperationMode",
    "EnterConfigurationMode", "Shutdown", "UserLog", "BeginInterlockRecording", "GenerateInterlockData",
    "ActivateRobots", "DeactivateRobot", "Connect", "Disconnect", "AcquireControl", "ReleaseControl",
    "SetMaxLinearAcceleration", "SetMaxLinearSpeed", "SetAlternateLocation", "SetInterruptBehavior",
    "SetRobotPreset", "GetRobotPresets", "Move", "CombinedMove", "CancelMove", "GetTargets",
    "CreateTarget", "UpdateTarget", "RenameTarget", "RemoveTarget", "AddConnection", "RemoveConnection",
    "GetJointConfiguration", "GetTCPPose", "GetObjectStates", "GetStatefulObjects", "SetObjectState",
    "GetFrames", "AddFrame", "UpdateFrame", "RemoveFrames", "AddBox", "AddObject", "RemoveBoxes",
    "RemoveObjects", "Reparent", "SetWorkcellState",
]

CATALOG_CODES = [f"RP1{n:02d}" for n in (1, 2, 3, 4, 5, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18)] + [
    f"RP2{n:02d}" for n in range(1, 18)] + [f"RP3{n:02d}" for n in range(1, 10)] + [
    f"RP4{n:02d}" for n in range(1, 11)] + ["RP501", "RP502", "RP503"]
CATALOG_CODES += ["RP218"]  # ip-default-through-proxy


def test_every_24_topic_is_in_the_spec(spec: ApiSpec) -> None:
    assert len(SEED_TOPICS) == 52
    missing = [t for t in SEED_TOPICS if spec.command(t) is None]
    assert not missing
    gja = spec.command("GetJointAngles")
    assert gja is not None and gja.deprecated.value and gja.replaced_by == "GetJointConfiguration"


def test_topics_are_case_insensitive(spec: ApiSpec) -> None:
    assert spec.command("getmode") is spec.command("GETMODE") is spec.command("GetMode")


def test_catalog_has_every_rule_of_the_contract(spec: ApiSpec) -> None:
    assert sorted(spec.catalog.by_code) == sorted(CATALOG_CODES)
    assert spec.catalog.get("RP113").symbol == "invalid-boolean"  # type: ignore[union-attr]
    assert spec.catalog.get("invalid-boolean").code == "RP113"  # type: ignore[union-attr]


def test_documented_facts_are_marked_documented(spec: ApiSpec) -> None:
    cancel = spec.command("CancelMove")
    assert cancel is not None and cancel.modes.value == {"OPERATION"}
    assert cancel.modes.confidence is Confidence.DOCUMENTED
    assert spec.formation.booleans_confidence is Confidence.DOCUMENTED
    assert spec.command("SetRobotPreset").persisted.value is True  # type: ignore[union-attr]


def _broken(tmp_path: Path, mutate) -> Path:  # type: ignore[no-untyped-def]
    api = yaml.safe_load((ROOT / "rules" / API_FILE).read_text())
    cat = yaml.safe_load((ROOT / "rules" / CATALOG_FILE).read_text())
    mutate(api, cat)
    (tmp_path / API_FILE).write_text(yaml.safe_dump(api))
    (tmp_path / CATALOG_FILE).write_text(yaml.safe_dump(cat))
    return tmp_path


@pytest.mark.parametrize(
    ("mutate", "expected"),
    [
        (lambda a, c: a["commands"]["Move"]["args"][0].update(type="banana"), "commands.Move.args[0].type"),
        (lambda a, c: a["commands"]["Move"]["args"][0].pop("confidence"), "commands.Move.args[0].confidence"),
        (lambda a, c: a["formation"].pop("booleans"), "formation.booleans"),
        (lambda a, c: c["rules"][0].update(severity="fatal"), "rules[0].severity"),
        (lambda a, c: c["rules"][0].update(code="X1"), "rules[0].code"),
    ],
)
def test_malformed_rules_name_file_and_key(tmp_path: Path, mutate, expected: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(SpecError) as err:
        load_spec(_broken(tmp_path, mutate))
    message = str(err.value)
    assert expected in message and "\n" not in message
    assert (API_FILE in message) or (CATALOG_FILE in message)


def test_invalid_yaml_names_the_line(tmp_path: Path) -> None:
    (tmp_path / API_FILE).write_text("meta: {\n  oops: [\n")
    (tmp_path / CATALOG_FILE).write_text("rules: []\n")
    with pytest.raises(SpecError, match=r"rapidplan-2.4.yaml: line \d+"):
        load_spec(tmp_path)


def test_rules_are_parsed_once_per_content(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from analyzer.protocol import rules_cache

    monkeypatch.setenv(rules_cache.CACHE_ENV, str(tmp_path / "cache"))
    src = tmp_path / "a.yaml"
    src.write_text("commands: {Move: {args: [1, 2.5, x]}}\nflag: true\n")
    first = rules_cache.load_yaml(src)
    assert first == yaml.safe_load(src.read_text())
    (entry,) = (tmp_path / "cache").glob("a-*.marshal")
    assert rules_cache.load_yaml(src) == first  # read back from the cache
    src.write_text("commands: {}\n")  # an edit is a different key: never the stale document
    assert rules_cache.load_yaml(src) == {"commands": {}}
    entry.write_bytes(b"\x00damaged")
    src.write_text("commands: {Move: {args: [1, 2.5, x]}}\nflag: true\n")
    assert rules_cache.load_yaml(src) == first  # a damaged entry is parsed again
    monkeypatch.setenv(rules_cache.CACHE_ENV, "")
    assert rules_cache.cache_dir() is None and rules_cache.load_yaml(src) == first
