"""Regenerate the golden captures: scripted clients against the real simulator, findings next to each capture.

One command: `.venv/bin/python captures/golden/make_golden.py` (rewrites `*.mcap` and `*.findings.json` here).

How this works: the simulator's sans-IO `ControllerState` runs on a fake clock (no sockets, no wall time) in the
tests' `SimDriver` (tests/harness.py), so every run gives byte-identical traffic; the client and controller byte
streams are framed by the real `LineFramer` into the records the proxy's recorder would produce and written with
the real `CaptureWriter`.
The expected findings are the current `check --format json` output; `tests/test_checks_golden.py` re-checks
each capture and compares. Review the diff of the `.findings.json` files when a rule changes.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from analyzer.checks.script import write_capture  # noqa: E402
from analyzer.sim.faults import Fault  # noqa: E402
from tests.harness import SimDriver  # noqa: E402

HERE = Path(__file__).resolve().parent
PROJECT = "demo"


def drive(faults: frozenset[Fault] = frozenset(), speedup: float = 20.0) -> SimDriver:
    return SimDriver(faults, speedup)


def setup(d: SimDriver, conn: int = 1) -> SimDriver:
    d.open(conn)
    d.send(conn, "{topic: GetMode, id: 1}")
    d.send(conn, f"{{topic: LoadProject, id: 2, data: {{project_name: {PROJECT}}}}}", wait=2.0)
    d.send(conn, "{topic: EnterOperationMode, id: 3}", wait=2.0)
    return d


def cycle(d: SimDriver, conn: int, n: int, first_id: int = 10) -> SimDriver:
    i = first_id
    for _ in range(n):
        for target in ("pick_approach", "pick", "pick_approach", "place_approach", "place", "home"):
            d.send(conn, f"{{topic: Move, id: {i}, data: {{robot_name: robot1, target: {target}, move_type: direct}}}}",
                   wait=3.0)
            i += 1
            d.send(conn, f"{{topic: GetJointConfiguration, id: {i}, data: {{robot_name: robot1}}}}")
            i += 1
    return d


def clean() -> SimDriver:
    d = setup(drive())
    cycle(d, 1, 2)
    d.send(1, "{topic: SetResponseType, id: 90, data: {response_type: csv, set_ip_default: yes}}")
    d.send(1, "{topic: GetMode, id: 91}")
    d.send(1, "{topic: Move, id: 92, data: {robot_name: robot1, target: pick, move_type: direct}}", wait=3.0)
    d.open(2)  # a second connection from the same IP inherits CSV (set_ip_default)
    d.send(2, "{topic: GetMode}")
    d.send(2, "{topic: GetJointConfiguration, data: {robot_name: robot1}}")
    d.close(2)
    d.send(1, "{topic: SetResponseType, id: 93, data: {response_type: yaml}}")
    d.send(1, "{topic: EnterConfigurationMode, id: 94}", wait=2.0)
    d.send(1, "{topic: GetMode, id: 95}")
    return d.close(1)


def client_mistakes() -> SimDriver:
    """Formation mistakes a PLC programmer makes, repeated every cycle (grouping)."""
    d = setup(drive())
    for k in range(3):
        d.send(1, f"{{topic: Move, id: {100 + k}, data: {{robot_name: robot1, target: pick, sped: 0.2}}}}", wait=3.0)
        d.send(1, "{topic: ClearFaults, data: {reset_connection: maybe}}")
        d.send(1, "{topic: GetModes}")
        d.send(1, b"{topic: GetMode}\n")
        d.send(1, f"{{topic: Move, id: {200 + k}, data: {{robot_name: robot1, target: pick, speed: 1.5}}}}")
        d.send(1, "{topic: GetJointAngles, data: {robot_name: robot1}}")
        d.send(1, "{topic: LoadProject, data: {project_name: NULL}}")
    d.send(1, "{topic: UserLog, data: {message: " + "x" * 2100 + "}}")
    return d.wait(1.0)


def _vendor(obj: dict[str, object]) -> str:
    """A request as the vendor's 2.0 Python client writes it: one PyYAML flow-style dump (keys sorted, so `topic`
    comes last; true/false; floats with a point; strings YAML would read as another type single-quoted)."""
    import yaml

    return yaml.safe_dump(obj, default_flow_style=True, width=float("inf")).strip()


def vendor_client() -> SimDriver:
    """A session written the way the vendor's own 2.0 client writes it, with the argument values a real 2022 UR5
    pick-and-place cell sent (../shared/spec/vendor-client-2.0-facts.md), on two pooled sockets."""
    d = drive()
    d.open(1)
    d.send(1, _vendor({"topic": "GetMode"}))
    d.send(1, _vendor({"topic": "LoadProject", "data": {"project_name": PROJECT}}), wait=2.0)
    d.send(1, _vendor({"topic": "EnterOperationMode"}), wait=2.0)
    d.open(2)  # the client's socket pool: a second connection from the same address
    d.send(2, _vendor({"topic": "SetInterruptBehavior", "data": {"robot_name": "robot1", "timeout": 30.0,
                                                               "max_replans": 10}}))
    d.send(2, _vendor({"topic": "SetRobotPreset", "data": {"robot_name": "robot1", "preset_name": "default"}}))
    d.send(1, _vendor({"topic": "Move", "id": "0001", "data": {
        "robot_name": "robot1", "target": "pick_approach", "speed": 1.0, "move_type": "roadmap", "interp": "j",
        "smoothing": 0.0, "collision_check": True, "collision_check_dsm": True}}), wait=3.0)
    d.send(1, _vendor({"topic": "Move", "id": "move_3fa9c2d1", "data": {
        "robot_name": "robot1", "pose": [0, 0, -19, 0, 0, 0], "relative": True, "speed": 0.08, "move_type": "direct",
        "interp": "j", "smoothing": 0.0, "collision_check": False}}), wait=3.0)
    d.send(1, _vendor({"topic": "CombinedMove", "data": {"robot_name": "robot1", "moves": [
        {"robot_name": "robot1", "target": "pick", "move_type": 0, "smoothing": 10.0, "interp": "j", "speed": 1.0,
         "relative": False},
        {"robot_name": "robot1", "target": "pick_approach", "move_type": 0, "smoothing": 10.0, "interp": "j",
         "speed": 1.0, "relative": False}]}}), wait=6.0)
    d.send(2, _vendor({"topic": "GetTcpPose", "data": {"robot_name": "robot1"}}))
    d.send(2, _vendor({"topic": "GetJointAngles", "data": {"robot_name": "robot1"}}))
    d.send(2, _vendor({"topic": "RemoveBoxes", "data": {}}))
    d.send(1, _vendor({"topic": "EnterConfigurationMode"}), wait=2.0)
    d.send(1, _vendor({"topic": "Disconnect", "data": {"robot_name": "robot1"}}))
    d.close(2)
    return d.close(1)


def faulty(fault: Fault, body: Callable[[SimDriver], None] | None = None, speedup: float = 20.0) -> Callable[[], SimDriver]:
    def make() -> SimDriver:
        d = setup(drive(frozenset({fault}), speedup))
        if body is not None:
            body(d)
        else:
            cycle(d, 1, 1)
        d.wait(5.0)
        return d.close(1)

    return make


def _csv(d: SimDriver) -> None:
    d.send(1, "{topic: SetResponseType, id: 50, data: {response_type: csv}}")
    d.send(1, "{topic: GetMode}")
    d.send(1, "{topic: GetJointConfiguration, data: {robot_name: robot1}}")


def _wrong_mode(d: SimDriver) -> None:
    d.send(1, "{topic: EnterConfigurationMode, id: 60}", wait=2.0)
    d.send(1, "{topic: CancelMove, id: 61, data: {robot_name: robot1}}")


def _reset(d: SimDriver) -> None:
    d.send(1, "{topic: Move, id: 70, data: {robot_name: robot1, target: pick, move_type: direct}}", wait=5.0)


SCENARIOS: dict[str, Callable[[], SimDriver]] = {
    "clean": clean,
    "client-mistakes": client_mistakes,
    "vendor-client": vendor_client,
    "drop-delayed": faulty(Fault.DROP_DELAYED),
    "wrong-id": faulty(Fault.WRONG_ID),
    "duplicate-seq": faulty(Fault.DUPLICATE_SEQ),
    "yaml-in-csv-mode": faulty(Fault.YAML_IN_CSV_MODE, _csv),
    "accept-in-wrong-mode": faulty(Fault.ACCEPT_IN_WRONG_MODE, _wrong_mode),
    "slow": faulty(Fault.SLOW, speedup=0.25),  # 500 ms / 0.25 = 2 s late: over the 1 s threshold
    "reset-mid-move": faulty(Fault.RESET_MID_MOVE, _reset),
}


def expected_findings(path: Path) -> dict[str, object]:
    from analyzer.checks.output import to_json
    from analyzer.checks.run import check_capture
    from analyzer.protocol.loader import load_spec

    out = to_json(check_capture([path], load_spec(), capture=path.name))
    out.pop("tool_version", None)
    return out


def main() -> None:
    names = sys.argv[1:] or list(SCENARIOS)
    for name in names:
        d = SCENARIOS[name]()
        path = HERE / f"{name}.mcap"
        path.unlink(missing_ok=True)
        write_capture(path, d.records, session_start="2023-11-14T22:13:20Z", start_time="2023-11-14T22:13:20Z")
        exp = expected_findings(path)
        (HERE / f"{name}.findings.json").write_text(json.dumps(exp, indent=2) + "\n")
        s = exp["summary"]
        assert isinstance(s, dict)
        print(f"{name:22} lines {s['lines']:5}  error {s['error']:3}  warning {s['warning']:3}  info {s['info']:3}  "
              + " ".join(sorted({f['code'] for f in exp['findings']})))  # type: ignore[index, union-attr]


if __name__ == "__main__":
    main()
