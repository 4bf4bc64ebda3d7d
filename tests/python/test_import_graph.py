"""No import cycle inside the activeseat package (issue 16: split by concept).

Every module under python/activeseat is parsed with ``ast`` (nothing is imported), and every
import in it is an edge of the package's import graph: module-level imports and the lazy ones
inside functions alike (a lazy import that closes a loop is still two modules that need each
other). ``import activeseat.x.y`` and ``from activeseat.x import y`` point at the module
``activeseat.x.y`` when it exists, otherwise at ``activeseat.x`` (a name defined there); relative
imports are resolved against the importing module's package. Imports outside the package (numpy)
and of the compiled extension ``activeseat._core`` (no Python source, it imports nothing of the
package) are not nodes, and a module naming itself is not an edge. A parent package's
``__init__``, which Python runs before a submodule, is not counted as an edge of the submodule:
the re-exporting ``__init__`` of a package imports its submodules, and that is the only
direction that is an import.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = "activeseat"
PACKAGE_DIR = Path(__file__).resolve().parents[2] / "python" / PACKAGE
#: Compiled modules of the package (python/bindings): imported as modules, never nodes.
EXTENSIONS = frozenset({f"{PACKAGE}._core"})


def module_files(root: Path, package: str = PACKAGE) -> dict[str, Path]:
    """Dotted module name → file, for every ``.py`` file under ``root`` (the package folder)."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join((package, *parts))] = path
    return modules


def _imported(node: ast.AST, name: str, is_package: bool, modules: dict) -> set[str]:
    """The modules of the package that the import statement ``node`` of module ``name`` loads."""
    return _targets(node, name, is_package, modules) - EXTENSIONS - {name}


def _targets(node: ast.AST, name: str, is_package: bool, modules: dict) -> set[str]:
    modules = {**modules, **dict.fromkeys(EXTENSIONS)}
    if isinstance(node, ast.Import):
        found = set()
        for alias in node.names:
            target = alias.name
            while target and target not in modules:  # import a.b.c of a non-module: its module
                target = target.rpartition(".")[0]
            if target:
                found.add(target)
        return found
    assert isinstance(node, ast.ImportFrom)
    if node.level:
        base_parts = name.split(".") if is_package else name.split(".")[:-1]
        base_parts = base_parts[: len(base_parts) - (node.level - 1)]
        base = ".".join(base_parts + ([node.module] if node.module else []))
    else:
        base = node.module or ""
    found = set()
    for alias in node.names:
        sub = f"{base}.{alias.name}"
        if sub in modules:
            found.add(sub)  # from package import submodule
        elif base in modules:
            found.add(base)  # from module import name
    return found


def import_graph(root: Path = PACKAGE_DIR, package: str = PACKAGE) -> dict[str, set[str]]:
    """Module → the package modules it imports (anywhere in its body)."""
    modules = module_files(root, package)
    graph = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        is_package = path.name == "__init__.py"
        edges: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom):
                edges |= _imported(node, name, is_package, modules)
        graph[name] = edges
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (``[a, b, ..., a]``) per strongly connected component that has one (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [_cycle_in(comp, graph) for comp in components]


def _cycle_in(component: list[str], graph: dict[str, set[str]]) -> list[str]:
    """A shortest cycle through the first module of a strongly connected component (BFS)."""
    start, members = component[0], set(component)
    prev: dict[str, str] = {}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v] & members):
                if w == start:
                    path = [v]
                    while path[-1] != start:
                        path.append(prev[path[-1]])
                    return [start, *reversed(path[:-1]), start]
                if w not in prev:
                    prev[w] = v
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(f"no cycle in component {component}")


def test_the_package_has_no_import_cycle():
    graph = import_graph()
    cycles = import_cycles(graph)
    assert not cycles, "import cycles in activeseat:\n" + "\n".join(
        "  " + " -> ".join(c) for c in cycles
    )


def test_the_graph_sees_the_imports():
    """The graph is the real one: module-level, lazy and package-relative imports are edges."""
    graph = import_graph()
    assert len(graph) > 20 and f"{PACKAGE}.campaign" in graph and f"{PACKAGE}.reproduce" in graph
    assert f"{PACKAGE}.params" in graph[f"{PACKAGE}.sim"]  # module level
    assert f"{PACKAGE}.campaign" in graph[f"{PACKAGE}.cli"]  # lazy, from activeseat import x
    assert f"{PACKAGE}" in graph[f"{PACKAGE}.demo"]  # from activeseat import __version__
    assert f"{PACKAGE}" not in graph[f"{PACKAGE}.sim"]  # from activeseat import _core
    assert f"{PACKAGE}.reproduce.runs" in graph[f"{PACKAGE}.reproduce.pipeline"]
    assert f"{PACKAGE}.campaign.runs" in graph[f"{PACKAGE}.campaign.executors"]


def test_a_lazy_or_relative_cycle_is_found(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("from pkg import a\n")
    (pkg / "a.py").write_text("import numpy\nfrom pkg.sub.b import f\n")
    (pkg / "sub" / "__init__.py").write_text("")
    (pkg / "sub" / "b.py").write_text("def f():\n    from .. import c\n")
    (pkg / "c.py").write_text("from .a import x\n")
    (pkg / "d.py").write_text("from . import c\nimport pkg.d\n")  # a self-import: no edge
    graph = import_graph(pkg, "pkg")
    assert graph["pkg.sub.b"] == {"pkg.c"} and graph["pkg.c"] == {"pkg.a"}
    assert graph["pkg"] == {"pkg.a"} and graph["pkg.a"] == {"pkg.sub.b"}
    assert graph["pkg.d"] == {"pkg.c"}
    assert import_cycles(graph) == [["pkg.a", "pkg.sub.b", "pkg.c", "pkg.a"]]
    # Without the lazy import in b there is no cycle.
    (pkg / "sub" / "b.py").write_text("def f():\n    pass\n")
    assert import_cycles(import_graph(pkg, "pkg")) == []
    # A loop through a package's __init__ (x imports pkg for a name, pkg imports x) is one.
    (pkg / "__init__.py").write_text("from pkg.d import y\n")
    (pkg / "c.py").write_text("from pkg import VERSION\n")
    assert import_cycles(import_graph(pkg, "pkg")) == [["pkg", "pkg.d", "pkg.c", "pkg"]]
