"""The package's imports follow the layers of docs/architecture.md: no import circle, no upward import.

Read from the source (every `import` and `from ... import`, also inside functions and TYPE_CHECKING blocks:
a lazy import is still a dependency), so the rule holds for the pure and the compiled core alike.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "analyzer"

# Leaf modules anyone may use: the package root (version), the compiled-core switch, terminal helpers.
SHARED = {"analyzer", "analyzer.native", "analyzer.term"}

# package -> the packages of ours it may import (besides itself and SHARED). The order of this table is the
# order of the layers, lowest first; docs/architecture.md states the same rule in words.
ALLOWED: dict[str, set[str]] = {
    "protocol": set(),
    "capture": {"protocol"},
    "cell": {"protocol"},
    "sim": {"protocol", "cell"},
    "motion": {"protocol", "capture", "cell"},
    "checks": {"protocol", "capture", "cell", "motion"},
    "proxy": {"protocol", "capture"},
    "taps": {"protocol", "capture", "cell", "motion", "proxy", "checks"},
    "replay": {"protocol", "capture", "proxy", "taps", "sim"},
    "report": {"protocol", "capture", "cell", "checks", "motion", "replay"},
    "foxglove": {"protocol", "capture", "cell", "checks", "motion", "proxy"},
    "fleet": {"protocol", "capture", "cell", "checks"},
    "demo_script": {"protocol"},
    "demo": {"protocol", "capture", "cell", "sim", "proxy", "taps", "replay", "demo_script", "checks", "report"},
    "commands": set(),  # filled below: every layer but the CLI
    "cli": {"commands"},
    "__main__": {"cli"},
}
ALLOWED["commands"] = set(ALLOWED) - {"commands", "cli", "__main__"}


def _module(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports() -> dict[str, set[str]]:
    out: dict[str, set[str]] = {}
    for path in sorted(ROOT.rglob("*.py")):
        mod = _module(path)
        deps = out.setdefault(mod, set())
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            elif isinstance(node, ast.ImportFrom):  # relative: resolve against this module's package
                base = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
                for _ in range(node.level - 1):
                    base = base.rsplit(".", 1)[0]
                pkg = f"{base}.{node.module}" if node.module else base
                names = [pkg] + [f"{pkg}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            else:
                continue
            deps.update(n for n in names if n == "analyzer" or n.startswith("analyzer."))
    modules = set(out)
    # `from analyzer.x import name` names a module only when `analyzer.x.name` is one
    return {m: {d for d in deps if d in modules and d != m} for m, deps in out.items()}


def _layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "analyzer"


GRAPH = _imports()


def test_every_package_has_a_layer() -> None:
    layers = {_layer(m) for m in GRAPH if m not in SHARED}
    assert layers <= set(ALLOWED), f"packages without a layer in ALLOWED: {sorted(layers - set(ALLOWED))}"


def test_no_upward_import() -> None:
    wrong = sorted(
        f"{m} imports {d}"
        for m, deps in GRAPH.items() if m not in SHARED
        for d in deps if d not in SHARED and _layer(d) != _layer(m) and _layer(d) not in ALLOWED[_layer(m)]
    )
    assert not wrong, "imports against the layers (docs/architecture.md):\n" + "\n".join(wrong)


def test_the_shared_leaves_import_nothing_of_ours_but_each_other() -> None:
    for m in SHARED:
        assert GRAPH.get(m, set()) <= SHARED, f"{m} imports {sorted(GRAPH[m] - SHARED)}"


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for d in sorted(graph.get(n, ())):
            if state.get(d) == 1:
                return [*stack[stack.index(d):], d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state:
            found = visit(n)
            if found:
                return found
    return None


def test_no_import_circle_between_modules() -> None:
    # a package's __init__ re-exporting its modules is not a circle with them
    graph = {m: {d for d in deps if not m.startswith(d + ".")} for m, deps in GRAPH.items()}
    found = _cycle(graph)
    assert found is None, "import circle: " + " -> ".join(found)


def test_no_import_circle_between_packages() -> None:
    graph: dict[str, set[str]] = {}
    for m, deps in GRAPH.items():
        graph.setdefault(_layer(m), set()).update(_layer(d) for d in deps if _layer(d) != _layer(m))
    found = _cycle(graph)
    assert found is None, "package circle: " + " -> ".join(found)


@pytest.mark.parametrize("layer", ["protocol", "capture"])
def test_the_core_imports_no_feature(layer: str) -> None:
    ups = sorted({d for m, deps in GRAPH.items() if _layer(m) == layer for d in deps
                  if d not in SHARED and _layer(d) not in ALLOWED[layer] | {layer}})
    assert not ups, f"{layer}/ imports {ups}"
