from __future__ import annotations

from typing import Annotated

import typer

from analyzer.commands import fail, version_line


def _topic(text: bytes) -> str | None:
    """Cheap topic extraction until the parser lands: the `topic:` value of a mapping, or a CSV first field."""
    i = text.find(b"topic:")
    if i >= 0:
        rest = text[i + 6 :].lstrip()
        end = len(rest)
        for sep in (b",", b"}", b" "):
            j = rest.find(sep)
            if 0 <= j < end:
                end = j
        return rest[:end].decode("latin-1").strip("'\"") or None
    if b"," in text and not text.startswith(b"{"):
        return text.split(b",", 1)[0].decode("latin-1").strip() or None
    return None




def info(capture: Annotated[str, typer.Argument(help="a capture file, a directory or a glob of rotated files")]) -> None:
    """Summarise a capture: duration, connections, lines, topics."""
    from collections import Counter

    from analyzer.capture import (
        CaptureError,
        ConnectionEvent,
        Direction,
        GapRecord,
        LineRecord,
        ReadReport,
        read_metadata,
        read_records,
        resolve_capture_paths,
    )
    from analyzer.capture.format import is_pcap_path

    try:
        paths = resolve_capture_paths(capture)
        metas = read_metadata(paths)
    except CaptureError as e:
        fail(str(e))
    report = ReadReport()
    first = last = None
    lines = {d: 0 for d in Direction}
    conns: set[int] = set()
    kinds: Counter[str] = Counter()
    topics: Counter[str] = Counter()
    gaps = lost = lost_bytes = 0
    for r in read_records(paths, report):
        first = r.time_ns if first is None else min(first, r.time_ns)
        last = r.time_ns if last is None else max(last, r.time_ns)
        if isinstance(r, LineRecord):
            if r.line.complete:
                lines[r.direction] += 1
            if r.line.offset == 0:
                t = _topic(r.line.data)
                if t:
                    topics[f"{r.direction.value}:{t}"] += 1
        elif isinstance(r, ConnectionEvent):
            conns.add(r.connection)
            kinds[r.kind.value] += 1
        elif isinstance(r, GapRecord):
            gaps += 1
            lost += r.lines_lost
            lost_bytes += r.bytes_lost
    nothing = report.nothing_read()
    if nothing is not None:
        fail(nothing)
    m = metas[0] if metas else {}
    duration = (last - first) / 1e9 if first is not None and last is not None else 0.0
    echo = _echo
    pcap = m.get("source") == "pcap"
    if pcap:  # a passive capture: say so, and what the capture itself reported
        echo(f"files: 1\n  {capture} (imported)" if is_pcap_path(capture)
             else f"files: {len(paths)}" + "".join(f"\n  {p}" for p in paths))
        echo(
            f"source: pcap {m.get('pcap_file', '?')} ({m.get('pcap_format', '?')}, link {m.get('pcap_link_type', '?')}"
            f", snaplen {m.get('pcap_snaplen', '?')}; packets {m.get('pcap_packets', '?')}, truncated "
            f"{m.get('pcap_truncated', '?')}, dropped by the capture: "
            f"{'not stated' if m.get('pcap_dropped') == 'unknown' else m.get('pcap_dropped', '?')}); "
            f"controller: {m.get('pcap_controller', '?')}"
        )
        echo(f"format: v{m.get('format_version', '?')}  tool: {m.get('tool_version', '?')}  "
             f"api: {m.get('api_version', '?')}")
    else:
        echo(f"files: {len(paths)}" + "".join(f"\n  {p}" for p in paths))
        echo(
            f"format: v{m.get('format_version', '?')}  tool: {m.get('tool_version', '?')}  "
            f"api: {m.get('api_version', '?')}  listen: {m.get('listen', '?')}  upstream: {m.get('upstream', '?')}"
        )
    echo(f"site: {m.get('site', '-')}  cell id: {m.get('cell_id', '-')}")
    echo(f"start: {m.get('start_time', '?')}  duration: {duration:.3f} s")
    echo(f"connections: {len(conns)}  " + "  ".join(f"{k}: {v}" for k, v in sorted(kinds.items())))
    echo(
        f"lines: client→controller {lines[Direction.CLIENT]}  controller→client {lines[Direction.CONTROLLER]}"
    )
    # A recorder gap and a lost tail are both lines not in the file: never "gaps: 0" alone on a cut-off file.
    state = "DAMAGED" if report.damaged else "INCOMPLETE"
    what = f"{lost_bytes} bytes not in the capture" if pcap else f"{lost} lines not recorded"
    echo(f"gaps: {gaps} ({what})" + (f"; {state}: see below" if report.incomplete else ""))
    from analyzer.capture.attachments import read_attachments

    atts = read_attachments(paths[0]) if paths else []
    if atts:
        echo(f"attachments: {len(atts)}" + "".join(f"\n  {a.name}  {a.media_type}  {len(a.data):,} bytes"
                                                  for a in atts))
    if topics:
        echo("topics:")
        for name, n in topics.most_common():
            echo(f"  {name:40} {n}")
    echo(f"read by: {version_line()}")  # which core runs here (compiled or pure)
    for p in report.problems:
        echo(f"{state}: {p}")
    if report.damaged:
        raise typer.Exit(2)


def _echo(text: str) -> None:
    from analyzer.term import printable

    typer.echo(printable(text))
