from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import RULES_OVERLAY_HELP, fail, load_rules
from analyzer.sim.faults import FAULT_HELP

_FAULTS = "; ".join(f"{f.value}: {text}" for f, text in FAULT_HELP.items())


def sim(
    listen: Annotated[str, typer.Option(help="HOST:PORT to listen on")] = "127.0.0.1:9999",
    cell: Annotated[list[Path] | None, typer.Option(help="extra cell.yaml whose project the controller knows "
                                                    "(repeatable; the demo project is always there)")] = None,
    fault: Annotated[str | None, typer.Option(help=f"comma-separated fault profiles. {_FAULTS}")] = None,
    speedup: Annotated[float, typer.Option(help="simulated time runs this many times faster (moves, delays)")] = 1.0,
    verbose: Annotated[bool, typer.Option("--verbose/--quiet", help="log connections and rejected requests")] = True,
    rules_overlay: Annotated[Path | None, typer.Option("--rules-overlay", help=RULES_OVERLAY_HELP +
                                                       "; the simulator then answers as that firmware does")] = None,
) -> None:
    """Run the RapidPlan 2.4 controller simulator (see `rapidplan-analyzer docs simulator`)."""
    import logging

    from analyzer.proxy.addresses import parse_hostport
    from analyzer.sim.faults import FaultError, parse_faults
    from analyzer.sim.server import run_sim

    try:
        host, port = parse_hostport(listen)
        faults = parse_faults(fault)
    except (ValueError, FaultError) as e:
        fail(str(e))
    if speedup <= 0:
        fail("--speedup must be positive")
    from analyzer.cell import CellError, load_cell

    for c in cell or []:
        if not c.is_file():
            fail(f"{c}: no such cell file")
        try:  # before listening: a client must never meet a simulator running a misread cell
            load_cell(c)
        except CellError as e:
            fail(str(e))
    logging.basicConfig(level=logging.INFO if verbose else logging.WARNING, format="sim: %(message)s")
    try:
        run_sim(host, port, cells=cell or [], faults=faults, speedup=speedup,
                spec=load_rules(rules_overlay) if rules_overlay is not None else None)
    except OSError as e:
        fail(f"cannot listen on {listen}: {e.strerror or e}")
