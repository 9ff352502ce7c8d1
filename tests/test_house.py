"""The house's shape (issue 20): no module import cycle in ``exeplan/``, local imports included, and the
functions still over 80 lines.

``python tests/test_house.py`` prints every function of ``exeplan/`` over 80 lines, longest first, and every
import cycle, for whoever splits the rest.
"""

from __future__ import annotations

import ast
import sys
from collections.abc import Iterator
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "exeplan"

#: The longest a function may be, in lines from its ``def`` (decorators included) to its last line.
MAX_FUNCTION_LINES = 80


def module_name(path: Path) -> str:
    """The dotted name of the module at ``path`` (a package's ``__init__.py`` is the package)."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    """Every module of the package by its dotted name."""
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _type_checking_only(node: ast.AST) -> bool:
    test = node.test if isinstance(node, ast.If) else None
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST) -> Iterator[ast.Import | ast.ImportFrom]:
    """Every import statement that runs, at any depth (in functions too), but not under ``if TYPE_CHECKING``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        children = list(ast.iter_child_nodes(node))
        if _type_checking_only(node):
            children = list(node.orelse)  # the body only runs for the type checker
        stack.extend(children)


def import_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (at module level or inside a function)."""
    mods = modules()
    graph: dict[str, set[str]] = {m: set() for m in mods}
    for name, path in mods.items():
        is_package = path.name == "__init__.py"
        for node in _imports(ast.parse(path.read_text(encoding="utf-8"), filename=str(path))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:  # relative: from the module's package upwards
                    pkg = name.split(".") if is_package else name.split(".")[:-1]
                    pkg = pkg[: len(pkg) - (node.level - 1)]
                    base = ".".join([*pkg, base] if base else pkg)
                # `from a.b import c` imports the module a.b.c when there is one, else names of a.b
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in mods else base for a in node.names]
            for t in targets:
                while t and t not in mods:  # `import a.b.c` of a name below a module: its module
                    t = t.rpartition(".")[0]
                if t and t != name:
                    graph[name].add(t)
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(graph)))

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def _functions(node: ast.AST, prefix: str = "") -> Iterator[tuple[str, ast.FunctionDef | ast.AsyncFunctionDef]]:
    """Every function below ``node`` with its qualified name (methods and nested functions too)."""
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
            yield prefix + child.name, child
            yield from _functions(child, f"{prefix}{child.name}.")
        elif isinstance(child, ast.ClassDef):
            yield from _functions(child, f"{prefix}{child.name}.")


def long_functions(limit: int = MAX_FUNCTION_LINES) -> list[tuple[int, str, str]]:
    """``(lines, path relative to exeplan/, qualified name)`` of every function over ``limit`` lines."""
    out = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for name, fn in _functions(tree):
            n = fn.end_lineno - min([fn.lineno, *(d.lineno for d in fn.decorator_list)]) + 1
            if n > limit:
                out.append((n, path.relative_to(PACKAGE).as_posix(), name))
    return sorted(out, key=lambda t: (-t[0], t[1], t[2]))


def test_the_cycle_finder_finds_a_cycle_through_a_local_import() -> None:
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert import_cycles(graph) == [["a", "b", "c"]]
    assert import_cycles({"a": {"b"}, "b": set()}) == []


def test_the_graph_sees_imports_inside_functions(tmp_path: Path) -> None:
    tree = ast.parse("def f():\n    from exeplan.x import y\nif TYPE_CHECKING:\n    import exeplan.z\n")
    found = [n.module if isinstance(n, ast.ImportFrom) else n.names[0].name for n in _imports(tree)]
    assert found == ["exeplan.x"]  # the local import counts, the type checker's does not


#: Cycles still to be broken, as module lists; remove an entry as it is broken.
KNOWN_CYCLES: list[list[str]] = []


def test_no_module_import_cycle_in_the_package() -> None:
    graph = import_graph()
    assert "exeplan.collection.crowd.lab" in graph["exeplan.collection.crowd.simulate"]  # the graph is read
    assert "exeplan.collection.datacard" in graph["exeplan.collection.export"]
    # each known cycle is still there (else drop it from the list) and there is no other
    assert import_cycles(graph) == KNOWN_CYCLES


def test_the_length_counts_decorators_and_nested_functions() -> None:
    tree = ast.parse("class A:\n    @staticmethod\n    def f():\n        def g():\n            pass\n")
    got = {name: fn.end_lineno - min([fn.lineno, *(d.lineno for d in fn.decorator_list)]) + 1
           for name, fn in _functions(tree)}
    assert got == {"A.f": 4, "A.f.g": 2}


def test_no_function_over_80_lines_in_the_package() -> None:
    long = [f"{rel}:{name} ({n} lines)" for n, rel, name in long_functions()]
    assert long == []


if __name__ == "__main__":
    for n, rel, name in long_functions():
        print(f"{n:4d}  exeplan/{rel}:{name}")
    for cycle in import_cycles(import_graph()):
        print("cycle:", " <-> ".join(cycle))
