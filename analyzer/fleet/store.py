"""The batch's output directory: the findings dataset, the captures table, and what the next batch reuses.

How this works: `DIR/captures.parquet` has one row per capture ever checked into DIR (by name); its `key` (content
hash + tool, rules and overlay versions + cell fingerprint) says what the row's results are valid for, so the
next batch checks a capture again only when the key changed. `DIR/findings/` is a hive-partitioned Parquet
dataset (`site=.../day=.../<capture id>-<n>.parquet`): each capture's findings are files of their own, named by
a hash of the capture's name, so replacing one capture's findings deletes and writes only its files. The
captures table is written last, through a temporary file and a rename: a batch stopped half-way leaves the
previous table, and its findings files are rewritten by the next run.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.dataset as ds
import pyarrow.parquet as pq

UNKNOWN = "unknown"  # partition value for a capture without site metadata, or a finding without a time
PASS, FAIL, UNREADABLE = "pass", "fail", "unreadable"

FINDING_FIELDS: tuple[tuple[str, pa.DataType], ...] = (
    ("capture", pa.string()),
    ("site", pa.string()),
    ("day", pa.string()),
    ("cell_id", pa.string()),
    ("controller", pa.string()),
    ("tool_version", pa.string()),
    ("rules_version", pa.string()),
    ("overlay", pa.string()),
    ("content_hash", pa.string()),
    # the `check --format json` finding (one entry = one group of identical findings)
    ("rule", pa.string()),
    ("code", pa.string()),
    ("severity", pa.string()),
    ("connection", pa.int64()),
    ("line", pa.int64()),
    ("direction", pa.string()),
    ("time_ns", pa.int64()),
    ("topic", pa.string()),
    ("id", pa.string()),
    ("message", pa.string()),
    ("evidence", pa.string()),
    ("confidence", pa.string()),
    ("responsibility", pa.string()),  # who must fix it (catalog responsibilities): client, controller, ...
    ("count", pa.int64()),
    ("last_connection", pa.int64()),
    ("last_line", pa.int64()),
    ("last_time_ns", pa.int64()),
    ("time", pa.timestamp("ns", tz="UTC")),
)
FINDINGS_SCHEMA = pa.schema(list(FINDING_FIELDS))
_FILE_SCHEMA = pa.schema([f for f in FINDINGS_SCHEMA if f.name not in ("site", "day")])  # those are the path
PARTITIONING = ds.partitioning(pa.schema([("site", pa.string()), ("day", pa.string())]), flavor="hive")

CAPTURE_FIELDS: tuple[tuple[str, pa.DataType], ...] = (
    ("capture", pa.string()),
    ("site", pa.string()),
    ("cell_id", pa.string()),
    ("controller", pa.string()),
    ("verdict", pa.string()),
    ("previous_verdict", pa.string()),  # in the batch before the one that wrote this table (null: new)
    ("errors", pa.int64()),  # occurrences by severity, as `check`'s summary counts them
    ("warnings", pa.int64()),
    ("infos", pa.int64()),
    ("findings", pa.int64()),  # distinct findings (rows in findings/)
    ("lines", pa.int64()),
    ("requests", pa.int64()),
    ("connections", pa.int64()),
    ("duration_s", pa.float64()),
    ("first_time", pa.timestamp("ns", tz="UTC")),
    ("last_time", pa.timestamp("ns", tz="UTC")),
    ("spec_diff_disagree", pa.int64()),
    ("spec_diff_agree", pa.int64()),
    ("spec_diff_unobserved", pa.int64()),
    ("read_error", pa.string()),  # the capture could not be read at all (verdict unreadable)
    ("read_problems", pa.list_(pa.string())),  # damaged files recovered (each also an RP503 finding)
    ("files", pa.list_(pa.string())),
    ("file_stat", pa.string()),
    ("content_hash", pa.string()),
    ("key", pa.string()),
    ("cell", pa.string()),
    ("tool_version", pa.string()),
    ("rules_version", pa.string()),
    ("overlay", pa.string()),
    ("session_start", pa.string()),
    ("checked_at", pa.timestamp("ms", tz="UTC")),
    ("checked_by_batch", pa.string()),
    ("seen_in_batch", pa.string()),
    ("check_seconds", pa.float64()),
    ("worker", pa.string()),
    ("report_command", pa.string()),
)
CAPTURES_SCHEMA = pa.schema(list(CAPTURE_FIELDS))


def capture_id(name: str) -> str:
    return hashlib.sha256(name.encode()).hexdigest()[:16]


def day_of(ns: int | None) -> str | None:
    if ns is None:
        return None
    return datetime.fromtimestamp(ns / 1e9, UTC).strftime("%Y-%m-%d")


def finding_rows(doc: Mapping[str, Any], base: Mapping[str, Any], fallback_day: str) -> list[dict[str, Any]]:
    """The rows of one capture's `check --format json` document; `base` holds the capture's own columns."""
    rows = []
    for f in doc["findings"]:
        last = f.get("last") or {}
        t = f.get("time_ns")
        rows.append({
            **base,
            "day": day_of(t) or fallback_day,
            **{k: f.get(k) for k in ("rule", "code", "severity", "connection", "line", "direction", "time_ns",
                                     "topic", "id", "message", "evidence", "confidence", "responsibility")},
            "count": f.get("count", 1),
            "last_connection": last.get("connection"),
            "last_line": last.get("line"),
            "last_time_ns": last.get("time_ns"),
            "time": t,
        })
    return rows


_INT_COLUMNS = frozenset({"connection", "line", "time_ns", "count", "last_connection", "last_line", "last_time_ns"})


def finding_json(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row back as the finding of `check --format json` (what the tests compare). Read nullable integer
    columns without floats (pandas: dtype_backend="numpy_nullable"): a float64 cannot hold a time in ns."""
    import pandas as pd

    def opt(k: str) -> Any:
        v = row[k]
        if v is None or pd.isna(v):
            return None
        if k in _INT_COLUMNS:
            return int(v)
        return str(v)

    out = {k: opt(k) for k in ("rule", "code", "severity", "connection", "line", "direction", "time_ns",
                               "topic", "id", "message", "evidence", "confidence", "responsibility")}
    out["count"] = opt("count")
    out["first"] = {"connection": out["connection"], "line": out["line"], "time_ns": out["time_ns"]}
    out["last"] = {"connection": opt("last_connection"), "line": opt("last_line"), "time_ns": opt("last_time_ns")}
    return out


class Store:
    """DIR of one fleet: read what the previous batch left, write this batch's results."""

    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.findings = self.out / "findings"
        self.captures_path = self.out / "captures.parquet"
        self.page_path = self.out / "fleet.html"

    def prepare(self) -> None:
        self.findings.mkdir(parents=True, exist_ok=True)

    def load(self) -> dict[str, dict[str, Any]]:
        """The previous captures table by capture name (empty for a new DIR)."""
        if not self.captures_path.is_file():
            return {}
        table = pq.read_table(self.captures_path)
        return {r["capture"]: r for r in table.to_pylist()}

    def files_of(self, name: str) -> list[Path]:
        cid = capture_id(name)
        return sorted(self.findings.glob(f"*/*/{cid}-*.parquet"))

    def remove_findings(self, name: str) -> None:
        for f in self.files_of(name):
            f.unlink(missing_ok=True)
            for d in (f.parent, f.parent.parent):  # empty partition directories go too
                try:
                    d.rmdir()
                except OSError:
                    break

    def write_findings(self, name: str, rows: Sequence[Mapping[str, Any]]) -> None:
        """Replace the findings of capture `name` with `rows` (FINDINGS_SCHEMA columns)."""
        self.remove_findings(name)
        if not rows:
            return
        table = pa.Table.from_pylist(list(rows), schema=FINDINGS_SCHEMA)
        ds.write_dataset(table, self.findings, format="parquet", partitioning=PARTITIONING,
                         basename_template=f"{capture_id(name)}-{{i}}.parquet",
                         existing_data_behavior="overwrite_or_ignore")

    def read_findings_of(self, name: str) -> list[dict[str, Any]]:
        """The rows of one capture as written (with site and day from the paths)."""
        rows: list[dict[str, Any]] = []
        for f in self.files_of(name):
            part = dict(p.split("=", 1) for p in (f.parent.parent.name, f.parent.name))
            for r in pq.read_table(f, schema=_FILE_SCHEMA).to_pylist():
                r["site"] = _unquote(part.get("site", UNKNOWN))
                r["day"] = _unquote(part.get("day", UNKNOWN))
                rows.append(r)
        return rows

    def write_captures(self, rows: Iterable[Mapping[str, Any]]) -> None:
        table = pa.Table.from_pylist(sorted(rows, key=lambda r: str(r["capture"])), schema=CAPTURES_SCHEMA)
        tmp = self.captures_path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, self.captures_path)

    def read_all_findings(self) -> Any:
        """The whole findings dataset as a pandas DataFrame (for the fleet page)."""
        import pandas as pd

        files = sorted(self.findings.glob("*/*/*.parquet"))
        if not files:
            return pd.DataFrame({f.name: pd.Series(dtype=object) for f in FINDINGS_SCHEMA})
        dataset = ds.dataset(self.findings, format="parquet", partitioning=PARTITIONING, schema=FINDINGS_SCHEMA)
        return dataset.to_table().to_pandas()


def _unquote(v: str) -> str:
    from urllib.parse import unquote

    return unquote(v)

