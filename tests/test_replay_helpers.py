"""Shared by the replay and diff tests: record a scripted client session through the real proxy into a real sim."""

from __future__ import annotations

import asyncio
from collections.abc import Awaitable, Sequence
from pathlib import Path
from typing import Any

from analyzer.capture.writer import CaptureWriter, metadata_for
from analyzer.protocol.spec import ApiSpec
from analyzer.proxy.server import Proxy
from analyzer.replay.client import LineClient
from analyzer.sim.faults import Fault
from analyzer.sim.server import start_sim
from analyzer.taps.recorder import RecorderTap

SPEEDUP = 50.0  # moves take tens of milliseconds
R = "robot_name: robot1"

# (line, wait): the demo's commissioning day in miniature, with garbage, an odd terminator and a queued move.
SESSION: tuple[tuple[str | bytes, str], ...] = (
    ("{topic: GetMode, id: 1}", "response"),
    ("{topic: LoadProject, id: 2, data: {project_name: demo}}", "delayed"),
    ("{topic: EnterOperationMode, id: 3}", "delayed"),
    (f"{{topic: AcquireControl, id: 4, data: {{{R}}}}}", "response"),
    (f"{{topic: Move, id: 5, data: {{{R}, target: home, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetJointConfiguration, id: 6, data: {{{R}}}}}", "response"),
    (b"this is not yaml at all\n", "response"),
    (f"{{topic: Move, id: 7, data: {{{R}, target: pick_approach, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetTCPPose, id: 8, data: {{{R}}}}}", "response"),
    (f"{{topic: Move, id: 9, data: {{{R}, target: home, move_type: direct}}}}", "response"),
    (f"{{topic: Move, id: 10, data: {{{R}, target: pick_approach, move_type: direct}}}}", "delayed"),
    (f"{{topic: GetJointConfiguration, id: 11, data: {{{R}}}}}", "response"),
    ("{topic: EnterConfigurationMode, id: 12}", "response"),
    (f"{{topic: Move, id: 13, data: {{{R}, target: home, move_type: direct}}}}", "response"),
    ("{topic: GetMode, id: 14}", "response"),
)
HMI: tuple[tuple[str | bytes, str], ...] = (
    ("{topic: SetResponseType, data: {response_type: csv}}", "response"),
    ("{topic: GetMode}", "response"),
    (f"{{topic: GetJointConfiguration, data: {{{R}}}}}", "response"),
)


def run(coro: Awaitable[Any], timeout: float = 20.0) -> Any:
    async def main() -> Any:
        return await asyncio.wait_for(coro, timeout)

    return asyncio.run(main())


async def drive(client: LineClient, steps: Sequence[tuple[str | bytes, str]]) -> None:
    for line, wait in steps:
        ex = await client.send(line, wait="response", timeout=5.0)
        if wait == "delayed" and ex.seq is not None:
            await client.wait_delayed(ex, 5.0)
    # the last move is still running: let its DelayedResponse come before closing, as the original did
    await asyncio.sleep(0.3)


async def record_session(out: Path, spec: ApiSpec, faults: Sequence[Fault] = (),
                         hmi: bool = True, odd: bool = False) -> Path:
    """The original capture: scripted client -> proxy with the recorder -> simulator."""
    sim = await start_sim(faults=faults, speedup=SPEEDUP)
    writer = CaptureWriter(out, metadata_for("127.0.0.1:0", f"127.0.0.1:{sim.port}"))
    proxy = Proxy(("127.0.0.1", 0), ("127.0.0.1", sim.port), [RecorderTap(writer)])
    await proxy.start()
    try:
        plc = await LineClient.connect("127.0.0.1", proxy.port, spec)
        await drive(plc, SESSION)
        await plc.close()
        if hmi:
            c2 = await LineClient.connect("127.0.0.1", proxy.port, spec)
            await drive(c2, HMI)
            await c2.close()
        if odd:
            # a CR terminator, then a line of 3000 bytes, which the controller drops and answers by closing
            c3 = await LineClient.connect("127.0.0.1", proxy.port, spec)
            await c3.send(b"{topic: GetMode, id: 31}\r", wait="none")  # the CR completes with the next byte
            await c3.send(b"{topic: UserLog, data: {message: " + b"x" * 3000 + b"}}\r\n", wait="none")
            await asyncio.sleep(0.2)
            await c3.close()
        await asyncio.sleep(0.05)
    finally:
        await proxy.stop()
        await sim.close()
    return out
