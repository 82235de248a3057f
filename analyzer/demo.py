"""The main job on the embedded demo cell, in one process: simulator, recording proxy, scripted client.

`record_demo()` starts the simulator with the demo cell on a free loopback port, the recording proxy in front of
it (the same Proxy + RecorderTap that `record` runs), and drives the commissioning session of
`analyzer.demo_script` through the proxy: the PLC connection in YAML, and, while the robot is in OPERATION, an HMI
connection in CSV. The capture is then an ordinary MCAP file that `check` and `report` read like any other.
"""

from __future__ import annotations

import asyncio
import socket
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

from analyzer.capture.attachments import Attachment
from analyzer.capture.writer import CaptureWriter, check_writable, metadata_for
from analyzer.cell import demo_cell_path
from analyzer.demo_script import HMI_SESSION, PLC_SESSION, Step
from analyzer.protocol.loader import load_spec
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.server import Proxy
from analyzer.replay.client import LineClient
from analyzer.sim.server import start_sim
from analyzer.taps.recorder import RecorderTap

# Simulated motion runs this many times faster than a real robot, so the demo takes seconds, not minutes.
DEMO_SPEEDUP = 20.0


@dataclass(frozen=True, slots=True)
class DemoRecording:
    capture: Path
    cell: Path
    requests: int
    refused: int  # requests the simulator answered with a non-zero code (some are the deliberate mistakes)


def default_capture_path(root: Path = Path("captures")) -> Path:
    return root / f"demo-{datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')}.mcap"


async def _run(client: LineClient, steps: tuple[Step, ...], counts: list[int]) -> None:
    for step in steps:
        ex = await client.send(step.line, wait=step.wait, timeout=30.0)
        counts[0] += 1
        if not ex.ok:
            counts[1] += 1


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _cell_attachments(cell: Path) -> list[Attachment]:
    """The demo cell as `record --cell` stores it in the capture: check and report find it there."""
    from analyzer.capture.attachments import cell_attachments
    from analyzer.cell import load_cell
    from analyzer.cell.bundle import bundle_of

    b = bundle_of(load_cell(cell))
    return cell_attachments(b.files, b.cell)


async def _start_recording_proxy(capture: Path, upstream: tuple[str, int], cell: Path, speedup: float
                                 ) -> tuple[Proxy, CaptureWriter]:
    """The proxy on a free loopback port, recording into `capture`. The port is chosen before the writer opens
    the file, so the capture's metadata names the address the clients really used."""
    attachments = _cell_attachments(cell)
    for attempt in range(5):
        port = _free_port()
        writer = CaptureWriter(capture, metadata_for(f"127.0.0.1:{port}", f"{upstream[0]}:{upstream[1]}",
                                                      demo="true", cell=str(cell), sim_speedup=str(speedup)))
        for a in attachments:
            writer.add_attachment(a.name, a.media_type, a.data)
        proxy = Proxy(("127.0.0.1", port), upstream, [RecorderTap(writer)])
        try:
            await proxy.start()
            return proxy, writer
        except OSError:  # somebody took the port in between: try another
            writer.close()
            capture.unlink(missing_ok=True)
            if attempt == 4:
                raise
    raise AssertionError("unreachable")


async def record_demo(capture: Path, spec: ApiSpec | None = None, speedup: float = DEMO_SPEEDUP) -> DemoRecording:
    """Record the demo session into `capture` (raises CaptureError when it cannot be written)."""
    spec = spec or load_spec()
    cell = demo_cell_path()
    check_writable(capture)
    sim = await start_sim("127.0.0.1", 0, cells=(cell,), speedup=speedup)
    try:
        proxy, writer = await _start_recording_proxy(capture, (sim.host, sim.port), cell, speedup)
    except BaseException:
        await sim.close()
        raise
    counts = [0, 0]
    try:
        plc = await LineClient.connect("127.0.0.1", proxy.port, spec)
        # The PLC brings the cell up; the HMI joins once the robot is in OPERATION and polls in CSV.
        split = next(i for i, s in enumerate(PLC_SESSION) if "AcquireControl" in s.line)
        await _run(plc, PLC_SESSION[:split], counts)
        hmi = await LineClient.connect("127.0.0.1", proxy.port, spec)
        await asyncio.gather(_run(plc, PLC_SESSION[split:], counts), _run(hmi, HMI_SESSION, counts))
        await hmi.close()
        await plc.close()
    finally:
        await proxy.stop(drain_seconds=0.5)  # closes the writer through RecorderTap.done()
        writer.close()
        await sim.close()
    if writer.error:
        from analyzer.capture.format import CaptureError

        raise CaptureError(f"{capture}: recording failed: {writer.error}")
    return DemoRecording(capture, cell, counts[0], counts[1])
