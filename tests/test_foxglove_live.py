"""record --foxglove-ws: a client speaking the Foxglove WebSocket protocol watches a scripted session live.

The client offers both subprotocol names as the Foxglove app does: `foxglove.websocket.v1` (the protocol's
original name) and `foxglove.sdk.v1`, the only one the foxglove-sdk server accepts (0.30: a client offering
just the old name gets HTTP 400). The messages (serverInfo, advertise, subscribe, binary MessageData) are the
protocol's.

Real parts: `rapidplan-analyzer sim` as the controller, `rapidplan-analyzer record` as the proxy (subprocesses),
a TCP client sending the script, and a `websockets` client with subprotocol foxglove.websocket.v1 that subscribes
and decodes each message with the protobuf schema the server advertised.
"""

from __future__ import annotations

import asyncio
import base64
import json
import math
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

from analyzer.capture import Direction, LineRecord, read_records
from tests.processes import free_port, spawn, stop_all, wait_listening

websockets = pytest.importorskip("websockets")
from websockets.asyncio.client import connect  # noqa: E402
from websockets.typing import Subprotocol  # noqa: E402

SCRIPT = [b"{topic: GetMode, id: 1}\r\n", b"{topic: ClearFaults, id: 2, data: {reset_connection: maybe}}\r\n",
          b"{topic: GetMode, id: 3}\r\n", b"{topic: EnterOperationMode, id: 4}\r\n", b"{topic: GetMode, id: 5}\r\n"]


def _decoder(channel: dict[str, Any]) -> Any:
    fds = descriptor_pb2.FileDescriptorSet.FromString(base64.b64decode(channel["schema"]))
    pool = descriptor_pool.DescriptorPool()
    for fd in fds.file:
        pool.Add(fd)
    return message_factory.GetMessageClass(pool.FindMessageTypeByName(channel["schemaName"]))


async def _watch(ws_port: int, proxy_port: int) -> tuple[list[Any], list[Any], list[dict[str, Any]], bytes]:
    url = f"ws://127.0.0.1:{ws_port}"
    offered = [Subprotocol("foxglove.websocket.v1"), Subprotocol("foxglove.sdk.v1")]
    async with connect(url, subprotocols=offered, max_size=None) as ws:
        assert ws.subprotocol in offered
        info = json.loads(await asyncio.wait_for(ws.recv(), 10))
        assert info["op"] == "serverInfo" and info["name"] == "rapidplan-analyzer"
        channels: dict[str, dict[str, Any]] = {}
        while not {"/rapidplan/log", "/rapidplan/findings", "/rapidplan/mode"} <= set(channels):
            msg = json.loads(await asyncio.wait_for(ws.recv(), 10))
            if msg["op"] == "advertise":
                channels.update({c["topic"]: c for c in msg["channels"]})
        subs = {1: "/rapidplan/log", 2: "/rapidplan/findings", 3: "/rapidplan/mode"}
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()]}))
        await asyncio.sleep(0.3)
        log_cls, find_cls = _decoder(channels["/rapidplan/log"]), _decoder(channels["/rapidplan/findings"])
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy_port)
        received = b""
        for line in SCRIPT:
            writer.write(line)
            await writer.drain()
            received += await asyncio.wait_for(reader.readline(), 10)
        lines: list[Any] = []
        findings: list[Any] = []
        modes: list[dict[str, Any]] = []
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not (
                len([m for m in lines if m.name.endswith(("client", "controller"))]) >= 2 * len(SCRIPT)
                and findings and modes):
            try:
                data = await asyncio.wait_for(ws.recv(), 2)
            except TimeoutError:
                continue
            if isinstance(data, str):
                continue
            assert data[0] == 0x01  # MessageData: opcode, subscription id, log time, payload
            sub, _t = struct.unpack_from("<IQ", data, 1)
            payload = data[13:]
            if subs[sub] == "/rapidplan/log":
                lines.append(log_cls.FromString(payload))
            elif subs[sub] == "/rapidplan/findings":
                findings.append(find_cls.FromString(payload))
            else:
                modes.append(json.loads(payload))
        writer.close()
        return lines, findings, modes, received


def test_a_foxglove_client_sees_the_session_live_and_the_bytes_pass_unchanged(tmp_path: Path) -> None:
    sim_port, proxy_port, ws_port = free_port(), free_port(), free_port()
    sim = spawn("sim", "--listen", f"127.0.0.1:{sim_port}", "--speedup", "50", "--quiet", cwd=tmp_path,
                text=True)
    rec = None
    try:
        wait_listening(sim_port, sim)
        rec = spawn("record", "--listen", f"127.0.0.1:{proxy_port}", "--upstream", f"127.0.0.1:{sim_port}",
                     "--out", "live.mcap", "--no-live", "--foxglove-ws", f"127.0.0.1:{ws_port}", cwd=tmp_path, text=True)
        wait_listening(proxy_port, rec)
        lines, findings, modes, received = asyncio.run(_watch(ws_port, proxy_port))
        rec.send_signal(signal.SIGINT)
        _out, err = rec.communicate(timeout=30)
        assert rec.returncode == 0, err
        assert f"foxglove: serving ws://127.0.0.1:{ws_port}" in err
    finally:
        stop_all(rec, sim)
    # the bytes went through unchanged, and the capture holds them
    records = [r for r in read_records([tmp_path / "live.mcap"]) if isinstance(r, LineRecord)]
    client = b"".join(r.line.wire for r in records if r.direction is Direction.CLIENT)
    controller = b"".join(r.line.wire for r in records if r.direction is Direction.CONTROLLER)
    assert client == b"".join(SCRIPT) and controller == received
    # the viewer got every line, in the order the proxy forwarded them, named by connection and direction
    conv = [m for m in lines if m.name.endswith(("client", "controller"))]
    assert any(m.message.startswith("connection open") for m in lines)  # and the connection events
    want = [(f"#{r.connection} {r.direction.value}", r.line.data.decode("latin-1"), r.line.index) for r in records]
    assert [(m.name, m.message, m.line) for m in conv] == want
    sent = [m.message for m in conv if m.name.endswith("client")]
    assert sent == [s.decode().rstrip("\r\n") for s in SCRIPT]
    # and the live checker's finding, at ERROR, pointing at the line
    rp113 = [f for f in findings if f.name == "RP113 invalid-boolean"]
    assert rp113 and rp113[0].level == 4 and rp113[0].line == 2 and rp113[0].file.endswith("client")
    assert modes and modes[0] == {"mode": "CONFIG", "value": 0}, modes  # the mode the live checker follows


def test_foxglove_ws_port_in_use_fails_before_listening(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        proc = subprocess.run([sys.executable, "-m", "analyzer", "record", "--listen", "127.0.0.1:0", "--upstream",
                               "127.0.0.1:9", "--no-live", "--out", "x.mcap", "--foxglove-ws", f"127.0.0.1:{port}"],
                              cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "--foxglove-ws" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "x.mcap").exists()


async def _robot_rows(ws_port: int, proxy_port: int, script: list[bytes]) -> list[dict[str, Any]]:
    """Send `script` through the proxy, then subscribe to the first robot topic advertised; its rows come
    again every second, so a viewer that subscribes late still sees the state."""
    offered = [Subprotocol("foxglove.websocket.v1"), Subprotocol("foxglove.sdk.v1")]
    async with connect(f"ws://127.0.0.1:{ws_port}", subprotocols=offered, max_size=None) as ws:
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy_port)
        for line in script:
            writer.write(line)
            await writer.drain()
            reply = await asyncio.wait_for(reader.readline(), 10)
            while b"LoadProject" in line and b"DelayedResponse" not in reply:  # the project is loaded then
                reply = await asyncio.wait_for(reader.readline(), 30)
        robot: dict[str, Any] | None = None
        rows: list[dict[str, Any]] = []
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and len(rows) < 2:
            try:
                data = await asyncio.wait_for(ws.recv(), 2)
            except TimeoutError:
                continue
            if isinstance(data, str):
                msg = json.loads(data)
                if msg["op"] == "advertise" and robot is None:
                    robot = next((c for c in msg["channels"] if c["topic"].startswith("/rapidplan/robots/")), None)
                    if robot is not None:
                        await ws.send(json.dumps({"op": "subscribe",
                                                  "subscriptions": [{"id": 9, "channelId": robot["id"]}]}))
                continue
            sub, _t = struct.unpack_from("<IQ", data, 1)
            if sub == 9:
                rows.append(json.loads(data[13:]))
        writer.close()
        return rows


def test_a_late_foxglove_client_sees_each_robots_state_as_the_live_checker_follows_it(tmp_path: Path) -> None:
    sim_port, proxy_port, ws_port = free_port(), free_port(), free_port()
    sim = spawn("sim", "--listen", f"127.0.0.1:{sim_port}", "--speedup", "50", "--quiet", cwd=tmp_path,
                text=True)
    rec = None
    script = [b"{topic: LoadProject, id: 1, data: {project_name: demo}}\r\n",
              b"{topic: GetJointConfiguration, id: 2, data: {robot_name: robot1}}\r\n"]
    try:
        wait_listening(sim_port, sim)
        rec = spawn("record", "--listen", f"127.0.0.1:{proxy_port}", "--upstream", f"127.0.0.1:{sim_port}",
                    "--out", "live.mcap", "--no-live", "--foxglove-ws", f"127.0.0.1:{ws_port}", cwd=tmp_path,
                    text=True)
        wait_listening(proxy_port, rec)
        rows = asyncio.run(_robot_rows(ws_port, proxy_port, script))
        rec.send_signal(signal.SIGINT)
        rec.communicate(timeout=30)
    finally:
        stop_all(rec, sim)
    assert len(rows) >= 2, rows
    assert rows[-1]["robot"] == "robot1" and rows[-1]["known"] is True, rows
    assert set(rows[-1]) == {"robot", "active", "connected", "control", "preset", "known"}


MOTION_SCRIPT = [
    (b"{topic: LoadProject, id: 1, data: {project_name: demo}}\r\n", True),
    (b"{topic: EnterOperationMode, id: 2}\r\n", False),
    (b"{topic: AcquireControl, id: 3, data: {robot_name: robot1}}\r\n", False),
    (b"{topic: GetJointConfiguration, id: 4, data: {robot_name: robot1}}\r\n", False),
    (b"{topic: Move, id: 5, data: {robot_name: robot1, target: pick_approach, move_type: direct}}\r\n", True),
    (b"{topic: GetJointConfiguration, id: 6, data: {robot_name: robot1}}\r\n", False),
]


async def _watch_motion(ws_port: int, proxy_port: int) -> tuple[dict[str, list[Any]], list[bytes]]:
    """Subscribe to the cell's channels, run MOTION_SCRIPT through the proxy, collect what arrives."""
    offered = [Subprotocol("foxglove.websocket.v1"), Subprotocol("foxglove.sdk.v1")]
    want = {"/rapidplan/robot1/tf", "/rapidplan/robot1/joints", "/rapidplan/geometry", "/robot_description"}
    async with connect(f"ws://127.0.0.1:{ws_port}", subprotocols=offered, max_size=None) as ws:
        channels: dict[str, dict[str, Any]] = {}
        deadline = time.monotonic() + 20
        while not want <= set(channels) and time.monotonic() < deadline:
            msg = json.loads(await asyncio.wait_for(ws.recv(), 10))
            if msg["op"] == "advertise":
                channels.update({c["topic"]: c for c in msg["channels"]})
        assert want <= set(channels), sorted(channels)
        subs = dict(enumerate(sorted(want), start=1))
        await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
            {"id": i, "channelId": channels[t]["id"]} for i, t in subs.items()]}))
        got: dict[str, list[Any]] = {t: [] for t in want}
        decoders = {t: _decoder(channels[t]) for t in want if channels[t]["encoding"] == "protobuf"}

        async def collect(seconds: float) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                try:
                    data = await asyncio.wait_for(ws.recv(), 0.5)
                except TimeoutError:
                    continue
                if isinstance(data, bytes) and data[0] == 1:
                    sub = struct.unpack_from("<I", data, 1)[0]
                    topic = subs[sub]
                    body = data[13:]
                    got[topic].append(decoders[topic].FromString(body) if topic in decoders else json.loads(body))

        await collect(1.0)  # the cell's geometry and the robot's base, at the subscription
        reader, writer = await asyncio.open_connection("127.0.0.1", proxy_port)
        replies: list[bytes] = []
        for line, delayed in MOTION_SCRIPT:
            writer.write(line)
            await writer.drain()
            reply = await asyncio.wait_for(reader.readline(), 10)
            replies.append(reply)
            while delayed and b"DelayedResponse" not in reply:
                reply = await asyncio.wait_for(reader.readline(), 30)
                replies.append(reply)
        await collect(3.0)
        writer.close()
        return got, replies


def test_with_a_cell_the_foxglove_client_sees_the_robot_move_as_the_replies_reveal_it(tmp_path: Path) -> None:
    from analyzer.cell.cell import demo_cell_path

    sim_port, proxy_port, ws_port = free_port(), free_port(), free_port()
    sim = spawn("sim", "--listen", f"127.0.0.1:{sim_port}", "--speedup", "20", "--quiet", cwd=tmp_path, text=True)
    rec = None
    try:
        wait_listening(sim_port, sim)
        rec = spawn("record", "--listen", f"127.0.0.1:{proxy_port}", "--upstream", f"127.0.0.1:{sim_port}",
                    "--out", "live.mcap", "--no-live", "--cell", str(demo_cell_path()),
                    "--foxglove-ws", f"127.0.0.1:{ws_port}", cwd=tmp_path, text=True)
        wait_listening(proxy_port, rec)
        got, replies = asyncio.run(_watch_motion(ws_port, proxy_port))
        rec.send_signal(signal.SIGINT)
        _out, err = rec.communicate(timeout=30)
        assert rec.returncode == 0, err
    finally:
        stop_all(rec, sim)
    assert "<robot" in got["/robot_description"][0]["data"]
    assert got["/rapidplan/geometry"] and all(e.frame_locked for e in got["/rapidplan/geometry"][0].entities)
    # the joints the controller reported, as the viewer got them (degrees on the wire, radians in Foxglove)
    reported = [yaml.safe_load(r)["data"]["joints"] for r in replies if b"GetJointConfiguration" in r]
    assert len(reported) == 2
    seen = [[round(math.degrees(j.position), 3) for j in m.joints] for m in got["/rapidplan/robot1/joints"]]
    for joints in reported:
        assert [round(float(v), 3) for v in joints] in seen, (joints, seen)
    assert len(seen) > 2  # and the move's samples between them, at its DelayedResponse
    links = {tf.child_frame_id for m in got["/rapidplan/robot1/tf"] for tf in m.transforms}
    assert len(links) > 3  # every link's frame, not only the base
    times = [m.timestamp.seconds * 10**9 + m.timestamp.nanos for m in got["/rapidplan/robot1/joints"]]
    assert times == sorted(times)
    # the bytes went through unchanged
    records = [r for r in read_records([tmp_path / "live.mcap"]) if isinstance(r, LineRecord)]
    assert b"".join(r.line.wire for r in records if r.direction is Direction.CONTROLLER) == b"".join(replies)
