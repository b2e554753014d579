"""The layers hold (docs/architecture.md): no import cycles, function-level imports as listed."""

from __future__ import annotations

import ast
from pathlib import Path

import grimp
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("uavpath_env", "agents", "experiments")

#: Third-party packages that may be imported inside a function: optional or heavy ones
#: kept off the start-up path of `uavpath plan` and of workers, and numba/torch thread set-up.
LAZY_THIRD_PARTY = {
    "ray",
    "pyproj",
    "statsmodels",
    "torch",
    "stable_baselines3",
    "sb3_contrib",
    "plotly",
    "cma",
    "pandas",
    "matplotlib",
    "numba",
}
#: First-party modules imported inside a function, because importing them loads a package
#: above (module -> what it loads); docs/architecture.md gives the reasons.
LAZY_FIRST_PARTY = {
    "uavpath_env.views.render": "matplotlib",
    "experiments.report": "pandas, matplotlib",
    "experiments.runs.callbacks": "stable_baselines3, torch",
}
#: Where numba may be imported lazily: the thread-count set-up of a fresh worker.
NUMBA_SETUP = {"experiments/runs/pool.py", "experiments/cluster/ray_backend.py"}


def _graph() -> grimp.ImportGraph:
    return grimp.build_graph(*PACKAGES, cache_dir=None, exclude_type_checking_imports=True)


def _cycles(adj: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one module (Tarjan), or self-loops."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in adj[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in adj[v]:
                out.append(sorted(comp))

    for v in sorted(adj):
        if v not in index:
            visit(v)
    return out


def test_cycle_finder_finds_a_planted_cycle():
    adj = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": {"e"}}
    assert sorted(_cycles(adj)) == [["a", "b", "c"], ["e"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles_between_modules():
    g = _graph()
    mods = set(g.modules)
    adj = {m: set(g.find_modules_directly_imported_by(m)) & mods for m in mods}
    assert len(mods) > 60  # the whole project was found
    assert _cycles(adj) == []


def test_layers_hold_in_the_graph():
    """The import-linter layers, asked of grimp directly (lint-imports runs them in make test)."""
    g = _graph()
    layers = [
        ("experiments",),
        ("agents",),
        ("uavpath_env.envs",),
        ("uavpath_env.search", "uavpath_env.views", "uavpath_env.export"),
        ("uavpath_env.model",),
    ]
    flat = [grimp.Layer(*layer, independent=True) for layer in layers]
    assert g.find_illegal_dependencies_for_layers(layers=flat) == set()


def _function_imports(tree: ast.AST) -> list[tuple[int, str]]:
    """``(line, imported module)`` of each import inside a function, outside ``TYPE_CHECKING``."""
    found: list[tuple[int, str]] = []

    def walk(node: ast.AST, in_func: bool, in_tc: bool) -> None:
        for ch in ast.iter_child_nodes(node):
            tc = in_tc or (isinstance(ch, ast.If) and "TYPE_CHECKING" in ast.unparse(ch.test))
            if in_func and not in_tc and isinstance(ch, ast.Import):
                found.extend((ch.lineno, a.name) for a in ch.names)
            elif in_func and not in_tc and isinstance(ch, ast.ImportFrom):
                found.append((ch.lineno, ch.module or ""))
            walk(ch, in_func or isinstance(ch, (ast.FunctionDef, ast.AsyncFunctionDef)), tc)

    walk(tree, False, False)
    return found


def test_function_import_scanner_sees_nested_imports():
    src = "import os\ndef f():\n    import ray\n    def g():\n        from a.b import c\n"
    assert _function_imports(ast.parse(src)) == [(3, "ray"), (5, "a.b")]
    tc = "from typing import TYPE_CHECKING\ndef f():\n    if TYPE_CHECKING:\n        import x\n"
    assert _function_imports(ast.parse(tc)) == []


def _package_files() -> list[Path]:
    files = [p for pkg in PACKAGES for p in (ROOT / pkg).rglob("*.py")]
    return sorted(files + [ROOT / "train.py", ROOT / "eval.py"])


@pytest.mark.parametrize("path", _package_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_function_level_imports_only_where_listed(path):
    rel = str(path.relative_to(ROOT))
    bad = []
    for line, mod in _function_imports(ast.parse(path.read_text(encoding="utf-8"))):
        top = mod.split(".")[0]
        if top == "numba" and rel not in NUMBA_SETUP:
            bad.append((line, mod))
        elif top in LAZY_THIRD_PARTY or mod in LAZY_FIRST_PARTY:
            continue
        else:
            bad.append((line, mod))
    assert bad == [], f"{rel}: imports inside functions not in docs/architecture.md's list"
