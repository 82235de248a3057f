"""The compiled core: which hot sans-IO modules are compiled with mypyc, and which core this process runs.

How this works: the package's build backend compiles `MODULES` (setup.py, mypyc's `mypycify` under setuptools,
as mypy ships itself) into extension modules that sit next to their `.py` files in a built wheel: one shared
library, `analyzer/_native__mypyc*.so`, plus a small shim per module. Python's import system prefers an
extension module to the `.py` beside it, so an installed wheel runs the compiled core with nothing to decide at
run time. Where the build finds no C compiler (or `RAPIDPLAN_USE_MYPYC=0`), and in editable installs (the dev
loop: an edit takes effect at once), no extension is built and the same typed Python runs, slower, with the
same results.

`RAPIDPLAN_PURE=1` at run time loads every module of the set from its `.py` even where the compiled files are
installed (all or none: compiled modules call each other directly). The test suite's second pass uses it, and
so can anyone who suspects the compiled core.

Only the standard library is imported here: `analyzer/__init__.py` runs this before anything else, and setup.py
reads `MODULES` from this file without importing the package.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

# The hot path of `check`, `parse` and the live checker: framing, parsing, validation, the capture reader, the
# reply lifecycle and the rule units; and what the proxy's process does per chunk for its taps (the records, the
# taps' queue, the pipe packing). Everything else (CLI, the proxy's asyncio side, report, motion) stays
# interpreted: it is I/O-bound or spends its time in C libraries already.
MODULES: tuple[str, ...] = (
    "analyzer.protocol.framer", "analyzer.protocol.inline_yaml", "analyzer.protocol.messages",
    "analyzer.protocol.parse", "analyzer.protocol.validate", "analyzer.protocol.modes", "analyzer.protocol.spec",
    "analyzer.protocol.records", "analyzer.protocol.events", "analyzer.protocol.lifecycle",
    "analyzer.capture.codec", "analyzer.capture.reader", "analyzer.capture.queue",
    "analyzer.checks.checker", "analyzer.checks.context", "analyzer.checks.finding", "analyzer.checks.pairing",
    "analyzer.checks.formation", "analyzer.checks.transport", "analyzer.checks.modes", "analyzer.checks.registry",
    "analyzer.protocol.loader", "analyzer.checks.robots", "analyzer.checks.identity",
)
GROUP = "analyzer._native"  # the shared library's module name: inside the package, found wherever it is
PURE_ENV = "RAPIDPLAN_PURE"  # run time: "1" loads the pure modules even where compiled ones are installed
BUILD_ENV = "RAPIDPLAN_USE_MYPYC"  # build time (setup.py): "0" never compile, "1" compile or fail
RELAY = "analyzer.proxy._relay"  # the proxy's forwarding loop in C, built with the compiled core (not on Windows)
RELAY_ENV = "RAPIDPLAN_RELAY"  # run time: "0" forwards from the event loop even where the relay is installed

_ROOT = Path(__file__).resolve().parent.parent  # the directory that holds the `analyzer` package

state = "pure"  # what select() decided: "compiled" (installed and loading), "pure" (none installed), "forced-pure"


def source_path(module: str) -> Path:
    return _ROOT.joinpath(*module.split(".")).with_suffix(".py")


def is_compiled(module: ModuleType) -> bool:
    return str(getattr(module, "__file__", "")).endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES))


class _SourceFirst:
    """A meta path finder that loads the modules of the set from their `.py` files, never a compiled one."""

    def __init__(self, modules: Sequence[str]) -> None:
        self.modules = frozenset(modules)

    def find_spec(self, fullname: str, path: object = None, target: ModuleType | None = None
                  ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in self.modules:
            return None
        return importlib.util.spec_from_file_location(fullname, source_path(fullname))


def _installed() -> bool:
    """Whether the compiled core's shared library sits in the package (one directory listing, no import)."""
    name = GROUP.rsplit(".", 1)[1] + "__mypyc"
    try:
        return any(p.startswith(name) and p.endswith(tuple(importlib.machinery.EXTENSION_SUFFIXES))
                   for p in os.listdir(_ROOT / "analyzer"))
    except OSError:
        return False


def select() -> str:
    """Before any of them is imported: honour RAPIDPLAN_PURE=1, and note which core will run."""
    global state
    if not _installed():
        state = "pure"
    elif os.environ.get(PURE_ENV) == "1":
        state = "forced-pure"
        sys.meta_path.insert(0, _SourceFirst(MODULES))
    else:
        state = "compiled"
    return state


def relay_allowed() -> bool:
    """Whether the proxy may forward with the C relay where it is installed (RAPIDPLAN_PURE=1 means no C at all)."""
    return os.environ.get(PURE_ENV) != "1" and os.environ.get(RELAY_ENV) != "0"


def describe() -> str:
    """One phrase for `--version` and `info`: which core runs, and why when it is the slow one."""
    import importlib

    if is_compiled(importlib.import_module(MODULES[0])):  # what actually loaded, not what select() expected
        relay = relay_allowed() and importlib.util.find_spec(RELAY) is not None
        return f"compiled core (mypyc, {len(MODULES)} modules; " + \
            ("the proxy forwards in C)" if relay else f"the proxy forwards from asyncio: {RELAY_ENV}=0)")
    if state == "forced-pure":
        return f"pure-Python core ({PURE_ENV}=1)"
    return "pure-Python core (this install was built without a C compiler, or is editable)"
