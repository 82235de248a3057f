"""The build: everything is in pyproject.toml except the compiled core, which needs code.

The hot modules (`analyzer/native.py: MODULES`) are compiled with mypyc's `mypycify` into extension modules of
the wheel, as mypy builds itself. `RAPIDPLAN_USE_MYPYC` chooses: unset, compile when this machine can (mypyc,
a C compiler and the Python headers) and build the pure-Python package with a warning when it cannot; `1`,
compile or fail; `0`, never compile. Editable installs (`pip install -e`, the dev loop) are never compiled: an
extension module beside its `.py` would hide every later edit. Any other build failure (a type error mypyc
rejects, a compiler error) fails the build: a wheel is either all compiled or all pure. The compiled build also
carries the proxy's forwarding loop in C (`analyzer/proxy/_relay.c`, POSIX only; see its header).
"""

from __future__ import annotations

import importlib.util
import os
import shutil
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup

HERE = Path(__file__).resolve().parent
BUILDS = ("bdist_wheel", "build", "build_ext", "install", "editable_wheel", "develop")  # commands that build


def _native():  # type: ignore[no-untyped-def]
    """analyzer/native.py, read without importing the package (whose dependencies need not be installed)."""
    spec = importlib.util.spec_from_file_location("_rapidplan_native", HERE / "analyzer" / "native.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses and annotations resolve through sys.modules
    spec.loader.exec_module(mod)
    return mod


def _cannot_compile() -> str | None:
    """Why this machine cannot compile the core at all, or None."""
    try:
        import mypyc.build  # noqa: F401
    except ImportError as e:
        return f"{e.name or e} is not installed"
    if not (Path(sysconfig.get_paths()["include"]) / "Python.h").exists():
        return "the Python headers (Python.h) are not installed"
    cc = (os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc").split()[0]  # as setuptools picks it
    if sys.platform != "win32" and shutil.which(cc) is None:
        return f"no C compiler ({cc})"
    return None


def _say(text: str) -> None:
    print(f"rapidplan-analyzer build: {text}", file=sys.stderr)


def ext_modules() -> list:  # type: ignore[type-arg]
    if not any(a in BUILDS for a in sys.argv):  # metadata only (egg_info, dist_info): mypyc would run for nothing
        return []
    native = _native()
    choice = os.environ.get(native.BUILD_ENV, "")
    editable = any(a in ("editable_wheel", "develop") for a in sys.argv)
    if choice == "0" or (editable and choice != "1"):
        _say("pure-Python core (" + (f"{native.BUILD_ENV}=0" if choice == "0" else "editable install") + ")")
        return []
    why = _cannot_compile()
    if why is not None:
        if choice == "1":
            raise SystemExit(f"rapidplan-analyzer build: {native.BUILD_ENV}=1 but cannot compile: {why}")
        _say(f"cannot compile the core here ({why}); the pure-Python core is built (slower, same results)")
        return []
    from mypyc.build import mypycify

    _say(f"compiling the core with mypyc ({len(native.MODULES)} modules, a minute or two)")
    os.chdir(HERE)  # mypyc writes its C files under build/ and reads [tool.mypy] from pyproject.toml here
    # Not the dev loop's .mypy_cache: that was made against another environment's packages, and a build must
    # type-check against the build environment alone (as a fresh clone does).
    os.environ["MYPY_CACHE_DIR"] = str(HERE / "build" / "mypyc-cache")
    modules = mypycify([str(Path(*m.split(".")).with_suffix(".py")) for m in native.MODULES], opt_level="3",
                       group_name=native.GROUP)
    if sys.platform != "win32":  # the proxy's forwarding loop in C (poll, pthreads); Windows forwards from asyncio
        modules.append(Extension("analyzer.proxy._relay", ["analyzer/proxy/_relay.c"], extra_compile_args=["-O2"]))
    return modules


setup(ext_modules=ext_modules())
