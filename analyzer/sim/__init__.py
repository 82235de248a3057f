"""The RapidPlan 2.4 controller simulator: sans-IO `ControllerState`, asyncio server, fault profiles.

See docs/simulator.md. In-process use (tests, demo): `server = await start_sim(port=0, speedup=10)`, then
`server.host`, `server.port`, `await server.close()`; blocking: `run_sim(host, port, ...)`.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from analyzer.sim.faults import FAULT_HELP, Fault, FaultError, parse_faults
    from analyzer.sim.server import SimServer, run_sim, serve, start_sim
    from analyzer.sim.state import Close, ControllerState, Outgoing, Send, Stop

# Loaded on first use: `sim --help` text and the CLI's start-up import analyzer.sim.faults alone, and the
# simulator's state machine pulls in the kinematics (numpy, pinocchio).
_WHERE = {"FAULT_HELP": "faults", "Fault": "faults", "FaultError": "faults", "parse_faults": "faults",
          "SimServer": "server", "run_sim": "server", "serve": "server", "start_sim": "server",
          "Close": "state", "ControllerState": "state", "Outgoing": "state", "Send": "state", "Stop": "state"}


def __getattr__(name: str) -> Any:
    if name not in _WHERE:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"analyzer.sim.{_WHERE[name]}"), name)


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
