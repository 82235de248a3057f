"""RP218: client identity through the proxy. The controller applies `set_ip_default` per client IP; through
`record` every client reaches it from the proxy's one address, so a default one client sets reaches the others
(a PLC reading millimetres as metres). The capture's connection events carry each client's own HOST:PORT
(the checker keeps the open ones in `ctx.state["clients"]`); its metadata says whether the controller saw
them (`client_source: per-client`, `record --per-client-source`) or the proxy's address (`shared`)."""

from __future__ import annotations

from typing import Any

from analyzer.checks.context import Context
from analyzer.checks.registry import rule
from analyzer.protocol.events import ReplyEvent
from analyzer.protocol.messages import ReplyKind

_SETTERS = ("SetResponseType", "SetUnits")


def _host(hostport: str) -> str:
    host = hostport.rsplit(":", 1)[0] if ":" in hostport else hostport
    return host.strip("[]")


def _shared(ctx: Context) -> bool:
    """Did the controller see one address for every client? Known from a `record` capture's metadata; a
    capture without metadata may have been taken anywhere, so it is treated as the proxy's (a warning)."""
    meta = ctx.state.get("metadata")
    if not meta:
        return True
    source = meta.get("client_source")
    if source is None:  # older record captures (listen/upstream, no client_source) went through the proxy
        return "listen" in meta and meta.get("listen") != "replay"
    return source == "shared"


@rule("ip-default-through-proxy", "reply")
def ip_default_through_proxy(ctx: Context, ev: ReplyEvent) -> None:
    if ev.reply.kind is not ReplyKind.RESPONSE or not _shared(ctx):
        return
    clients: dict[int, str] = ctx.state.get("clients", {})
    st: dict[str, Any] = ctx.state.setdefault("ip-default-through-proxy", {})
    active = st.get("active")
    if active is not None and active["epoch"] != ctx.state.get("client_epoch", 0):
        active = st["active"] = None  # every connection closed since: the controller dropped the default
    p = ev.request
    if (p is not None and ev.reply.code == 0 and not p.rejecting and p.command is not None
            and p.command.name in _SETTERS and p.args.get("set_ip_default") is True):
        setter = clients.get(ev.connection, f"connection {ev.connection}")
        what = f"{p.command.name} {', '.join(f'{k}: {v}' for k, v in p.args.items() if k != 'set_ip_default')}"
        active = st["active"] = {"epoch": ctx.state.get("client_epoch", 0), "setter": setter, "what": what,
                                 "told": {_host(setter)}, "line": p.line, "connection": ev.connection}
        others = sorted(c for cid, c in clients.items() if _host(c) != _host(setter))
        if others:
            active["told"].update(_host(c) for c in others)
            _emit(ctx, ev, active, others)
        return
    if active is None:
        return
    me = clients.get(ev.connection)
    if me is None or _host(me) in active["told"]:
        return
    active["told"].add(_host(me))
    _emit(ctx, ev, active, [me])


def _emit(ctx: Context, ev: ReplyEvent, active: dict[str, Any], others: list[str]) -> None:
    ctx.emit(
        "ip-default-through-proxy",
        f"{active['what']} with set_ip_default from {active['setter']} (connection {active['connection']} line "
        f"{active['line']}) went through the proxy, which every client shares: the controller makes it the "
        f"default for new connections of {', '.join(others)} too (use record --per-client-source, or drop "
        "set_ip_default)",
        connection=ev.connection, line=ev.line, direction="controller", time_ns=ev.time_ns, topic=ev.reply.topic,
        evidence=ev.text, key=active["setter"], related_line=active["line"], related_direction="client",
    )
