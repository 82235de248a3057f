"""Diffing two conversations request by request (sans-IO): what the controller answered differently.

How this works: connections are matched (a replay capture names the original connection of each of its
connections in its metadata, `replay_connections`; otherwise by order of their numbers), then requests by their
order within the connection. For each pair the immediate Response and the DelayedResponse are compared field by
field: present or not, parsable, format (YAML/CSV), code, error message, echoed id, seq announced or not (seq
*values* differ between runs by nature and never count), data keys, data values (numbers within a tolerance, per
key if configured: `joints`, `pose`, ...), CSV field counts; then the Feedback count and the reply latencies
(a difference only beyond `latency_factor` *and* `latency_floor_ms`, so sub-millisecond jitter is not one).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from enum import Enum
from typing import Any

from analyzer.protocol.inline_yaml import Value
from analyzer.protocol.messages import MOVE_TOPICS, ParseError, Reply
from analyzer.protocol.parse import decode, parse_request
from analyzer.protocol.spec import ApiSpec
from analyzer.replay.conversation import Conversation, RequestLine

_NS = 1_000_000_000
_NO_VALUE_KEYS = frozenset({"seq"})  # seq values naturally differ between runs


class DiffKind(Enum):
    CONNECTION = "connection"  # a connection only one side has
    REQUEST = "request"  # a request only one side sent (not sent: its connection had closed)
    REQUEST_BYTES = "request-bytes"  # the two sides sent different bytes (not two runs of one conversation)
    RESPONSE = "response"  # a Response / DelayedResponse only one side got
    PARSE = "parse"  # the reply is unparsable on one side only
    FORMAT = "format"
    CODE = "code"
    ERROR = "error"  # same code, different error message
    ID = "id"
    SEQ = "seq"  # seq announced on one side only
    DATA_KEYS = "data-keys"
    DATA_VALUE = "data-value"
    CSV_FIELDS = "csv-fields"
    FEEDBACK = "feedback"
    LATENCY = "latency"


@dataclass(frozen=True, slots=True)
class DiffConfig:
    abs_tol: float = 1e-9  # numbers closer than this are equal (unless the key has its own tolerance)
    rel_tol: float = 1e-9
    key_tol: Mapping[str, float] = field(default_factory=lambda: {"joints": 1e-4, "pose": 1e-3})
    latency_factor: float = 3.0
    latency_floor_ms: float = 50.0
    feedback_tol: int = 0  # Feedback count difference allowed

    def tolerance(self, key: str) -> float:
        top = key.split(".", 1)[0].split("[", 1)[0]
        return self.key_tol.get(key, self.key_tol.get(top, self.abs_tol))


@dataclass(frozen=True, slots=True)
class Difference:
    kind: DiffKind
    connection: int  # old connection number (new one when only the new side has it)
    new_connection: int | None
    line: int  # old line index (new one when only the new side has it)
    topic: str | None
    id: str | None
    reply: str | None  # "response" | "delayed" | None
    key: str | None
    old: str | None
    new: str | None
    message: str

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["kind"] = self.kind.value
        return d


@dataclass(frozen=True, slots=True)
class TopicSummary:
    requests: int
    differing: int  # requests with at least one difference
    kinds: Mapping[str, int]


@dataclass(frozen=True, slots=True)
class DiffResult:
    old: str
    new: str
    connections: tuple[tuple[int | None, int | None], ...]  # (old, new) pairs
    requests: int  # request pairs compared
    differences: tuple[Difference, ...]
    by_topic: Mapping[str, TopicSummary]
    config: DiffConfig
    notes: tuple[str, ...] = ()  # e.g. an incomplete capture

    @property
    def differs(self) -> bool:
        return bool(self.differences)

    def by_kind(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for d in self.differences:
            out[d.kind.value] = out.get(d.kind.value, 0) + 1
        return out

    def to_json(self) -> dict[str, Any]:
        """The data of the diff section of the HTML report, and `diff --format json`."""
        return {
            "old": self.old,
            "new": self.new,
            "summary": {
                "connections": len(self.connections),
                "requests": self.requests,
                "differences": len(self.differences),
                "differing_requests": sum(t.differing for t in self.by_topic.values()),
                "by_kind": self.by_kind(),
            },
            "by_topic": {k: {"requests": t.requests, "differing": t.differing, "kinds": dict(t.kinds)}
                         for k, t in self.by_topic.items()},
            "connections": [{"old": o, "new": n} for o, n in self.connections],
            "config": {"abs_tol": self.config.abs_tol, "rel_tol": self.config.rel_tol,
                       "key_tol": dict(self.config.key_tol), "latency_factor": self.config.latency_factor,
                       "latency_floor_ms": self.config.latency_floor_ms, "feedback_tol": self.config.feedback_tol},
            "notes": list(self.notes),
            "differences": [d.to_json() for d in self.differences],
        }


def config_from_options(
    tolerances: Sequence[str] = (),
    latency_factor: float | None = None,
    latency_floor_ms: float | None = None,
    feedback_tol: int | None = None,
) -> DiffConfig:
    """`--tolerance 0.01` (every number) and `--tolerance pose=0.05` (one data key) -> DiffConfig.
    Raises ValueError with a one-line message."""
    base = DiffConfig()
    abs_tol = base.abs_tol
    keys = dict(base.key_tol)
    for t in tolerances:
        key, sep, value = t.rpartition("=")
        try:
            number = float(value)
        except ValueError:
            raise ValueError(f"--tolerance: expected NUMBER or KEY=NUMBER, got {t!r}") from None
        if not math.isfinite(number) or number < 0:
            raise ValueError(f"--tolerance: must be a non-negative number, got {t!r}")
        if sep:
            keys[key.strip()] = number
        else:
            abs_tol = number
    if latency_factor is not None and latency_factor < 1:
        raise ValueError("--latency-factor must be at least 1")
    return DiffConfig(
        abs_tol, base.rel_tol, keys,
        base.latency_factor if latency_factor is None else latency_factor,
        base.latency_floor_ms if latency_floor_ms is None else latency_floor_ms,
        base.feedback_tol if feedback_tol is None else feedback_tol,
    )


def match_connections(old: Conversation, new: Conversation, replay_map: Sequence[int] | None = None) -> list[
    tuple[int | None, int | None]
]:
    """(old, new) connection pairs: by the replay's map (new k is original replay_map[k-1]), else by order."""
    olds = sorted(n for n, c in old.connections.items() if c.requests or c.open_ns is not None)
    news = sorted(n for n, c in new.connections.items() if c.requests or c.open_ns is not None)
    pairs: list[tuple[int | None, int | None]] = []
    if replay_map:
        mapped = {k + 1: o for k, o in enumerate(replay_map)}
        used_old: set[int] = set()
        for n in news:
            o = mapped.get(n)
            if o is not None and o in old.connections:
                pairs.append((o, n))
                used_old.add(o)
            else:
                pairs.append((None, n))
        selected = set(replay_map)
        pairs.extend((o, None) for o in olds if o not in used_old and o in selected)
        return sorted(pairs, key=lambda p: (p[0] if p[0] is not None else 1 << 30, p[1] or 0))
    for i in range(max(len(olds), len(news))):
        pairs.append((olds[i] if i < len(olds) else None, news[i] if i < len(news) else None))
    return pairs


def parse_replay_map(metadata: Mapping[str, str]) -> list[int] | None:
    text = metadata.get("replay_connections")
    if not text:
        return None
    try:
        return [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        return None


class _Differ:
    def __init__(self, spec: ApiSpec | None, config: DiffConfig) -> None:
        self.spec = spec
        self.config = config
        self.out: list[Difference] = []
        self._old: RequestLine | None = None
        self._new: RequestLine | None = None
        self._oc = 0
        self._nc: int | None = None
        self.moving: set[tuple[int, int]] = set()  # timing-dependent position queries of the old run
        self.skipped = 0
        self.skipped_requests: set[tuple[int, int]] = set()

    def add(self, kind: DiffKind, message: str, reply: str | None = None, key: str | None = None,
            old: object = None, new: object = None) -> None:
        base = self._old or self._new
        assert base is not None
        self.out.append(Difference(
            kind, self._oc, self._nc, base.index, base.topic, base.id, reply, key,
            None if old is None else str(old), None if new is None else str(new), message,
        ))

    def _code_text(self, code: int) -> str:
        name = self.spec.error_name(code) if self.spec is not None and code else None
        return f"{code} ({name})" if name else str(code)

    def request(self, oc: int, nc: int, old: RequestLine, new: RequestLine) -> None:
        self._oc, self._nc, self._old, self._new = oc, nc, old, new
        if old.wire != new.wire:
            self.add(DiffKind.REQUEST_BYTES, "the requests sent differ", None, None,
                     old.wire[:80].decode("latin-1"), new.wire[:80].decode("latin-1"))
        self.reply("response", old.response, new.response)
        self.latency("response", old.time_ns, old.response_ns, new.time_ns, new.response_ns)
        if isinstance(old.response, Reply) and isinstance(new.response, Reply) and \
                (old.response.seq is None) != (new.response.seq is None):
            self.add(DiffKind.SEQ, "seq announced" + (" only in the new run" if old.response.seq is None
                                                       else " only in the old run"), "response", "seq",
                     "announced" if old.response.seq is not None else "none",
                     "announced" if new.response.seq is not None else "none")
        if old.announced or new.announced or old.delayed or new.delayed:
            self.reply("delayed", old.delayed, new.delayed)
            self.latency("delayed", old.time_ns, old.delayed_ns, new.time_ns, new.delayed_ns)
        nf, of = len(new.feedback_ns), len(old.feedback_ns)
        if abs(nf - of) > self.config.feedback_tol:
            self.add(DiffKind.FEEDBACK, f"Feedback count {of} -> {nf}", "feedback", None, of, nf)

    def reply(self, which: str, old: Reply | ParseError | None, new: Reply | ParseError | None) -> None:
        label = "Response" if which == "response" else "DelayedResponse"
        if old is None and new is None:
            return
        if old is None or new is None:
            self.add(DiffKind.RESPONSE, f"{label} {'missing' if new is None else 'only in the new run'}", which,
                     None, "present" if old is not None else "missing", "present" if new is not None else "missing")
            return
        if isinstance(old, ParseError) or isinstance(new, ParseError):
            if isinstance(old, ParseError) and isinstance(new, ParseError):
                return
            self.add(DiffKind.PARSE, f"{label} unparsable in the {'new' if isinstance(new, ParseError) else 'old'}"
                     " run", which, None, getattr(old, "reason", "ok"), getattr(new, "reason", "ok"))
            return
        if old.format is not new.format:
            self.add(DiffKind.FORMAT, f"{label} format {old.format.value} -> {new.format.value}", which, None,
                     old.format.value, new.format.value)
        if old.code != new.code:
            self.add(DiffKind.CODE, f"{label} code {self._code_text(old.code)} -> {self._code_text(new.code)}",
                     which, None, self._code_text(old.code), self._code_text(new.code))
        elif old.error_msg != new.error_msg:
            self.add(DiffKind.ERROR, f"{label} error {old.error_msg!r} -> {new.error_msg!r}", which, None,
                     old.error_msg, new.error_msg)
        if old.id != new.id:
            self.add(DiffKind.ID, f"{label} id {old.id!r} -> {new.id!r}", which, "id", old.id, new.id)
        if old.format is new.format and old.format.value == "csv" and len(old.fields) != len(new.fields):
            self.add(DiffKind.CSV_FIELDS, f"{label} CSV fields {len(old.fields)} -> {len(new.fields)}", which,
                     None, len(old.fields), len(new.fields))
        ok = set(old.data) - _NO_VALUE_KEYS
        nk = set(new.data) - _NO_VALUE_KEYS
        if ok != nk:
            gone, added = sorted(ok - nk), sorted(nk - ok)
            parts = ([f"missing {', '.join(gone)}"] if gone else []) + ([f"new {', '.join(added)}"] if added else [])
            self.add(DiffKind.DATA_KEYS, f"{label} data keys: {'; '.join(parts)}", which, None,
                     ",".join(sorted(ok)), ",".join(sorted(nk)))
        for key in sorted(ok & nk):
            self.value(which, label, key, old.data[key], new.data[key])

    def value(self, which: str, label: str, key: str, a: Value, b: Value) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            if set(a) != set(b):
                self.add(DiffKind.DATA_KEYS, f"{label} {key} keys differ", which, key, ",".join(sorted(a)),
                         ",".join(sorted(b)))
            for k in sorted(set(a) & set(b)):
                self.value(which, label, f"{key}.{k}", a[k], b[k])
            return
        if isinstance(a, list) and isinstance(b, list):
            if len(a) != len(b):
                self.add(DiffKind.DATA_VALUE, f"{label} {key}: {len(a)} -> {len(b)} items", which, key,
                         len(a), len(b))
                return
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                self.value(which, label, f"{key}[{i}]", x, y)
            return
        if isinstance(a, str) and isinstance(b, str):
            fa, fb = _number(a), _number(b)
            if fa is not None and fb is not None:
                top = key.split("[", 1)[0].split(".", 1)[0]
                if top in _POSITION_KEYS and self._old is not None and (self._oc, self._old.index) in self.moving:
                    self.skipped += 1
                    self.skipped_requests.add((self._oc, self._old.index))
                    return
                tol = self.config.tolerance(key) + self.config.rel_tol * max(abs(fa), abs(fb))
                delta = abs(fa - fb)
                if key in _POSE_ANGLES:  # r, p, y: -180 and 180 are the same orientation
                    delta = abs((fa - fb + 180.0) % 360.0 - 180.0)
                if not delta <= tol:
                    self.add(DiffKind.DATA_VALUE, f"{label} {key}: {a} -> {b} (|Δ| {delta:.6g} > {tol:.3g})",
                             which, key, a, b)
                return
            if a != b:
                self.add(DiffKind.DATA_VALUE, f"{label} {key}: {a!r} -> {b!r}", which, key, a, b)
            return
        if a != b:
            self.add(DiffKind.DATA_VALUE, f"{label} {key}: {a!r} -> {b!r}", which, key, a, b)

    def latency(self, which: str, ot: int, oreply: int | None, nt: int, nreply: int | None) -> None:
        if oreply is None or nreply is None:
            return
        a, b = max(0, oreply - ot) / 1e6, max(0, nreply - nt) / 1e6  # ms
        cfg = self.config
        if abs(b - a) > cfg.latency_floor_ms and (b > a * cfg.latency_factor or a > b * cfg.latency_factor):
            label = "Response" if which == "response" else "DelayedResponse"
            self.add(DiffKind.LATENCY, f"{label} latency {a:.1f} ms -> {b:.1f} ms", which, None,
                     f"{a:.1f}", f"{b:.1f}")


def _number(s: str) -> float | None:
    t = s.strip()
    if not t or t[0] not in "+-.0123456789" or t.lower() in ("inf", "nan"):
        return None
    try:
        f = float(t)
    except ValueError:
        return None
    return f if math.isfinite(f) else None


# Position queries whose answer depends on timing: while a move of that robot runs (Response -> DelayedResponse),
# or after a CancelMove until its next successful move ends (where a cancel stops the robot depends on when it
# arrived). Their joint and pose values are not compared: a real controller would differ the same way.
_POSE_ANGLES = frozenset({"pose[3]", "pose[4]", "pose[5]"})
_POSITION_QUERIES = frozenset({"GetJointConfiguration", "GetJointAngles", "GetTCPPose"})
_POSITION_KEYS = frozenset({"joints", "pose"})


def _robot(req: RequestLine) -> str | None:
    parsed = parse_request(decode(req.wire.rstrip(b"\r\n")))
    if isinstance(parsed, ParseError):
        return None
    name = parsed.args.get("robot_name")
    return name if isinstance(name, str) else None


def timing_dependent(conv: Conversation) -> set[tuple[int, int]]:
    """(connection, line) of the position queries of `conv` that were answered while their robot moved."""
    spans: dict[str, list[tuple[int, int]]] = {}
    cancels: dict[str, list[int]] = {}
    queries: list[tuple[str, int, int, int]] = []  # robot, time, connection, line
    for number, log in conv.connections.items():
        for req in log.requests:
            if req.topic in MOVE_TOPICS or req.topic == "CancelMove" or req.topic in _POSITION_QUERIES:
                robot = _robot(req)
                if robot is None:
                    continue
                if req.topic in _POSITION_QUERIES:
                    queries.append((robot, req.time_ns, number, req.index))
                elif req.topic == "CancelMove":
                    cancels.setdefault(robot, []).append(req.time_ns)
                elif isinstance(req.response, Reply) and req.response.code == 0 and req.response_ns is not None:
                    ok = isinstance(req.delayed, Reply) and req.delayed.code == 0
                    end = req.delayed_ns if req.delayed_ns is not None else 2**63
                    spans.setdefault(robot, []).append((req.response_ns, end if ok else -end))
    out: set[tuple[int, int]] = set()
    for robot, t, number, line in queries:
        moving = any(start <= t < abs(end) for start, end in spans.get(robot, ()))
        robot_spans = spans.get(robot, ())
        stopped_by_cancel = any(
            c <= t
            and any(start <= c < abs(end) for start, end in robot_spans)  # it stopped a move that was running
            and not any(c <= start and 0 < end <= t for start, end in robot_spans)
            for c in cancels.get(robot, ())
        )
        if moving or stopped_by_cancel:
            out.add((number, line))
    return out


def diff_conversations(
    old: Conversation,
    new: Conversation,
    spec: ApiSpec | None = None,
    config: DiffConfig | None = None,
    replay_map: Sequence[int] | None = None,
    old_name: str = "old",
    new_name: str = "new",
    notes: Sequence[str] = (),
) -> DiffResult:
    """Every difference between two runs of a conversation; see the module docstring."""
    config = config or DiffConfig()
    d = _Differ(spec, config)
    d.moving = timing_dependent(old)
    pairs = match_connections(old, new, replay_map)
    topics: dict[str, list[int]] = {}  # topic -> [requests, differing]
    kinds: dict[str, dict[str, int]] = {}
    compared = 0
    for oc, nc in pairs:
        olog = old.connections.get(oc) if oc is not None else None
        nlog = new.connections.get(nc) if nc is not None else None
        oreqs = olog.requests if olog is not None else []
        nreqs = nlog.requests if nlog is not None else []
        if olog is None or nlog is None:
            number = oc if oc is not None else nc
            assert number is not None
            d.out.append(Difference(DiffKind.CONNECTION, number, nc, 0, None, None, None, None,
                                    "present" if olog else "missing", "present" if nlog else "missing",
                                    f"connection only in the {'old' if nlog is None else 'new'} capture"))
        for i in range(max(len(oreqs), len(nreqs))):
            o = oreqs[i] if i < len(oreqs) else None
            n = nreqs[i] if i < len(nreqs) else None
            before = len(d.out)
            base = o or n
            assert base is not None
            topic = base.topic or "(not a request)"
            if o is not None and n is not None:
                compared += 1
                d.request(oc or 0, nc or 0, o, n)
            elif olog is not None and nlog is not None:
                d._oc, d._nc, d._old, d._new = oc or 0, nc, o, n
                d.add(DiffKind.REQUEST, "not sent in the new run (its connection had closed)" if n is None
                      else "only in the new run", None, None, "sent" if o else "missing", "sent" if n else "missing")
            t = topics.setdefault(topic, [0, 0])
            t[0] += 1
            if len(d.out) > before:
                t[1] += 1
                k = kinds.setdefault(topic, {})
                for diff in d.out[before:]:
                    k[diff.kind.value] = k.get(diff.kind.value, 0) + 1
    by_topic = {name: TopicSummary(v[0], v[1], kinds.get(name, {})) for name, v in sorted(topics.items())}
    if d.skipped:
        notes = (*notes, f"{d.skipped} joint/pose value(s) of {len(d.skipped_requests)} position quer"
                 f"{'y' if len(d.skipped_requests) == 1 else 'ies'} not compared: read while the robot moved or "
                 "stopped from a CancelMove, so they depend on timing")
    return DiffResult(old_name, new_name, tuple(pairs), compared, tuple(d.out), by_topic, config, tuple(notes))


def format_text(result: DiffResult, limit: int = 200) -> str:
    """The diff as text: a headline, the per-topic summary, then one line per difference."""
    n = len(result.differences)
    rows = [f"diff {result.old} -> {result.new}: {result.requests} request(s) compared on "
            f"{len(result.connections)} connection(s), "
            + (f"{n} difference(s)" if n else "no differences")]
    rows.extend(f"  note: {x}" for x in result.notes)
    if n:
        rows.append("by topic:")
        for topic, t in result.by_topic.items():
            if t.differing:
                kinds = ", ".join(f"{k} {v}" for k, v in sorted(t.kinds.items()))
                rows.append(f"  {topic}: {t.differing} of {t.requests} request(s) differ ({kinds})")
        rows.append("differences:")
        for diff in result.differences[:limit]:
            where = f"#{diff.connection}" + (f"->#{diff.new_connection}" if diff.new_connection not in
                                             (None, diff.connection) else "")
            what = f" {diff.topic}" if diff.topic else ""
            rid = f" id {diff.id}" if diff.id is not None else ""
            rows.append(f"  {where} line {diff.line}{what}{rid}: {diff.message}")
        if n > limit:
            rows.append(f"  ... and {n - limit} more (use --format json for all)")
    return "\n".join(rows)
