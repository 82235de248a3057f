from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from analyzer.commands import fail


def import_pcap(
    pcap: Annotated[Path, typer.Argument(help="a .pcap or .pcapng file (tcpdump, Wireshark, dumpcap)")],
    port: Annotated[int | None, typer.Option("--port", help="the controller's TCP port (default: the side that "
                                             "accepted the SYN; 9999 or the lower port for connections open before"
                                             " the capture)")] = None,
    controller: Annotated[str | None, typer.Option("--controller", metavar="HOST:PORT",
                                                   help="the controller's address: only its connections")] = None,
    out: Annotated[Path | None, typer.Option("--out", help="capture file (default captures/<pcap name>.mcap)")] = None,
    site: Annotated[str | None, typer.Option(help="site name, stored in the capture's metadata (fleet batch)")] = None,
    cell_id: Annotated[str | None, typer.Option(help="cell id, stored in the capture's metadata (fleet batch)")] = None,
) -> None:
    """Import a passive capture: reassemble its TCP connections into the same MCAP capture `record` writes.
    Bytes the capture missed become gap records; see docs/pcap.md."""
    from analyzer.capture.format import CaptureError, check_label
    from analyzer.capture.pcapimport import ControllerSide
    from analyzer.capture.pcapimport import import_pcap as run_import
    from analyzer.protocol.records import Direction

    if not pcap.is_file():
        fail(f"{pcap}: no such file")
    try:
        side = ControllerSide.parse(port, controller)
    except ValueError as e:
        fail(str(e))
    target = out or Path("captures") / f"{pcap.stem}.mcap"
    if target.resolve() == pcap.resolve():
        fail(f"--out {target}: would overwrite the pcap")
    try:  # who recorded what, as `record --site/--cell-id` stores it: the fleet's `batch` groups by these
        metadata = {k: check_label(v, f"--{k.replace('_', '-')}") for k, v in (("site", site), ("cell_id", cell_id))
                    if v is not None}
    except ValueError as e:
        fail(str(e))
    try:
        result = run_import(pcap, target, side, metadata,
                            on_note=lambda text: typer.echo(f"rapidplan-analyzer: {text}", err=True))
    except CaptureError as e:
        fail(str(e))
    info = result.info
    dropped = "not stated" if info.dropped is None else str(info.dropped)
    typer.echo(
        f"pcap: {pcap} ({info.container}, {', '.join(info.link_types) or 'no interface'}, snaplen {info.snaplen})\n"
        f"packets: {info.packets} (TCP {info.tcp}, other {info.not_tcp}, truncated {info.truncated}, "
        f"dropped by the capture: {dropped})\n"
        f"controller: {side.describe()}\n"
        f"connections: {result.connections}\n"
        f"lines: client→controller {result.lines[Direction.CLIENT]}, "
        f"controller→client {result.lines[Direction.CONTROLLER]}\n"
        f"gaps: {result.gaps} ({result.bytes_lost} bytes not in the capture)"
        + (f"\noverlaps: {result.overlaps} retransmitted copies differed ({result.overlap_bytes} bytes; first copy"
           " kept)" if result.overlaps else "")
        + f"\nfile: {result.out}"
    )
