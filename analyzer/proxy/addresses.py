"""Addresses of a proxy run: HOST:PORT and --allow parsing, the default allow list, loop-back detection, and
whether this machine can connect upstream from each client's own address (--per-client-source)."""

from __future__ import annotations

import contextlib
import ipaddress
import socket
import sys
from collections.abc import Sequence
from typing import Any

Network = ipaddress.IPv4Network | ipaddress.IPv6Network


def parse_hostport(text: str) -> tuple[str, int]:
    """'HOST:PORT' or '[v6]:PORT' -> (host, port); ValueError with a clear message otherwise."""
    host, sep, port = text.rpartition(":")
    if not sep or not port.isdigit() or not (0 <= int(port) <= 65535):
        raise ValueError(f"expected HOST:PORT, got {text!r}")
    host = host.strip("[]") or "127.0.0.1"
    return host, int(port)


def parse_allow(cidrs: Sequence[str]) -> list[Network]:
    out = []
    for c in cidrs:
        try:
            out.append(ipaddress.ip_network(c, strict=False))
        except ValueError:
            raise ValueError(f"--allow: not an address or CIDR: {c!r}") from None
    return out


LOOPBACK: tuple[Network, ...] = (ipaddress.ip_network("127.0.0.0/8"), ipaddress.ip_network("::1/128"))


def _resolve(host: str, port: int) -> list[ipaddress.IPv4Address | ipaddress.IPv6Address]:
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    except OSError:
        return []
    out = []
    for info in infos:
        with contextlib.suppress(ValueError):
            out.append(ipaddress.ip_address(str(info[4][0]).split("%")[0]))
    return out


def default_allow(upstream: tuple[str, int]) -> list[Network]:
    """Loopback plus the upstream's own subnet (a /24 for IPv4, /64 for IPv6: the usual cell network; the
    netmask of the interface is not known portably without another dependency). `--allow` overrides it."""
    nets: list[Network] = list(LOOPBACK)
    for ip in _resolve(*upstream):
        if ip.is_loopback:
            continue
        net = ipaddress.ip_network(f"{ip}/{24 if ip.version == 4 else 64}", strict=False)
        if net not in nets:
            nets.append(net)
    return nets


def loops_back(listen: tuple[str, int], upstream: tuple[str, int]) -> bool:
    """True when connecting to `upstream` would reach our own listening socket `listen`."""
    if listen[1] != upstream[1] or listen[1] == 0:
        return False
    ups = set(_resolve(*upstream))
    if not ups:
        return False
    wild = listen[0] in ("", "0.0.0.0", "::")
    mine = set(_resolve(*listen))
    for ip in ups:
        if ip in mine:
            return True
        if wild and (ip.is_loopback or _is_local(ip)):
            return True
    return False


def _is_local(ip: ipaddress.IPv4Address | ipaddress.IPv6Address) -> bool:
    """An address of this machine: one we can bind to."""
    fam = socket.AF_INET if ip.version == 4 else socket.AF_INET6
    try:
        with socket.socket(fam, socket.SOCK_STREAM) as s:
            s.bind((str(ip), 0))
        return True
    except OSError:
        return False


IP_TRANSPARENT = getattr(socket, "IP_TRANSPARENT", 19)  # Linux <linux/in.h>; Python has it from 3.11 on Linux


def per_client_source_unavailable() -> str | None:
    """Why `--per-client-source` cannot work here (None: it can): Linux only, and needs CAP_NET_ADMIN."""
    if not sys.platform.startswith("linux"):
        return f"--per-client-source needs Linux (IP_TRANSPARENT); this is {sys.platform}"
    try:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.setsockopt(socket.SOL_IP, IP_TRANSPARENT, 1)
    except OSError as e:
        return (f"--per-client-source: cannot set IP_TRANSPARENT ({e.strerror or e}); it needs root or "
                "CAP_NET_ADMIN and a routing rule (docs/proxy.md)")
    return None


def is_local_peer(host: Any) -> bool:
    try:
        ip = ipaddress.ip_address(str(host).split("%")[0])
    except ValueError:
        return False
    if isinstance(ip, ipaddress.IPv6Address) and ip.ipv4_mapped is not None:
        ip = ip.ipv4_mapped
    return ip.is_loopback or _is_local(ip)


def format_address(addr: Any) -> str:
    if isinstance(addr, tuple) and len(addr) >= 2:
        host = addr[0]
        return f"[{host}]:{addr[1]}" if ":" in str(host) else f"{host}:{addr[1]}"
    return str(addr)
