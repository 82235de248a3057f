"""The RapidPlan 2.4 controller simulator: sans-IO `ControllerState`, asyncio server, fault profiles.

See docs/simulator.md. In-process use (tests, demo): `server = await start_sim(port=0, speedup=10)`, then
`server.host`, `server.port`, `await server.close()`; blocking: `run_sim(host, port, ...)`.
"""

from analyzer.sim.faults import FAULT_HELP, Fault, FaultError, parse_faults
from analyzer.sim.server import SimServer, run_sim, serve, start_sim
from analyzer.sim.state import Close, ControllerState, Outgoing, Send, Stop

__all__ = [
    "FAULT_HELP",
    "Close",
    "ControllerState",
    "Fault",
    "FaultError",
    "Outgoing",
    "Send",
    "SimServer",
    "Stop",
    "parse_faults",
    "run_sim",
    "serve",
    "start_sim",
]
