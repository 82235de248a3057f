"""Reply lines as the controller writes them, in YAML or CSV, laid out by the reply specs of rules/.

YAML: `{topic: T, type: K, id: I, data: {k: v, ...}}` with the keys of `replies[K].yaml_keys` in that order;
success has no `error`, an error is `error: {code: N, msg: NAME}` and no data. CSV: `T,code,f1,f2,...` with the
fields of `replies[K].csv_fields` (a `name*` field spreads a list, or a mapping as alternating key,value); the
topic carries the Feedback/Result suffix of the conventions; an error is `T,code` only, and a failed Feedback or
DelayedResponse keeps its seq (`MoveResult,2002,12`; YAML `data: {seq: 12}` beside the error). Lines end with CRLF.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

from analyzer.protocol.messages import ReplyFormat, ReplyKind
from analyzer.protocol.spec import ApiSpec

CRLF = b"\r\n"
_PLAIN = re.compile(r"^[A-Za-z0-9_.+-]+$")


def fmt_num(x: float) -> str:
    """Numbers as the simulator writes them: at most 4 decimals, no trailing zeros, never '-0'."""
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, int):
        return str(x)
    if not math.isfinite(x):
        return "0"
    r = round(float(x), 4)
    if r == 0:
        return "0"
    text = f"{r:.4f}".rstrip("0").rstrip(".")
    return text


def _scalar(v: Any) -> str:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return fmt_num(v)
    s = str(v)
    if _PLAIN.match(s):
        return s
    return "'" + s.replace("'", "''") + "'"


def yaml_value(v: Any) -> str:
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{_scalar(k)}: {yaml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(yaml_value(x) for x in v) + "]"
    return _scalar(v)


def _csv_scalar(v: Any) -> str:
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return fmt_num(v)
    return str(v).replace(",", "_").replace("\r", " ").replace("\n", " ")


def _csv_spread(v: Any) -> list[str]:
    if isinstance(v, Mapping):
        out: list[str] = []
        for k, x in v.items():
            out += [_csv_scalar(k), _csv_scalar(x)]
        return out
    if isinstance(v, (list, tuple)):
        return [_csv_scalar(x) for x in v]
    return [_csv_scalar(v)]


def csv_topic(spec: ApiSpec, topic: str, kind: ReplyKind) -> str:
    if kind is ReplyKind.FEEDBACK:
        fact = spec.convention("csv_feedback_suffix")
        return topic + (str(fact.value) if fact else "Feedback")
    if kind is ReplyKind.DELAYED:
        fact = spec.convention("csv_delayed_suffix")
        return topic + (str(fact.value) if fact else "Result")
    return topic


def encode_reply(
    spec: ApiSpec,
    topic: str,
    kind: ReplyKind,
    fmt: ReplyFormat,
    *,
    id: Any = None,
    code: int = 0,
    data: Mapping[str, Any] | None = None,
) -> bytes:
    """One reply line (with CRLF). `topic` is the canonical command name (or the echoed unknown topic)."""
    data = data or {}
    cmd = spec.command(topic)
    rs = cmd.replies.get(kind) if cmd is not None else None
    # A failed Feedback or DelayedResponse still carries its seq (section 3.3: both the immediate and the delayed
    # responses have it), as the only field (CSV) or the only data (YAML).
    error_seq = data.get("seq") if code != 0 and kind is not ReplyKind.RESPONSE else None
    if fmt is ReplyFormat.CSV:
        parts = [csv_topic(spec, topic, kind), str(code)]
        if error_seq is not None:
            parts.append(_csv_scalar(error_seq))
        if code == 0 and rs is not None:
            for name in rs.csv_fields:
                if name.endswith("*"):
                    parts += _csv_spread(data.get(name[:-1], []))
                    break
                parts.append(_csv_scalar(data.get(name, "")))
        return ",".join(parts).encode("ascii", "replace") + CRLF
    items = [f"topic: {_scalar(topic)}", f"type: {kind.value}"]
    if id is not None:
        items.append(f"id: {_scalar(id)}")
    if code != 0:
        items.append(f"error: {{code: {code}, msg: {spec.error_name(code) or 'ERROR'}}}")
        if error_seq is not None:
            items.append(f"data: {{seq: {_scalar(error_seq)}}}")
    else:
        keys: Sequence[str] = rs.yaml_keys if rs is not None else tuple(data)
        shown = {k: data[k] for k in keys if k in data}
        if shown:
            items.append(f"data: {yaml_value(shown)}")
    return ("{" + ", ".join(items) + "}").encode("ascii", "replace") + CRLF
