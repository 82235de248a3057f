"""The compiled core: the hot sans-IO modules, compiled with mypyc when a C compiler is at hand.

How this works: `make native` (`analyzer.native.main(["build"])`, run by `make demo` and `make test`) compiles `MODULES` with mypyc into extension
modules next to their sources (one shared library, `analyzer/_native__mypyc*.so`, plus a small shim per module);
Python then imports the extension instead of the `.py`. The code is the same typed Python either way, so the
compiled build behaves as the pure one (the whole test suite runs on it) and is about 1.5-2x faster on `check`.

Where there is no compiler (a commissioning laptop without build tools), nothing is built and everything runs
as plain Python. What must never happen is running a compiled module older than the source beside it (an edit
after the build): `select()`, called when the `analyzer` package is imported, then loads every module of the
set from source instead, all or none, because the compiled modules call each other directly, and says so once
on stderr. `RAPIDPLAN_PURE=1` asks for the pure modules outright (the test suite's pure-Python run uses it).

Only the standard library is imported here: `analyzer/__init__.py` runs this before anything else.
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
# reply lifecycle and the rule units. Everything else (CLI, proxy, report, kinematics) stays interpreted: it is
# I/O-bound or spends its time in C libraries already.
MODULES: tuple[str, ...] = (
    "analyzer.protocol.framer", "analyzer.protocol.inline_yaml", "analyzer.protocol.messages",
    "analyzer.protocol.parse", "analyzer.protocol.validate", "analyzer.protocol.modes", "analyzer.protocol.spec",
    "analyzer.capture.codec", "analyzer.capture.reader", "analyzer.capture.records",
    "analyzer.checks.checker", "analyzer.checks.events", "analyzer.checks.finding", "analyzer.checks.pairing",
    "analyzer.checks.formation", "analyzer.checks.transport", "analyzer.checks.modes", "analyzer.checks.registry",
)
GROUP = "analyzer._native"  # the shared library's module name: inside the package, found wherever it is
PURE_ENV = "RAPIDPLAN_PURE"

_ROOT = Path(__file__).resolve().parent.parent  # the directory that holds the `analyzer` package
_SUFFIXES = tuple(importlib.machinery.EXTENSION_SUFFIXES)

state = "pure"  # what select() decided: "compiled", "pure" (nothing built), "stale" or "forced-pure"


def source_path(module: str) -> Path:
    return _ROOT.joinpath(*module.split(".")).with_suffix(".py")


def compiled_path(module: str) -> Path | None:
    """The extension module built for `module`, if there is one."""
    src = source_path(module)
    for suffix in _SUFFIXES:
        p = src.with_name(src.stem + suffix)
        if p.exists():
            return p
    return None


def shared_library() -> Path | None:
    """The library that holds the compiled code of every module of the set (the shims only point into it)."""
    for p in (_ROOT / "analyzer").glob("_native__mypyc*"):
        if str(p).endswith(_SUFFIXES):
            return p
    return None


def stale_modules() -> list[str]:
    """Compiled modules whose source changed after they were built (or whose source is gone)."""
    out = []
    for m in MODULES:
        so = compiled_path(m)
        if so is None:
            continue
        src = source_path(m)
        if not src.exists() or src.stat().st_mtime_ns > so.stat().st_mtime_ns:
            out.append(m)
    return out


class _SourceFirst:
    """A meta path finder that loads the modules of the set from their `.py` files."""

    def __init__(self, modules: Sequence[str]) -> None:
        self.modules = frozenset(modules)

    def find_spec(self, fullname: str, path: object = None, target: ModuleType | None = None
                  ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in self.modules:
            return None
        src = source_path(fullname)
        return importlib.util.spec_from_file_location(fullname, src) if src.exists() else None


def select() -> str:
    """Decide, before any of them is imported, whether the set loads compiled or from source."""
    global state
    built = [m for m in MODULES if compiled_path(m) is not None]
    if not built:
        state = "pure"
        return state
    if os.environ.get(PURE_ENV) == "1":
        state = "forced-pure"
    else:
        stale = stale_modules()
        if len(built) == len(MODULES) and not stale and shared_library() is not None:
            state = "compiled"
            return state
        state = "stale"
        what = stale[0] if stale else "part of the set"
        print(f"rapidplan-analyzer: the compiled core is out of date ({source_path(what).name if stale else what} "
              f"changed since `make native`); running the pure-Python modules", file=sys.stderr)
    sys.meta_path.insert(0, _SourceFirst(MODULES))
    return state


def is_compiled(module: ModuleType) -> bool:
    return str(getattr(module, "__file__", "")).endswith(_SUFFIXES)


def build(quiet: bool = True) -> int:
    """Compile MODULES in place with mypyc; 0 on success. Needs mypy (the test extra) and a C compiler."""
    try:
        from mypyc.build import mypycify
        from setuptools import setup
    except ImportError as e:
        print(f"rapidplan-analyzer: cannot build the compiled core ({e}); the pure-Python modules run",
              file=sys.stderr)
        return 1
    import warnings

    warnings.simplefilter("ignore")  # setuptools' beta notices about pyproject tables: not ours to act on
    here = Path.cwd()
    os.chdir(_ROOT)  # mypyc writes its build tree and the shared library relative to the package root
    try:
        exts = mypycify([str(source_path(m).relative_to(_ROOT)) for m in MODULES], opt_level="3",
                        group_name=GROUP, verbose=not quiet)
        setup(name="rapidplan-analyzer-native", ext_modules=exts, script_args=[
            "-q" if quiet else "-v", "build_ext", "--inplace", "--build-temp", "build/native"])
    except (SystemExit, Exception) as e:  # a compiler error: say it in one line, keep the pure modules usable
        if isinstance(e, SystemExit) and not e.code:
            return 0
        clean()
        print(f"rapidplan-analyzer: building the compiled core failed ({str(e).splitlines()[0] if str(e) else e!r});"
              " the pure-Python modules run", file=sys.stderr)
        return 1
    finally:
        os.chdir(here)
    # build_ext copies outputs with their build-tree times, and skips what did not change (a shim, or the whole
    # library after a `touch`): stamp every output now, so "newer than its source" means "built from it".
    for m in MODULES:
        so = compiled_path(m)
        if so is not None:
            os.utime(so)
    return 0


def clean() -> int:
    """Remove every compiled module of the set, and the shared library."""
    n = 0
    for m in MODULES:
        so = compiled_path(m)
        if so is not None:
            so.unlink()
            n += 1
    lib = shared_library()
    if lib is not None:
        lib.unlink()
    return n


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    cmd = args[0] if args else "status"
    if cmd == "build":
        return build(quiet="-v" not in args)
    if cmd == "clean":
        print(f"removed {clean()} compiled module(s)")
        return 0
    if cmd == "status":
        from analyzer import native as selected  # the instance select() ran in (this file may be __main__)

        built = [m for m in MODULES if compiled_path(m) is not None]
        stale = stale_modules()
        print(f"compiled core: {len(built)} of {len(MODULES)} modules built, {len(stale)} out of date"
              + (f" ({', '.join(stale)})" if stale else "") + f"; this process runs: {selected.state}")
        return 0
    print("usage: main(['build' [, '-v']] | ['clean'] | ['status'])", file=sys.stderr)
    return 2
