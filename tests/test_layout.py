"""The package's layout rules (stated at the top of ``mjofc/tasks/__init__.py``): layers import
only downward, no import cycle anywhere (lazy imports inside functions included), no source file
over ~450 lines."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MAX_LINES = 450

# lower layers first; a module may import from its own layer or an earlier one
LAYERS = [
    "mjofc.controllers",
    "mjofc.models",
    "mjofc.tasks.analysis",
    "mjofc.tasks.sim",
    "mjofc.tasks.experiments",
    "mjofc.tasks.envs",
    "mjofc.tasks.outputs",
    "mjofc.tasks.runs",
    "mjofc.tasks.reproductions",
    "mjofc.scripts",
]
FACADES = {"mjofc", "mjofc.tasks"}  # package inits that only re-export (lazily) from below


def _sources():
    for p in sorted(ROOT.rglob("*.py")):
        rel = p.relative_to(ROOT)
        if rel.parts[0] in {"tests", ".venv", "build"} or any(s.startswith(".") for s in rel.parts):
            continue
        if rel.parts[0] == "scripts" and len(rel.parts) > 2:  # scripts/examples: user scripts
            continue
        yield p


def _module(p: Path) -> tuple[str, bool]:
    parts = list(p.relative_to(ROOT).with_suffix("").parts)
    pkg = parts[-1] == "__init__"
    if pkg:
        parts = parts[:-1]
    return ".".join(["mjofc", *parts]), pkg


MODULES = {_module(p)[0]: p for p in _sources()}


def _imports(p: Path) -> set[str]:
    """The mjofc modules ``p`` imports, anywhere in the file (resolved, submodules included)."""
    mod, pkg = _module(p)
    base = mod.split(".") if pkg else mod.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(p.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                up = base[: len(base) - (node.level - 1)]
                target = ".".join(up + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        else:
            continue
        for n in names:
            if n.startswith("mjofc"):
                while n and n not in MODULES:
                    n = n.rpartition(".")[0]
                if n and n != mod:
                    found.add(n)
    return found


GRAPH = {m: _imports(p) for m, p in MODULES.items()}


def _layer(mod: str) -> int | None:
    for i, prefix in enumerate(LAYERS):
        if mod == prefix or mod.startswith(prefix + "."):
            return i
    return None


def test_layers_import_only_downward():
    bad = []
    for mod, deps in GRAPH.items():
        if mod in FACADES:
            continue
        here = _layer(mod)
        for dep in deps:
            there = _layer(dep)
            if here is not None and there is not None and there > here:
                bad.append(f"{mod} imports {dep}")
    assert not bad, "upward imports:\n" + "\n".join(sorted(bad))


def test_no_import_cycles():
    graph = {m: {d for d in deps if d not in FACADES} for m, deps in GRAPH.items() if m not in FACADES}
    color, cycles = {}, []

    def visit(m, stack):
        color[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if color.get(d) == 1:
                cycles.append(" -> ".join(stack[stack.index(d):] + [d]))
            elif d not in color:
                visit(d, stack)
        stack.pop()
        color[m] = 2

    for m in sorted(graph):
        if m not in color:
            visit(m, [])
    assert not cycles, "import cycles:\n" + "\n".join(cycles)


@pytest.mark.parametrize("path", [p for p in _sources()], ids=lambda p: str(p.relative_to(ROOT)))
def test_source_files_stay_short(path):
    n = len(path.read_text().splitlines())
    assert n <= MAX_LINES, f"{path.relative_to(ROOT)} has {n} lines (> {MAX_LINES})"


def test_the_layers_cover_every_module():
    stray = [m for m in MODULES if m not in FACADES and _layer(m) is None]
    assert not stray, f"modules outside the layers: {stray}"
