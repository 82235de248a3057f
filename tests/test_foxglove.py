"""export --foxglove: the demo capture and the golden captures as Foxglove MCAPs, read back with the mcap library.

Every message of every channel is decoded with the schema the SDK registered (protobuf's own decoder built from
the schema's FileDescriptorSet; jsonschema for JSON channels), log times never go back on a channel, the frames
form one tree under `cell`, and the demo's RP402 collision marker sits where coal says the gripper meets the
fixture.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pytest
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from google.protobuf.message import Message
from mcap.reader import make_reader

from tests.conftest import ROOT

CELL = ROOT / "analyzer" / "data" / "cells" / "demo" / "cell.yaml"
GOLDEN = sorted((ROOT / "captures" / "golden").glob("*.mcap"))


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "analyzer", *args], capture_output=True, text=True, timeout=300,
                          cwd=ROOT)


@pytest.fixture(scope="module")
def demo_capture(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("demo")
    proc = _run("demo", "--captures", str(tmp / "captures"), "--reports", str(tmp / "reports"))
    assert proc.returncode == 0, proc.stderr
    return Path(re.search(r"^capture: (\S+)", proc.stdout, re.M).group(1))  # type: ignore[union-attr]


@pytest.fixture(scope="module")
def demo_export(demo_capture: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("fox") / "demo.foxglove.mcap"
    before = demo_capture.read_bytes()
    proc = _run("export", str(demo_capture), "--foxglove", str(out), "--cell", str(CELL))
    assert proc.returncode == 0, proc.stderr
    assert demo_capture.read_bytes() == before  # the capture stays as recorded
    return out


class Decoded:
    """Every message of an export, decoded with its channel's registered schema."""

    def __init__(self, path: Path) -> None:
        self.by_topic: dict[str, list[tuple[int, Any]]] = defaultdict(list)
        self.schema_of: dict[str, str] = {}
        classes: dict[int, Any] = {}
        with open(path, "rb") as f:
            reader = make_reader(f)
            self.header = reader.get_header()
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                assert schema is not None, channel.topic
                self.schema_of[channel.topic] = schema.name
                if schema.encoding == "protobuf":
                    assert channel.message_encoding == "protobuf"
                    cls = classes.get(schema.id)
                    if cls is None:
                        fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
                        pool = descriptor_pool.DescriptorPool()
                        for fd in fds.file:
                            pool.Add(fd)
                        cls = classes[schema.id] = message_factory.GetMessageClass(
                            pool.FindMessageTypeByName(schema.name))
                    msg: Message = cls.FromString(message.data)
                    assert msg.SerializeToString(deterministic=True) == cls.FromString(
                        msg.SerializeToString()).SerializeToString(deterministic=True)
                    _no_unknown_fields(msg, channel.topic)
                    self.by_topic[channel.topic].append((message.log_time, msg))
                else:
                    assert schema.encoding == "jsonschema" and channel.message_encoding == "json", channel.topic
                    value = json.loads(message.data)
                    jsonschema.validate(value, json.loads(schema.data))
                    self.by_topic[channel.topic].append((message.log_time, value))

    def messages(self, topic: str) -> list[Any]:
        return [m for _, m in self.by_topic.get(topic, [])]


def _no_unknown_fields(msg: Message, topic: str) -> None:
    from google.protobuf import unknown_fields

    assert len(unknown_fields.UnknownFieldSet(msg)) == 0, topic
    for fd, value in msg.ListFields():
        if fd.message_type is None:
            continue
        for v in (value if fd.is_repeated else [value]):
            _no_unknown_fields(v, topic)


def _check_common(d: Decoded) -> None:
    for topic, msgs in d.by_topic.items():
        times = [t for t, _ in msgs]
        assert times == sorted(times), f"{topic}: log times go back"
    parents: dict[str, str] = {}
    for topic, schema in d.schema_of.items():
        if schema != "foxglove.FrameTransforms":
            continue
        for m in d.messages(topic):
            for tf in m.transforms:
                assert parents.setdefault(tf.child_frame_id, tf.parent_frame_id) == tf.parent_frame_id, tf
    for child in parents:  # one tree: every chain ends at `cell`, no cycles
        seen, f = set(), child
        while f in parents:
            assert f not in seen, f"cycle at {f}"
            seen.add(f)
            f = parents[f]
        assert f == "cell", f"{child} hangs off {f}, not the cell frame"


def test_demo_export_validates_and_draws_the_cell(demo_export: Path) -> None:
    d = Decoded(demo_export)
    _check_common(d)
    assert d.schema_of["/rapidplan/log"] == "foxglove.Log"
    assert d.schema_of["/rapidplan/robot1/tf"] == "foxglove.FrameTransforms"
    assert d.schema_of["/rapidplan/robot1/joints"] == "foxglove.JointStates"
    assert d.schema_of["/rapidplan/geometry"] == "foxglove.SceneUpdate"
    logs = d.messages("/rapidplan/log")
    names = {m.name for m in logs}
    assert {"#1 client", "#1 controller"} <= names
    client = [m for m in logs if m.name == "#1 client"]
    assert [m.line for m in client] == list(range(1, len(client) + 1))  # every line, in order
    findings = d.messages("/rapidplan/findings")
    codes = {m.name.split()[0] for m in findings}
    assert {"RP113", "RP115", "RP306", "RP402"} <= codes
    rp113 = next(m for m in findings if m.name.startswith("RP113"))
    assert rp113.level == 4 and rp113.file == "#1 client" and rp113.line == 5  # ERROR, the line it points at
    assert "maybe" in client[rp113.line - 1].message
    modes = [m["mode"] for m in d.messages("/rapidplan/mode")]
    assert "OPERATION" in modes and "CONFIG" in modes
    states = d.messages("/rapidplan/robots/robot1")
    assert any(s["connected"] and s["control"] for s in states)
    urdf = d.messages("/robot_description")[0]["data"]
    assert "<robot" in urdf
    links = set(re.findall(r'<link name="([^"]+)"', urdf))
    frames = {tf.child_frame_id for m in d.messages("/rapidplan/robot1/tf") for tf in m.transforms}
    assert frames == links  # frames named after the URDF links
    geometry = d.messages("/rapidplan/geometry")[0]
    assert {e.frame_id for e in geometry.entities} <= links and all(e.frame_locked for e in geometry.entities)
    boxes = {e.id for m in d.messages("/rapidplan/scene") for e in m.entities}
    assert {"box/table", "box/fixture", "box/wall"} <= boxes
    table = next(e for m in d.messages("/rapidplan/scene") for e in m.entities if e.id == "box/table")
    assert table.cubes[0].size.x == pytest.approx(0.8) and table.cubes[0].pose.position.x == pytest.approx(1.0)
    # the base at the start; the robot drawn from the start at the first configuration the capture reveals
    tfs = d.messages("/rapidplan/robot1/tf")
    assert len(d.messages("/rapidplan/robot1/joints")) == len(tfs) - 2
    assert tfs[1].transforms[0].timestamp == tfs[0].transforms[0].timestamp
    assert {tf.child_frame_id for tf in tfs[1].transforms} == links
    ghosts = [e for m in d.messages("/rapidplan/robot1/target") for e in m.entities]
    assert ghosts and all(e.frame_id == "cell" for e in ghosts)


def test_demo_collision_marker_is_at_the_contact(demo_capture: Path, demo_export: Path, spec) -> None:
    from analyzer.cell import CollisionChecker, Shape, load_cell
    from analyzer.report.kinematics import replay_capture

    cell = load_cell(CELL)
    replay = replay_capture([demo_capture], spec, cell)
    hits = [tr for tr in replay.trace or [] if tr.collision is not None]
    assert hits
    d = Decoded(demo_export)
    markers = [e for m in d.messages("/rapidplan/contacts") for e in m.entities]
    rp402 = [e for e in markers if {kv.key: kv.value for kv in e.metadata}["code"] == "RP402"]
    assert len(rp402) == len(hits)
    fixture = next(o for o in cell.obstacles if o.name == "fixture")
    for tr, e in zip(hits, rp402, strict=True):
        assert tr.collision is not None
        t, q, pair = tr.collision
        meta = {kv.key: kv.value for kv in e.metadata}
        assert meta["pair"] == f"{pair[0]} / {pair[1]}" and "collision" in meta["message"]
        assert int(meta["time_ns"]) == t
        ck = CollisionChecker(cell.robot(tr.robot), [o for o in cell.obstacles if o.shape is not Shape.BOX])
        for name, size, pose in tr.scene:
            ck.add_box(name, list(size), pose)
        contact = ck.contact_point_mm(q, pair)
        assert contact is not None
        p = e.spheres[0].pose.position
        got = np.array([p.x, p.y, p.z]) * 1000.0
        assert np.linalg.norm(got - contact) < 1.0, (got, contact)
        # and the contact is where the fixture is (its box, 1 mm slack): the marker is not just self-consistent
        local = np.linalg.inv(fixture.pose) @ np.append(got, 1.0)
        assert np.all(np.abs(local[:3]) <= np.asarray(fixture.size_mm) / 2 + 1.0), local


@pytest.mark.parametrize("capture", GOLDEN, ids=lambda p: p.stem)
def test_golden_captures_export(capture: Path, tmp_path: Path) -> None:
    out = tmp_path / "g.mcap"
    proc = _run("export", str(capture), "--foxglove", str(out), "--cell", str(CELL))
    assert proc.returncode == 0, proc.stderr
    d = Decoded(out)
    _check_common(d)
    expected = json.loads(capture.with_suffix(".findings.json").read_text())
    lines = expected["summary"]["lines"]
    assert len([m for m in d.messages("/rapidplan/log") if m.file.endswith(("client", "controller"))]) == lines
    codes = sorted(m.name.split()[0] for m in d.messages("/rapidplan/findings"))
    want = sorted(f["code"] for f in expected["findings"] for _ in range(f.get("count", 1)))
    assert set(want) <= set(codes)


def test_export_refuses_to_overwrite_a_capture_and_bad_input(demo_capture: Path, tmp_path: Path) -> None:
    before = demo_capture.read_bytes()
    proc = _run("export", str(demo_capture), "--foxglove", str(demo_capture))
    assert proc.returncode == 2 and "derived" in proc.stderr and "Traceback" not in proc.stderr
    other = tmp_path / "copy.mcap"
    other.write_bytes(before)
    proc = _run("export", str(demo_capture), "--foxglove", str(other))
    assert proc.returncode == 2 and "never overwritten" in proc.stderr
    assert other.read_bytes() == before and demo_capture.read_bytes() == before
    bad = tmp_path / "cell.yaml"
    bad.write_text("format: rapidplan-analyzer/cell 1\nrobots: 3\n")
    proc = _run("export", str(demo_capture), "--foxglove", str(tmp_path / "o.mcap"), "--cell", str(bad))
    assert proc.returncode == 2 and "cell.yaml" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o.mcap").exists()


def test_shipped_layout_is_the_generated_one_and_names_real_topics(demo_export: Path) -> None:
    from analyzer.foxglove.layout import build_layout, layout_path

    shipped = json.loads(layout_path().read_text())
    assert shipped == json.loads(build_layout())
    d = Decoded(demo_export)
    text = json.dumps(shipped)
    for topic in re.findall(r'"(/rapidplan/[a-z0-9_/]+)', text):
        assert any(t.startswith(topic) for t in d.by_topic), topic


def test_export_findings_follow_the_check_configuration(demo_capture: Path, tmp_path: Path) -> None:
    cfg = tmp_path / "cfg.yaml"
    cfg.write_text("ignore: [RP113]\n")
    out = tmp_path / "o.mcap"
    proc = _run("export", str(demo_capture), "--foxglove", str(out), "--config", str(cfg))
    assert proc.returncode == 0, proc.stderr
    codes = {m.name.split()[0] for m in Decoded(out).messages("/rapidplan/findings")}
    assert "RP115" in codes and "RP113" not in codes
    # no --cell: the cell model the capture carries (record --cell), as check and report choose it
    assert "using the cell model stored in the capture" in proc.stderr
    assert "RP402" in codes and "/rapidplan/robot1/tf" in Decoded(out).by_topic
