"""The package's import graph: no module imports, however indirectly, a module that imports it back,
and no sub-package reaches up into one that depends on it (relative imports at any depth, those
inside functions included, since a cycle there is a cycle still, only deferred)."""

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "clvo"


def import_graph() -> dict[str, set[str]]:
    mods = {}
    for p in SRC.rglob("*.py"):
        rel = p.relative_to(SRC.parent).with_suffix("")
        mods[".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)] = p
    graph = {m: set() for m in mods}
    for m, p in mods.items():
        pkg = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                parts = pkg.split(".")
                target = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
                for name in [target, *(f"{target}.{a.name}" for a in node.names)]:
                    if name in mods and name != m and not m.startswith(name + "."):  # a package's own __init__ is not a dependency
                        graph[m].add(name)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components of more than one node (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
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
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_cycle_between_modules():
    assert cycles(import_graph()) == []


def test_no_import_cycle_between_sub_packages():
    graph = import_graph()
    sub = lambda m: ".".join(m.split(".")[:2])
    packages: dict[str, set[str]] = {}
    for m, targets in graph.items():
        packages.setdefault(sub(m), set()).update(sub(t) for t in targets if sub(t) != sub(m))
    assert cycles(packages) == []


def test_the_checker_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


def test_docs_name_what_exists_and_point_inside_the_repository():
    """The package docstring names every sub-package there is; no module sends a reader to a file a
    clone does not have (the sample data folder beside the repository, its design notes): the
    conventions those held are in docs/design.md, which every pointer to it finds."""
    import clvo

    subpackages = sorted(p.name for p in SRC.iterdir() if (p / "__init__.py").is_file())
    assert [s for s in subpackages if f"``{s}``" not in clvo.__doc__] == []
    outside = [str(p.relative_to(SRC)) for p in SRC.rglob("*.py") if "../shared" in p.read_text() or "DESIGN.md" in p.read_text()]
    assert outside == []
    import importlib
    import re

    design = (SRC.parents[1] / "docs" / "design.md").read_text()
    named = sorted({m for m in (n.removeprefix("clvo.") for n in re.findall(r"`([a-z_]+(?:\.[A-Za-z0-9_]+)+)`", design)) if m.split(".")[0] in subpackages})
    assert len(named) > 10

    def resolves(dotted: str) -> bool:
        parts = dotted.split(".")
        for cut in range(len(parts), 0, -1):
            try:
                obj = importlib.import_module("clvo." + ".".join(parts[:cut]))
            except ModuleNotFoundError:
                continue
            for attr in parts[cut:]:
                obj = getattr(obj, attr, None)
            return obj is not None
        return False

    assert [m for m in named if not resolves(m)] == []  # every module, class and function the page names is there
