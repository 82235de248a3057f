"""The compiled core: the hot sans-IO modules, compiled with mypyc when a C compiler is at hand.

How this works: `make native` (`main(["build"])`, run by `make demo` and `make test`) compiles `MODULES` with
mypyc into extension modules next to their sources (one shared library, `analyzer/_native__mypyc*.so`, plus a
small shim per module); Python then imports the extension instead of the `.py`. The code is the same typed
Python either way: the whole test suite runs on the compiled build and the core's tests run again on the pure
modules.

A compiled module built from other source than the `.py` beside it must not run. The build therefore writes a
manifest (`analyzer/_native.json`) last, after deleting it first: the interpreter it was built for, the module
list and a hash of every source as read when the build started. `select()`, called when the `analyzer` package
is imported, loads the compiled set only when the manifest matches this interpreter, this module list and
every source as it is now (an edit, a checkout, a copy with old mtimes, an edit saved during the build, an
interrupted build: all fail the check). Otherwise every module of the set, and of the manifest's set, loads
from source (all or none, because compiled modules call each other directly), and stderr says so once.
`RAPIDPLAN_PURE=1` asks for the pure modules outright.

Where there is no compiler (a commissioning laptop without build tools), nothing is built and everything runs
as plain Python, slower, with the same results. Wheels carry no compiled files.

Only the standard library is imported here: `analyzer/__init__.py` runs this before anything else.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import json
import os
import shutil
import sys
import sysconfig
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
CANNOT_BUILD = 3  # build()'s exit code when this machine cannot compile at all (no mypyc, compiler or headers)

_ROOT = Path(__file__).resolve().parent.parent  # the directory that holds the `analyzer` package
_PACKAGE = _ROOT / "analyzer"
MANIFEST = _PACKAGE / "_native.json"
_SUFFIXES = tuple(importlib.machinery.EXTENSION_SUFFIXES)

state = "pure"  # what select() decided: "compiled", "pure" (nothing built), "stale" or "forced-pure"


def source_path(module: str) -> Path:
    return _ROOT.joinpath(*module.split(".")).with_suffix(".py")


def compiled_files() -> list[Path]:
    """Every extension module under the package: the set's shims, the shared library, and any orphan."""
    return sorted(p for p in _PACKAGE.rglob("*") if p.name.endswith(_SUFFIXES))


def _digest(module: str) -> str | None:
    try:
        return hashlib.sha256(source_path(module).read_bytes()).hexdigest()
    except OSError:
        return None


def _read_manifest() -> dict[str, object] | None:
    try:
        m = json.loads(MANIFEST.read_text())
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) else None


def stale_modules() -> list[str]:
    """Why the compiled set may not run, module by module: sources that differ from what was built (or are
    gone), modules of the set that were not built, built ones no longer in the set. Empty: it may run."""
    m = _read_manifest()
    if m is None:
        return ["(no complete build)"]
    if m.get("python") != sys.implementation.cache_tag or m.get("suffix") != _SUFFIXES[0]:
        return [f"(built for {m.get('python')})"]
    hashes = m.get("modules")
    if not isinstance(hashes, dict):
        return ["(damaged manifest)"]
    out = [mod for mod in MODULES if hashes.get(mod) is None or hashes.get(mod) != _digest(mod)]
    return out + sorted(str(mod) for mod in hashes if mod not in MODULES)


class _SourceFirst:
    """A meta path finder that loads the modules of the set from their `.py` files, never a compiled one."""

    def __init__(self, modules: Sequence[str]) -> None:
        self.modules = frozenset(modules)

    def find_spec(self, fullname: str, path: object = None, target: ModuleType | None = None
                  ) -> importlib.machinery.ModuleSpec | None:
        if fullname not in self.modules:
            return None
        src = source_path(fullname)
        if not src.exists():  # its compiled file may still be there: it must not be found instead
            raise ModuleNotFoundError(f"No module named {fullname!r} (its compiled file is left over)",
                                      name=fullname)
        return importlib.util.spec_from_file_location(fullname, src)


def select() -> str:
    """Decide, before any of them is imported, whether the set loads compiled or from source."""
    global state
    manifest = _read_manifest()
    if manifest is None and not compiled_files():
        state = "pure"
        return state
    built = manifest.get("modules") if manifest is not None else None
    modules = set(MODULES) | (set(built) if isinstance(built, dict) else set())
    if os.environ.get(PURE_ENV) == "1":
        state = "forced-pure"
    else:
        stale = stale_modules()
        if not stale:
            state = "compiled"
            return state
        state = "stale"
        what = stale[0].rsplit(".", 1)[-1] + ".py changed" if not stale[0].startswith("(") else stale[0][1:-1]
        print(f"rapidplan-analyzer: the compiled core is out of date ({what} since `make native`); running the "
              f"pure-Python modules", file=sys.stderr)
    sys.meta_path.insert(0, _SourceFirst(sorted(modules)))
    return state


def is_compiled(module: ModuleType) -> bool:
    return str(getattr(module, "__file__", "")).endswith(_SUFFIXES)


def _can_build() -> str | None:
    """Why this machine cannot compile the core at all, or None."""
    try:
        import mypyc.build  # noqa: F401
        import setuptools  # noqa: F401
    except ImportError as e:
        return f"{e.name or e} is not installed"
    if not (Path(sysconfig.get_paths()["include"]) / "Python.h").exists():
        return "the Python headers (Python.h) are not installed"
    cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
    if sys.platform != "win32" and shutil.which(cc) is None:
        return f"no C compiler ({cc})"
    return None


def build(quiet: bool = True) -> int:
    """Compile MODULES in place with mypyc: 0 built; CANNOT_BUILD this machine cannot; 1 the build failed."""
    why = _can_build()
    if why is not None:
        print(f"rapidplan-analyzer: cannot build the compiled core here ({why}); the pure-Python modules run",
              file=sys.stderr)
        return CANNOT_BUILD
    import warnings

    from mypyc.build import mypycify
    from setuptools import setup

    clean()  # the manifest first, so nothing half-built ever passes select(); orphans of an older set too
    hashes = {m: _digest(m) for m in MODULES}  # as read now: a later edit makes the build stale, as it should
    warnings.simplefilter("ignore")  # setuptools' beta notices about pyproject tables: not ours to act on
    here = Path.cwd()
    os.chdir(_ROOT)  # mypyc writes its build tree and the shared library relative to the package root
    try:
        exts = mypycify([str(source_path(m).relative_to(_ROOT)) for m in MODULES], opt_level="3",
                        group_name=GROUP, verbose=not quiet)
        setup(name="rapidplan-analyzer-native", ext_modules=exts, script_args=[
            "-q" if quiet else "-v", "build_ext", "--inplace", "--build-temp", "build/native"])
    except BaseException as e:  # a compiler error, or Ctrl-C: leave nothing that could be taken for a build
        if isinstance(e, SystemExit) and not e.code:
            pass
        else:
            clean()
            if isinstance(e, KeyboardInterrupt):
                raise
            print(f"rapidplan-analyzer: building the compiled core failed ({str(e).splitlines()[0] if str(e) else e!r})",
                  file=sys.stderr)
            return 1
    finally:
        os.chdir(here)
    MANIFEST.write_text(json.dumps({"python": sys.implementation.cache_tag, "suffix": _SUFFIXES[0],
                                    "modules": hashes}, indent=1))
    return 0


def clean() -> int:
    """Remove the manifest and every extension module under the package; how many files went."""
    MANIFEST.unlink(missing_ok=True)
    files = compiled_files()
    for p in files:
        p.unlink()
    return len(files)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    cmd = args[0] if args else "status"
    if cmd == "build":
        return build(quiet="-v" not in args)
    if cmd == "clean":
        print(f"removed {clean()} compiled file(s)")
        return 0
    if cmd == "status":
        from analyzer import native as selected  # the instance select() ran in (this file may be __main__)

        stale = stale_modules()
        built = "no compiled core" if not compiled_files() else (
            f"compiled core out of date: {', '.join(stale)}" if stale else f"compiled core: {len(MODULES)} modules")
        print(f"{built}; this process runs: {selected.state}")
        return 0
    print("usage: python -m analyzer.native [build [-v] | clean | status]", file=sys.stderr)
    return 2


if __name__ == "__main__":
    raise SystemExit(main())
