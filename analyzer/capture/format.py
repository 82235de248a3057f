"""The capture format: MCAP profile, channel topics, JSON schemas and metadata keys, in one place.

Every change to what is written here bumps FORMAT_VERSION, gets a section in docs/capture-format.md and a golden
file captures/formats/v<N>.mcap that tests/test_capture_formats.py keeps loading.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

FORMAT_VERSION = "2"  # 2: MCAP attachments (the cell model, `record --cell`)
PROFILE = "rapidplan-analyzer"
METADATA_NAME = "rapidplan-analyzer"
MESSAGE_ENCODING = "json"
SCHEMA_ENCODING = "jsonschema"

TOPIC_LINES = "/rapidplan/lines"
TOPIC_CONNECTIONS = "/rapidplan/connections"
TOPIC_GAPS = "/rapidplan/gaps"
TOPIC_LOG = "/foxglove/log"

SCHEMA_LINE = "rapidplan.Line"
SCHEMA_CONNECTION = "rapidplan.ConnectionEvent"
SCHEMA_GAP = "rapidplan.Gap"
SCHEMA_LOG = "foxglove.Log"

# Attachments (format 2): the cell model's files under this prefix; the cell.yaml itself has MEDIA_CELL.
class CaptureError(Exception):
    """A capture cannot be written or read; the message is one line naming the file."""


# Passive captures (pcap, pcapng) are imported, not read: `check x.pcap` imports it on the fly.
PCAP_SUFFIXES = (".pcap", ".pcapng", ".cap", ".dmp")


def is_pcap_path(path: str | Path) -> bool:
    return Path(path).suffix.lower() in PCAP_SUFFIXES


CELL_PREFIX = "cell/"
MEDIA_CELL = "application/x-rapidplan-cell+yaml"

# Metadata keys (all values are strings, as MCAP requires). `site` and `cell_id` are optional (absent in older
# captures and when not given): readers treat a missing key as unknown, so adding them kept format version 1.
META_KEYS = ("tool_version", "api_version", "format_version", "listen", "upstream", "start_time", "part", "site",
             "cell_id")
META_SITE = "site"
META_CELL_ID = "cell_id"
# What a site or cell id may be: it names a directory of the fleet's Parquet dataset (Windows too) and a URL part.
LABEL_PATTERN = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,63}")


def check_label(value: str, what: str) -> str:
    """`value` if it is a valid site or cell id, else ValueError with one line naming `what`."""
    if not LABEL_PATTERN.fullmatch(value):
        raise ValueError(f"{what} {value!r}: expected 1-64 letters, digits, '.', '_' or '-', starting with a letter "
                         "or digit")
    return value

_INT = {"type": "integer"}
_STR = {"type": "string"}
_DIRECTION = {"type": "string", "enum": ["client", "controller"]}

LINE_SCHEMA: dict[str, Any] = {
    "title": SCHEMA_LINE,
    "description": "One line (or one piece of a line longer than 64 KiB) of one direction of one connection. "
    "text is the raw bytes decoded as latin-1: text.encode('latin-1') gives the exact bytes back.",
    "type": "object",
    "properties": {
        "connection": _INT,
        "direction": _DIRECTION,
        "index": {"type": "integer", "description": "1-based line index within connection and direction"},
        "text": {"type": "string", "description": "line bytes without terminator, decoded as latin-1"},
        "terminator": {"type": "string", "enum": ["crlf", "lf", "cr", "none"]},
        "oversize": {"type": "boolean"},
        "complete": {"type": "boolean", "description": "false: a piece; more pieces of this line follow"},
        "offset": {"type": "integer", "description": "byte offset of this piece within its line"},
    },
    "required": ["connection", "direction", "index", "text", "terminator", "oversize", "complete", "offset"],
}

CONNECTION_SCHEMA: dict[str, Any] = {
    "title": SCHEMA_CONNECTION,
    "type": "object",
    "properties": {
        "connection": _INT,
        "kind": {"type": "string", "enum": ["open", "close", "error", "refused", "rejected"]},
        "client": _STR,
        "upstream": _STR,
        "closed_by": {"type": ["string", "null"], "enum": ["client", "controller", "proxy", None]},
        "reason": {"type": ["string", "null"]},
    },
    "required": ["connection", "kind", "client", "upstream", "closed_by", "reason"],
}

GAP_SCHEMA: dict[str, Any] = {
    "title": SCHEMA_GAP,
    "type": "object",
    "properties": {
        "connection": _INT,
        "direction": {"type": ["string", "null"], "enum": ["client", "controller", None]},
        "lines_lost": _INT,
        "bytes_lost": _INT,
        "reason": _STR,
    },
    "required": ["connection", "direction", "lines_lost", "bytes_lost", "reason"],
}

# foxglove.Log as published by Foxglove (https://docs.foxglove.dev/docs/visualization/message-schemas/log).
LOG_SCHEMA: dict[str, Any] = {
    "title": SCHEMA_LOG,
    "description": "A log message",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "title": "time",
            "properties": {"sec": {"type": "integer", "minimum": 0}, "nsec": {"type": "integer", "minimum": 0}},
        },
        "level": {"title": "foxglove.LogLevel", "type": "integer", "oneOf": [
            {"title": "UNKNOWN", "const": 0}, {"title": "DEBUG", "const": 1}, {"title": "INFO", "const": 2},
            {"title": "WARNING", "const": 3}, {"title": "ERROR", "const": 4}, {"title": "FATAL", "const": 5}]},
        "message": _STR,
        "name": _STR,
        "file": _STR,
        "line": {"type": "integer", "minimum": 0},
    },
}

LOG_INFO = 2
LOG_WARNING = 3
LOG_ERROR = 4

# (topic, schema name, schema) in the order the writer registers them.
CHANNELS: tuple[tuple[str, str, dict[str, Any]], ...] = (
    (TOPIC_LINES, SCHEMA_LINE, LINE_SCHEMA),
    (TOPIC_CONNECTIONS, SCHEMA_CONNECTION, CONNECTION_SCHEMA),
    (TOPIC_GAPS, SCHEMA_GAP, GAP_SCHEMA),
    (TOPIC_LOG, SCHEMA_LOG, LOG_SCHEMA),
)


def schema_bytes(schema: dict[str, Any]) -> bytes:
    return json.dumps(schema, separators=(",", ":"), sort_keys=True).encode()
