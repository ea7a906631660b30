"""The package's layers, from its own imports: the import graph is read from the code (every
``import`` and ``from ... import`` in bt_robot/**, lazy and TYPE_CHECKING ones included, since each
is a dependency a reader must follow) and the layering rules are asserted on it."""

import ast
from pathlib import Path

import bt_robot

PACKAGE = Path(bt_robot.__file__).parent
TOP = ("bt_robot.config", "bt_robot.sessions", "bt_robot.robot")  # the settings and the run: above the tree's parts

# Edges another branch removes (issue 23's part on the dialogue); each must still exist, so one that
# is gone is deleted here rather than left to hide a new one.
PENDING: dict[tuple[str, str], str] = {}


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package by its dotted name (a package by its own name)."""
    out = {}
    for p in sorted(root.rglob("*.py")):
        parts = ["bt_robot", *p.relative_to(root).with_suffix("").parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = p
    return out


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """module -> the package's modules it imports (``from a import b`` counts module a.b when it is one)."""
    mods = modules(root)

    def owner(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {m: set() for m in mods}
    for m, path in mods.items():
        package = m if path.name == "__init__.py" else m.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    up = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join(up + ([base] if base else []))
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for t in targets:
                o = owner(t) if t.startswith("bt_robot") else None
                if o is not None and o != m:
                    graph[m].add(o)
    return graph


def folder(module: str) -> str:
    """The folder a module lives in ("bt_robot" for the top-level modules)."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 2 or module in _PACKAGES else "bt_robot"


_PACKAGES = {m for m, p in modules().items() if p.name == "__init__.py"}


def in_tree(module: str) -> bool:
    return module == "bt_robot.tree" or module.startswith("bt_robot.tree.")


def below_tree(graph: dict[str, set[str]]) -> set[str]:
    """What the tree imports, directly or not, less the tree itself."""
    seen: set[str] = set()
    stack = [t for m in graph if in_tree(m) for t in graph[m] if not in_tree(t)]
    while stack:
        m = stack.pop()
        if m not in seen:
            seen.add(m)
            stack.extend(graph[m])
    return seen


def strongly_connected(graph: dict[str, set[str]]) -> list[set[str]]:
    """The graph's import cycles: its strongly connected components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[set[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(comp)

    for v in graph:
        if v not in index:
            visit(v)
    return out


def _without_pending(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    for a, b in PENDING:
        assert b in graph[a], f"{a} no longer imports {b}: delete its line in PENDING"
    return {m: {t for t in ts if (m, t) not in PENDING} for m, ts in graph.items()}


def test_whatever_the_tree_imports_lies_below_it():
    graph = _without_pending(import_graph())
    up = sorted((m, t) for m in below_tree(graph) for t in graph[m] if in_tree(t))
    assert not up, f"imported by the tree, yet importing the tree: {up}"


def test_nothing_below_imports_the_settings_or_the_run():
    graph = _without_pending(import_graph())
    below = below_tree(graph)
    bad = sorted((m, t) for m in below for t in graph[m] if t in TOP)
    bad += sorted((m, t) for m in graph if in_tree(m) for t in graph[m] if t in TOP[1:])
    assert not bad, f"imports of config, sessions or robot from below: {bad}"


def test_no_import_cycle_joins_two_folders():
    joined = [sorted(c) for c in strongly_connected(_without_pending(import_graph()))
              if len({folder(m) for m in c}) > 1]
    assert not joined, f"import cycles across folders: {joined}"


def test_the_graph_sees_lazy_and_relative_imports(tmp_path):
    pkg = tmp_path / "bt_robot"
    (pkg / "a").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "a" / "__init__.py").write_text("")
    (pkg / "a" / "x.py").write_text("def f():\n    from . import y\n")
    (pkg / "a" / "y.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import bt_robot.b\n")
    (pkg / "b.py").write_text("from bt_robot.a.x import f\n")
    graph = import_graph(pkg)
    assert graph["bt_robot.a.x"] == {"bt_robot.a.y"} and graph["bt_robot.a.y"] == {"bt_robot.b"}
    assert graph["bt_robot.b"] == {"bt_robot.a.x"}
    assert [sorted(c) for c in strongly_connected(graph)] == [["bt_robot.a.x", "bt_robot.a.y", "bt_robot.b"]]
