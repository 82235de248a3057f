"""`record --observe-joints`: the joint observer's own connection, recorded, makes roadmap moves observed (RP410)."""

from __future__ import annotations

import asyncio
import subprocess
import sys
from pathlib import Path

from analyzer.capture.reader import ReadReport, read_records
from analyzer.capture.records import ConnectionEvent, ConnectionEventKind, Direction, LineRecord
from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.cell import demo_cell_path, load_cell
from analyzer.checks.run import check_capture
from analyzer.client import LineClient
from analyzer.protocol.spec import load_spec
from analyzer.proxy.observer import JointObserver
from analyzer.proxy.recorder import RecorderTap
from analyzer.proxy.server import Proxy
from analyzer.sim.server import start_sim

ROOT = Path(__file__).resolve().parents[1]


async def _session(capture: Path, hz: float | None) -> int:
    spec = load_spec()
    sim = await start_sim("127.0.0.1", 0, cells=(demo_cell_path(),), speedup=2.0)
    writer = CaptureWriter(capture, metadata_for("127.0.0.1:0", f"{sim.host}:{sim.port}"), foxglove_log=False)
    taps: list = [RecorderTap(writer)]
    proxy: Proxy
    observer = None
    if hz:  # as analyzer.proxy.run wires it
        observer = JointObserver((sim.host, sim.port), hz, writer.submit, lambda: proxy.reserve_connection_number(),
                                 spec)
        taps.insert(1, observer)
    proxy = Proxy(("127.0.0.1", 0), (sim.host, sim.port), taps)
    await proxy.start()
    try:
        c = await LineClient.connect("127.0.0.1", proxy.port, spec)
        await c.send("{topic: LoadProject, id: 1, data: {project_name: demo}}", wait="delayed")
        await c.send("{topic: EnterOperationMode, id: 2}", wait="delayed")
        await c.send("{topic: GetJointConfiguration, id: 3, data: {robot_name: robot1}}")
        ex = await c.send("{topic: Move, id: 4, data: {robot_name: robot1, target: pick_approach, move_type: roadmap}}",
                          wait="delayed", timeout=20)
        assert ex.delayed is not None
        await c.send("{topic: GetJointConfiguration, id: 5, data: {robot_name: robot1}}")
        await c.close()
        await asyncio.sleep(0.3)
    finally:
        if observer is not None:
            await observer.stop()
        await proxy.stop()
        await sim.close()
    return observer.polls if observer is not None else 0


def test_observer_polls_on_its_own_connection_and_the_roadmap_move_is_observed(tmp_path):
    spec, cell = load_spec(), load_cell()
    cap = tmp_path / "obs.mcap"
    polls = asyncio.run(_session(cap, 20.0))
    assert polls >= 3
    recs = list(read_records([cap], ReadReport()))
    opens = [r for r in recs if isinstance(r, ConnectionEvent) and r.kind is ConnectionEventKind.OPEN]
    assert len(opens) == 2 and opens[0].connection != opens[1].connection
    obs = opens[1].connection
    obs_client = [r for r in recs if isinstance(r, LineRecord) and r.connection == obs and r.direction is Direction.CLIENT]
    assert obs_client and all(b"GetJointConfiguration" in r.line.data for r in obs_client)
    result = check_capture([cap], spec, cell=cell)
    codes = [g.first.code for g in result.groups]
    assert "RP410" not in codes, [g.first.message for g in result.groups]
    assert not [c for c in codes if c.startswith(("RP2", "RP1"))], [g.first.message for g in result.groups]
    # without the observer the same session's roadmap move is unobserved
    cap2 = tmp_path / "plain.mcap"
    asyncio.run(_session(cap2, None))
    assert "RP410" in [g.first.code for g in check_capture([cap2], spec, cell=cell).groups]


def test_record_has_the_observe_joints_option():
    p = subprocess.run([sys.executable, "-m", "analyzer", "record", "--help"], capture_output=True, text=True,
                       cwd=ROOT, timeout=60)
    assert "--observe-joints" in p.stdout
