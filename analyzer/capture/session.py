"""A capture loaded into pandas tables: lines, connections, request<->reply links and settings.

How this works: `Session.load(capture)` streams the records once through the checker's reply lifecycle
(`analyzer.protocol.lifecycle.Lifecycle`: the one place that pairs requests and replies) with a
`SessionBuilder` as its observer. The builder keeps rows as small tuples and turns every 65,536 of them into a
pyarrow record batch, so memory holds packed columns, not Python objects per line; `build()` concatenates the
batches into DataFrames (strings as pyarrow-backed `string` columns). `analyzer.checks.run.check_capture`
builds the same tables in the same pass as the rules.

Tables (one row per ...):
- `lines`: line (first piece of a long one) — connection, direction, index, time_ns, terminator, text, kind
  (request | Response | Feedback | DelayedResponse | malformed), topic, format (yaml | csv), code, id, seq,
  complete, oversize
- `links`: request — connection, request_line, topic, id, request_ns, response_line, response_ns,
  response_code, seq, delayed_line, delayed_code, feedback_lines (list)
- `connections`: connection — client, client_ip, upstream, opened_ns, closed_ns, closed_by, reason, errors
- `settings`: per-connection change of response type or units — connection, time_ns, line, name, value

Derived: `Session.replies()` — one row per immediate Response and per DelayedResponse the lifecycle paired
with its request (the latency table of the report and of `export --table replies`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pandas as pd
import pyarrow as pa

from analyzer.capture.reader import ReadReport, read_metadata, read_records, resolve_capture_paths
from analyzer.protocol.framer import Line
from analyzer.protocol.records import ConnectionEvent, ConnectionEventKind

if TYPE_CHECKING:
    from analyzer.protocol.events import PendingRequest, SeqState
    from analyzer.protocol.spec import ApiSpec

_BATCH = 65536

LINE_SCHEMA = pa.schema([
    ("connection", pa.int32()), ("direction", pa.string()), ("index", pa.int64()), ("time_ns", pa.int64()),
    ("terminator", pa.string()), ("text", pa.string()), ("kind", pa.string()), ("topic", pa.string()),
    ("format", pa.string()), ("code", pa.int64()), ("id", pa.string()), ("seq", pa.int64()),
    ("complete", pa.bool_()), ("oversize", pa.bool_()),
])
LINK_SCHEMA = pa.schema([
    ("connection", pa.int32()), ("request_line", pa.int64()), ("topic", pa.string()), ("id", pa.string()),
    ("request_ns", pa.int64()), ("response_line", pa.int64()), ("response_ns", pa.int64()),
    ("response_code", pa.int64()), ("seq", pa.int64()), ("delayed_line", pa.int64()), ("delayed_code", pa.int64()),
    ("feedback_lines", pa.list_(pa.int64())),
])
SETTING_SCHEMA = pa.schema([
    ("connection", pa.int32()), ("time_ns", pa.int64()), ("line", pa.int64()), ("name", pa.string()),
    ("value", pa.string()),
])
TEXT_LIMIT = 4096  # characters of a line kept in the table (oversize lines are cut)


class _Table:
    __slots__ = ("batches", "rows", "schema")

    def __init__(self, schema: pa.Schema) -> None:
        self.schema = schema
        self.rows: list[tuple[Any, ...]] = []
        self.batches: list[pa.RecordBatch] = []

    def add(self, row: tuple[Any, ...]) -> None:
        self.rows.append(row)
        if len(self.rows) >= _BATCH:
            self.flush()

    def flush(self) -> None:
        if not self.rows:
            return
        cols = list(zip(*self.rows, strict=True))
        self.batches.append(pa.RecordBatch.from_arrays(
            [pa.array(c, type=f.type) for c, f in zip(cols, self.schema, strict=True)], schema=self.schema))
        self.rows = []

    def frame(self) -> pd.DataFrame:
        self.flush()
        table = pa.Table.from_batches(self.batches, schema=self.schema)
        return table.to_pandas(types_mapper=_types)


def _types(t: pa.DataType) -> Any:
    if t == pa.string():
        return pd.StringDtype("pyarrow")
    if t == pa.int64() or t == pa.int32():
        return pd.Int64Dtype()
    if t == pa.bool_():
        return pd.BooleanDtype()
    return None


class SessionBuilder:
    """The checker's observer: collects rows as the lifecycle sees lines, links and connections."""

    def __init__(self) -> None:
        self._lines = _Table(LINE_SCHEMA)
        self._links = _Table(LINK_SCHEMA)
        self._settings = _Table(SETTING_SCHEMA)
        self._conns: dict[int, dict[str, Any]] = {}

    def on_line(self, connection: int, direction: str, line: Line, time_ns: int, text: str, kind: str | None,
                topic: str | None, fmt: str | None, code: int | None, id: str | None, seq: int | None) -> None:
        self._lines.add((connection, direction, line.index, time_ns, line.terminator.label,
                         text if len(text) <= TEXT_LIMIT else text[:TEXT_LIMIT], kind, topic, fmt, code, id, seq,
                         line.complete, line.oversize))

    def on_link(self, request: PendingRequest, response_line: int | None, response_ns: int | None,
                response_code: int | None, seq: SeqState | None) -> None:
        self._links.add((request.connection, request.line, request.topic, request.id, request.time_ns,
                         response_line, response_ns, response_code, seq.seq if seq else None,
                         seq.delayed_line if seq else None, seq.delayed_code if seq else None,
                         list(seq.feedback) if seq and seq.feedback else None))

    def on_connection(self, event: ConnectionEvent) -> None:
        c = self._conns.setdefault(event.connection, {
            "connection": event.connection, "client": event.client, "client_ip": event.client.rsplit(":", 1)[0],
            "upstream": event.upstream, "opened_ns": None, "closed_ns": None, "closed_by": None, "reason": None,
            "errors": None, "state": None,
        })
        k = event.kind
        if k is ConnectionEventKind.OPEN:
            c["opened_ns"] = event.time_ns
        elif k is ConnectionEventKind.CLOSE:
            c["closed_ns"] = event.time_ns
            c["closed_by"] = event.closed_by.value if event.closed_by else None
            c["reason"] = event.reason
        else:
            c["errors"] = "; ".join(x for x in (c["errors"], f"{k.value}: {event.reason}") if x)
        c["state"] = k.value

    def on_setting(self, connection: int, time_ns: int, line: int, name: str, value: str) -> None:
        self._settings.add((connection, time_ns, line, name, value))

    def build(self, files: Sequence[Path], report: ReadReport, metadata: list[dict[str, str]]) -> Session:
        conns = pd.DataFrame(list(self._conns.values()), columns=[
            "connection", "client", "client_ip", "upstream", "opened_ns", "closed_ns", "closed_by", "reason",
            "errors", "state"])
        links = self._links.frame()
        if len(links):
            links = links.sort_values(["connection", "request_line"], kind="stable", ignore_index=True)
        return Session(list(files), self._lines.frame(), conns, links, self._settings.frame(), report, metadata)


@dataclass
class Session:
    files: list[Path]
    lines: pd.DataFrame
    connections: pd.DataFrame
    links: pd.DataFrame
    settings: pd.DataFrame
    report: ReadReport = field(default_factory=ReadReport)
    metadata: list[dict[str, str]] = field(default_factory=list)
    _index: dict[tuple[int, str, int], int] | None = field(default=None, repr=False)

    @classmethod
    def load(cls, capture: str | Path | Sequence[Path], spec: ApiSpec | None = None) -> Session:
        """Read a capture (a file, a directory, a glob, or a list of files) into tables."""
        from analyzer.protocol.lifecycle import Lifecycle
        from analyzer.protocol.loader import load_spec

        paths = resolve_capture_paths(str(capture)) if isinstance(capture, (str, Path)) else list(capture)
        meta = read_metadata(paths)
        builder = SessionBuilder()
        report = ReadReport()
        lifecycle = Lifecycle(spec or load_spec(), observer=builder)
        for r in read_records(paths, report):
            lifecycle.feed(r)
        lifecycle.finish()
        return builder.build(paths, report, meta)

    def replies(self) -> pd.DataFrame:
        """Request -> reply pairs from `links`: connection, topic, id, kind (Response | DelayedResponse), code,
        seq, request_line, reply_line, request_time, reply_time (UTC timestamps), latency_ms (reply time minus
        request time), in reply order. Requests never answered have no row."""
        cols = ["connection", "topic", "id", "kind", "code", "seq", "request_line", "reply_line", "request_time",
                "reply_time", "latency_ms"]
        lk = self.links
        if not len(lk):
            return pd.DataFrame({c: [] for c in cols})
        base = lk[["connection", "topic", "id", "seq", "request_line", "request_ns"]]
        resp = lk[lk["response_line"].notna()]
        first = base.loc[resp.index].assign(kind="Response", code=resp["response_code"],
                                             reply_line=resp["response_line"], reply_ns=resp["response_ns"])
        done = lk[lk["delayed_line"].notna()]
        ctl = self.lines.loc[self.lines["direction"] == "controller", ["connection", "index", "time_ns"]]
        at = done[["connection", "delayed_line"]].merge(
            ctl, how="left", left_on=["connection", "delayed_line"], right_on=["connection", "index"])
        later = base.loc[done.index].assign(kind="DelayedResponse", code=done["delayed_code"],
                                            reply_line=done["delayed_line"], reply_ns=at["time_ns"].to_numpy())
        out = pd.concat([first, later], ignore_index=True)
        out = out[out["reply_ns"].notna()].sort_values(["reply_ns", "connection"], kind="stable", ignore_index=True)
        req_ns = out["request_ns"].astype("int64")
        rep_ns = out["reply_ns"].astype("int64")
        out["request_time"] = pd.to_datetime(req_ns, unit="ns", utc=True)
        out["reply_time"] = pd.to_datetime(rep_ns, unit="ns", utc=True)
        out["latency_ms"] = (rep_ns - req_ns) / 1e6
        out["kind"] = out["kind"].astype(pd.StringDtype("pyarrow"))
        return out[cols]

    @property
    def api_version(self) -> str | None:
        return self.metadata[0].get("api_version") if self.metadata else None

    def line_text(self, connection: int, direction: str, index: int) -> str | None:
        if self._index is None:
            lines = self.lines
            self._index = {
                (int(c), str(d), int(i)): n
                for n, (c, d, i) in enumerate(zip(lines["connection"], lines["direction"], lines["index"], strict=True))
            }
        n = self._index.get((connection, direction, index))
        return None if n is None else str(self.lines["text"].iat[n])

    def reply_of(self, connection: int, request_line: int) -> str | None:
        """The text of the immediate Response linked to a request, if any."""
        links = self.links
        if not len(links):
            return None
        hit = links[(links["connection"] == connection) & (links["request_line"] == request_line)]
        if not len(hit) or pd.isna(hit["response_line"].iat[0]):
            return None
        return self.line_text(connection, "controller", int(hit["response_line"].iat[0]))
