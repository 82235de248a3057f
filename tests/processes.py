"""Real processes on loopback, for the tests and benchmarks that run `rapidplan-analyzer` as a cell would.

    port = free_port()
    sim = spawn("sim", "--listen", f"127.0.0.1:{port}", "--quiet", cwd=tmp_path)
    try:
        wait_listening(port, sim)
        ...
    finally:
        stop_all(sim)

Standard library only: `bench/proxy.py` imports it too, before it measures anything.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}  # a subprocess imports this checkout's analyzer


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (at the moment of asking)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_listening(port: int, proc: subprocess.Popen[Any], timeout: float = 20.0) -> None:
    """Until something accepts on 127.0.0.1:port; the process's output if it exits first; kill it on timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.2).close()
            return
        except OSError:
            if proc.poll() is not None:
                raise RuntimeError(f"{proc.args!r} exited with {proc.returncode}: {proc.communicate()!r}") from None
            time.sleep(0.05)
    proc.kill()
    proc.communicate()
    raise RuntimeError(f"nothing listens on {port} after {timeout:g} s: {proc.args!r}")


def spawn(*args: str, cwd: Path | str | None = None, text: bool = False, stdout: Any = subprocess.PIPE,
          stderr: Any = subprocess.PIPE, env: Mapping[str, str] | None = None) -> subprocess.Popen[Any]:
    """`python -m analyzer ARGS` with this checkout on the path (and `env` on top of this environment)."""
    return subprocess.Popen([sys.executable, "-m", "analyzer", *args], cwd=cwd, stdout=stdout, stderr=stderr,
                            text=text, env={**ENV, **(env or {})})


def stop_all(*procs: subprocess.Popen[Any] | None) -> None:
    """Kill and reap every process that is still running (a test's `finally`)."""
    for p in procs:
        if p is not None and p.poll() is None:
            p.kill()
            p.communicate()
