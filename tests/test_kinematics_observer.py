"""`record --observe-joints`: the joint observer's own connection, recorded, makes roadmap moves observed (RP410)."""

from __future__ import annotations

import asyncio
import contextlib
import subprocess
import sys
from pathlib import Path

from analyzer.capture.reader import ReadReport, read_records
from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.cell import demo_cell_path, load_cell
from analyzer.checks.run import check_capture
from analyzer.protocol.loader import load_spec
from analyzer.protocol.records import (
    ChunkRecord,
    ClosedBy,
    ConnectionEvent,
    ConnectionEventKind,
    Direction,
    LineRecord,
)
from analyzer.proxy.server import Proxy
from analyzer.replay.client import LineClient
from analyzer.sim.server import start_sim
from analyzer.taps.joints import JointPoller
from analyzer.taps.recorder import RecorderTap

ROOT = Path(__file__).resolve().parents[1]


async def _session(capture: Path, hz: float | None) -> int:
    spec = load_spec()
    sim = await start_sim("127.0.0.1", 0, cells=(demo_cell_path(),), speedup=2.0)
    writer = CaptureWriter(capture, metadata_for("127.0.0.1:0", f"{sim.host}:{sim.port}"), foxglove_log=False)
    taps: list = [RecorderTap(writer)]
    proxy: Proxy
    observer = None
    if hz:  # as analyzer.taps.run wires it
        observer = JointPoller((sim.host, sim.port), hz, writer.submit, lambda: proxy.reserve_connection_number(),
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


def _rec(conn: int, d: Direction, text: str, t: int = 0) -> ChunkRecord:
    """A line as the proxy hands it to its taps: the chunk that carried it."""
    return ChunkRecord(conn, d, t, text.encode() + b"\r\n")


def test_observer_sees_a_move_whatever_the_topic_case_and_pairs_it_like_the_checker():
    spec = load_spec()
    obs = JointPoller(("127.0.0.1", 9), 10.0, lambda r: None, lambda: 99, spec)
    obs.connection(ConnectionEvent(1, 0, ConnectionEventKind.OPEN, "127.0.0.1:5000", "u"))
    obs.chunk(_rec(1, Direction.CLIENT, "{topic: GetMode, id: 1}"))
    obs.chunk(_rec(1, Direction.CLIENT, "{topic: move, id: 2, data: {robot_name: robot1, target: home}}"))
    # GetMode went unanswered: the Move's Response is still the Move's (the checker resynchronises by topic)
    obs.chunk(_rec(1, Direction.CONTROLLER, "{topic: Move, type: Response, id: 2, data: {seq: 7}}"))
    assert obs._robots() == ["robot1"]
    obs.chunk(_rec(1, Direction.CONTROLLER, "{topic: Move, type: DelayedResponse, id: 2, data: {seq: 7}}"))
    assert obs._robots() == []
    obs.chunk(_rec(1, Direction.CLIENT, "{topic: COMBINEDMOVE, id: 3, data: {robot_name: robot2, target: x}}"))
    obs.chunk(_rec(1, Direction.CONTROLLER, "{topic: CombinedMove, type: Response, id: 3, data: {seq: 8}}"))
    assert obs._robots() == ["robot2"]
    obs.connection(ConnectionEvent(1, 1, ConnectionEventKind.CLOSE, "127.0.0.1:5000", "u", ClosedBy.CLIENT, "eof"))
    assert obs._robots() == []  # the close settles the seq: no poll for a move nobody will finish


async def _overlong(capsys) -> tuple[int, list]:
    async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        with contextlib.suppress(Exception):
            while await reader.readline():
                writer.write(b"{topic: GetJointConfiguration, type: Response, data: {joints: [" + b"0, " * 40000
                             + b"0]}}\r\n")
                await writer.drain()

    server = await asyncio.start_server(handle, "127.0.0.1", 0)
    port = server.sockets[0].getsockname()[1]
    recs: list = []
    numbers = iter(range(100, 200))
    obs = JointPoller(("127.0.0.1", port), 50.0, recs.append, lambda: next(numbers), load_spec())
    obs.running(None)  # type: ignore[arg-type]
    obs.move_started(7, "robot1")
    await asyncio.sleep(0.5)
    assert obs._task is not None and not obs._task.done()  # the poll task survives
    await obs.stop()
    server.close()
    await server.wait_closed()
    return obs.polls, recs


def test_observer_says_once_when_a_reply_is_over_64_kib_and_keeps_going(capsys):
    polls, recs = asyncio.run(_overlong(capsys))
    err = capsys.readouterr().err
    assert err.count("longer than the reader's limit") == 1, err
    assert polls == 0
    closes = [r for r in recs if isinstance(r, ConnectionEvent) and r.kind is ConnectionEventKind.CLOSE]
    assert len(closes) >= 2 and closes[0].closed_by is ClosedBy.PROXY  # it reconnected after the first
