"""The rule checker: the reply lifecycle's events in, findings out, as soon as they are certain.

How this works: `Checker.feed(record)` hands the record to the one reply lifecycle
(analyzer.protocol.lifecycle.Lifecycle), which pairs requests with their replies and calls back here; this
dispatches each event to the rule units registered for its hook (analyzer.checks.registry) and returns the
findings the record made certain. `tick(now_ns)` reports timeouts (live); `finish(report)` reports what is still
outstanding at the end, and the capture's damage.

One rule of evidence lives here, not in the units: a formation violation that makes the controller refuse the
request, but rests on a fact rules/ only has as inferred, assumed or observed, waits for the controller's answer
(`request` defers it, `settle` reports it): refused -> as the rule says; accepted -> the unit hears
`accepted=True` and reports that this controller accepted it.

Rule units see the events of analyzer.protocol.events and call `ctx.emit()`; the `Context` (context.py) fills
in code and severity from the catalog and configuration.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from typing import Any

from mypy_extensions import mypyc_attr

from analyzer.capture.reader import ReadReport
from analyzer.checks.config import CheckConfig
from analyzer.checks.context import Context
from analyzer.checks.finding import Finding
from analyzer.checks.registry import RuleImpl, registry
from analyzer.protocol.events import ConnectionSeen, PendingRequest, RequestEvent, ViolationEvent
from analyzer.protocol.lifecycle import Lifecycle, Observer, Rules
from analyzer.protocol.records import ConnectionEventKind, Record
from analyzer.protocol.spec import ApiSpec, Confidence


@mypyc_attr(allow_interpreted_subclasses=True)  # the live-check tests subclass it
class Checker(Rules):
    """Feed capture records, get findings. One instance per session (offline) or per proxy run (live)."""

    def __init__(self, spec: ApiSpec, config: CheckConfig | None = None, observer: Observer | None = None,
                 cell: Any = None) -> None:
        super().__init__()
        self.spec = spec
        self.config = config or CheckConfig()
        impls = registry()
        enabled = [m for m in spec.catalog.rules if m.symbol in impls and self.config.enabled(m)]
        self.ctx = Context(spec, self.config, enabled)
        on = {m.symbol for m in enabled}
        self._hooks: dict[str, list[Callable[[Context, Any], None]]] = {}
        self._violation: dict[str, Callable[[Context, Any], None]] = {}
        impl: RuleImpl
        for impl in impls.values():
            if impl.symbol not in on:
                continue
            if impl.hook == "violation":
                self._violation[impl.symbol] = impl.fn
            else:
                # One function may implement several symbols (the RP3xx state machine): call it once per event.
                fns = self._hooks.setdefault(impl.hook, [])
                if impl.fn not in fns:
                    fns.append(impl.fn)
        self.ctx.cell = cell  # RP4xx runs when a cell is given (analyzer.checks.cellmodel)
        self.requests_wanted = "request" in self._hooks
        self.observer = observer
        self.lifecycle = Lifecycle(spec, self.config.thresholds, observer, self)
        self._clients: dict[int, str] = self.ctx.state.setdefault("clients", {})  # the open ones, for RP218

    # ------------------------------------------------------------------------------------------ public

    @property
    def slow_response_ns(self) -> int:
        return self.lifecycle.slow_response_ns

    @property
    def lines(self) -> int:
        return self.lifecycle.lines

    @property
    def requests(self) -> int:
        return self.lifecycle.requests

    @property
    def connections(self) -> set[int]:
        return self.lifecycle.connections

    @property
    def last_time_ns(self) -> int:
        return self.lifecycle.last_time_ns

    @property
    def unpaired(self) -> int:
        return self.lifecycle.unpaired

    def feed(self, record: Record) -> list[Finding]:
        self.lifecycle.feed(record)
        return self._take()

    def feed_all(self, records: Iterable[Record]) -> list[Finding]:
        out: list[Finding] = []
        for r in records:
            f = self.feed(r)
            if f:
                out.extend(f)
        return out

    def describe_capture(self, metadata: Mapping[str, str]) -> None:
        """What the capture's metadata says about where it was taken (RP218 reads `client_source`)."""
        self.ctx.state["metadata"] = dict(metadata)
        self.lifecycle.describe_capture(metadata)

    def tick(self, now_ns: int) -> list[Finding]:
        """Live use: report Responses and DelayedResponses overdue at `now_ns` (each once)."""
        self.lifecycle.tick(now_ns)
        return self._take()

    def finish(self, report: ReadReport | None = None) -> list[Finding]:
        """End of the capture (or of the proxy run): what is still outstanding, and capture damage."""
        self.lifecycle.finish()
        if report is not None:
            self.event("capture", report)
        return self._take()

    # ------------------------------------------------------------------------------------------ Rules

    def request(self, event: RequestEvent) -> tuple[ViolationEvent, ...]:
        deferred: tuple[ViolationEvent, ...] = ()
        checked = event.checked
        if checked.violations:
            held: list[ViolationEvent] = []
            vio = self._violation
            for v in checked.violations:
                fn = vio.get(v.rule)
                if fn is not None:
                    if v.rejects and v.confidence < Confidence.DOCUMENTED and not checked.dropped:
                        held.append(ViolationEvent(event, v))  # the controller's answer decides (settle)
                    else:
                        fn(self.ctx, ViolationEvent(event, v))
            if held:
                deferred = tuple(held)
        if self.requests_wanted:
            for fn in self._hooks["request"]:
                fn(self.ctx, event)
        return deferred

    def settle(self, request: PendingRequest, accepted: bool) -> None:
        """Report a request's deferred violations, now that the controller has answered (or never will):
        accepted -> each as a warning saying the controller accepted it; otherwise as the rule says."""
        for ve in request.deferred:
            fn = self._violation.get(ve.violation.rule)
            if fn is not None:
                fn(self.ctx, ViolationEvent(ve.request, ve.violation, accepted))

    def event(self, hook: str, event: object) -> None:
        if hook == "connection":
            assert isinstance(event, ConnectionSeen)
            self._connection(event)
            return
        for fn in self._hooks.get(hook, ()):
            fn(self.ctx, event)

    # ------------------------------------------------------------------------------------------ internals

    def _connection(self, seen: ConnectionSeen) -> None:
        ev = seen.event
        if ev.kind is ConnectionEventKind.OPEN:
            self._clients[ev.connection] = ev.client
        for fn in self._hooks.get("connection", ()):
            fn(self.ctx, seen)
        if ev.kind is ConnectionEventKind.CLOSE:
            self._clients.pop(ev.connection, None)
            if not self._clients:  # no connection open: a default set for the proxy's one address lapses
                self.ctx.state["client_epoch"] = self.ctx.state.get("client_epoch", 0) + 1

    def _take(self) -> list[Finding]:
        out = self.ctx.out
        if out:
            self.ctx.out = []
        return out
