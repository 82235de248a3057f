"""The data of the report's "Replay diff" section: a `DiffResult` of OLD -> NEW, placed on the NEW capture.

How this works: the report shows the NEW capture (the replay: what the controller answers now), and a difference
carries the OLD capture's connection and line. `diff_section` re-does the diff's own matching — connections by
`DiffResult.connections` (the pairs the diff used), requests by their order within the connection — to give each
difference the NEW capture's client line of the same request (`new_line`, with `new_connection`), so the page can
link it into the conversation view; `old_line` keeps the OLD one as text. A request the new run never sent, and a
connection only one side has, get `new_line` None (no link). The renderer turns (new_connection, new_line) into a
row of the lines table. Everything else is `DiffResult.to_json()` unchanged (docs/replay.md).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from analyzer.replay.conversation import Conversation
    from analyzer.replay.diff import DiffConfig, DiffResult


def diff_section(result: DiffResult, old: Conversation, new: Conversation) -> dict[str, Any]:
    """`result.to_json()` plus `old_line` / `new_line` per difference (see the module docstring)."""
    index_map: dict[tuple[int, int], int] = {}  # (old connection, old line) -> new line
    for oc, nc in result.connections:
        olog = old.connections.get(oc) if oc is not None else None
        nlog = new.connections.get(nc) if nc is not None else None
        if olog is None or nlog is None or oc is None:
            continue
        for a, b in zip(olog.requests, nlog.requests, strict=False):
            index_map[(oc, a.index)] = b.index
    doc = result.to_json()
    for d in doc["differences"]:
        kind, line = d.get("kind"), d.get("line")
        old_line: int | None = line
        new_line: int | None
        if kind == "connection":
            old_line = new_line = None
        elif kind == "request" and d.get("old") == "missing":  # only the new run sent it: `line` is the new one
            old_line, new_line = None, line
        elif kind == "request" and d.get("new") == "missing":
            new_line = None
        else:
            new_line = index_map.get((d.get("connection"), line))  # type: ignore[arg-type]
        d["old_line"] = old_line
        d["new_line"] = new_line
    return doc


def compare_captures(old_arg: str, new_arg: str, config: DiffConfig | None = None) -> dict[str, Any]:
    """Diff two captures as `rapidplan-analyzer diff` does and return the section data. Raises CaptureError,
    SpecError (one line) when a capture cannot be read."""
    from analyzer.protocol.loader import load_spec
    from analyzer.replay.diff import diff_conversations, parse_replay_map
    from analyzer.replay.source import load_capture

    spec = load_spec()
    a = load_capture(old_arg, spec)
    b = load_capture(new_arg, spec)
    result = diff_conversations(a.conversation, b.conversation, spec, config, parse_replay_map(b.metadata),
                                old_arg, new_arg, a.notes + b.notes)
    return diff_section(result, a.conversation, b.conversation)
