"""A site teaches the validator its firmware, end to end with real processes: a `sim` that answers as a site's
firmware does (its own overlay), `record` in between, `spec-diff --write-overlay`, then `check --rules-overlay`."""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import yaml

from tests.processes import ENV, free_port, spawn, stop_all, wait_listening

# What this site's firmware accepts beyond our rules (its "truth", for the simulator only).
FIRMWARE = {"rapidplan_rules_overlay": 1, "facts": [
    {"topic": "Move", "key": "speed", "range": [0.01, 2.0]},
    {"topic": "Move", "key": "interp", "accepted": ["c"]},
]}
REQUESTS = [
    "{data: {project_name: demo}, topic: LoadProject}",
    "{topic: EnterOperationMode}",
    "{data: {interp: c, robot_name: robot1, speed: 1.5, target: pick}, topic: Move}",
    "{data: {robot_name: robot1, speed: 1.5, target: home}, topic: Move}",
    "{topic: GetMode}",
]


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120, env=ENV)


def _session(port: int) -> None:
    with socket.create_connection(("127.0.0.1", port), timeout=30) as s:
        f = s.makefile("rb")
        for line in REQUESTS:
            s.sendall(line.encode() + b"\r\n")
            reply = f.readline()
            if b"seq" in reply and b"error" not in reply:
                f.readline()  # its DelayedResponse (the simulator runs fast)


def test_write_overlay_then_check_with_it(tmp_path: Path) -> None:
    (tmp_path / "firmware.yaml").write_text(yaml.safe_dump(FIRMWARE))
    sim_port, rec_port = free_port(), free_port()
    sim = spawn("sim", "--listen", f"127.0.0.1:{sim_port}", "--speedup", "50", "--quiet", "--rules-overlay",
                "firmware.yaml", cwd=tmp_path)
    rec = None
    try:
        wait_listening(sim_port, sim)
        rec = spawn("record", "--listen", f"127.0.0.1:{rec_port}", "--upstream", f"127.0.0.1:{sim_port}",
                    "--no-live", "--out", "site.mcap", cwd=tmp_path)
        wait_listening(rec_port, rec)
        _session(rec_port)
        time.sleep(0.3)
        rec.send_signal(signal.SIGINT)
        _out, err = rec.communicate(timeout=30)
        assert rec.returncode == 0, err
    finally:
        stop_all(rec, sim)

    # Without the overlay: the controller ran what our inferred facts reject -> warnings, never errors.
    first = _cli("check", "site.mcap", "--format", "json", cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    got = json.loads(first.stdout)
    warned = {f["code"] for f in got["findings"] if f["severity"] == "warning"}
    assert {"RP110", "RP111"} <= warned and got["summary"]["error"] == 0
    assert all("accepted" in f["message"] for f in got["findings"] if f["code"] in ("RP110", "RP111"))

    learn = _cli("spec-diff", "site.mcap", "--write-overlay", "site.yaml", cwd=tmp_path)
    assert learn.returncode == 1, learn.stderr  # it disagrees: that is what it learned
    overlay = yaml.safe_load((tmp_path / "site.yaml").read_text())
    facts = {(f["topic"], f.get("key")): f for f in overlay["facts"]}
    assert facts[("Move", "speed")]["range"] == [0.01, 1.5] and facts[("Move", "interp")]["accepted"] == ["c"]
    assert all(f["confidence"] == "observed" for f in overlay["facts"])

    second = _cli("check", "site.mcap", "--format", "json", "--rules-overlay", "site.yaml", cwd=tmp_path)
    assert second.returncode == 0, second.stderr
    assert not [f for f in json.loads(second.stdout)["findings"] if f["code"] in ("RP110", "RP111")]
    agree = _cli("spec-diff", "site.mcap", "--rules-overlay", "site.yaml", "--format", "json", cwd=tmp_path)
    rows = [r for r in json.loads(agree.stdout)["rows"] if r["fact"].startswith("formation")]
    assert rows == []

    bad = tmp_path / "broken.yaml"
    bad.write_text("rapidplan_rules_overlay: 1\nfacts: [{topic: Move, key: speed, range: fast}]\n")
    for cmd in (["check", "site.mcap"], ["spec-diff", "site.mcap"], ["report", "site.mcap"]):
        r = _cli(*cmd, "--rules-overlay", "broken.yaml", cwd=tmp_path)
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "facts[0].range" in r.stderr, r.stderr


def test_record_refuses_a_broken_overlay_before_opening_anything(tmp_path: Path) -> None:
    (tmp_path / "broken.yaml").write_text("rapidplan_rules_overlay: 7\nfacts: []\n")
    r = _cli("record", "--listen", f"127.0.0.1:{free_port()}", "--upstream", "127.0.0.1:9", "--out", "x.mcap",
             "--rules-overlay", "broken.yaml", cwd=tmp_path)
    assert r.returncode == 2 and "rapidplan_rules_overlay" in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "x.mcap").exists()
