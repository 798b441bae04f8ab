"""The shape of the code: one direction of import, no cycles, small modules and functions.

- ``kernels`` imports only ``warp`` and itself (and the standard library);
- ``spectral`` imports no code from the ``scenes`` data package;
- no import cycle inside ``spectral`` or ``kernels``, counting the imports inside functions
  too (a cycle hidden in a function is still a cycle);
- no two packages of ``spectral`` import each other, module by module or not (``render``
  importing ``scene`` and any module of ``scene`` importing any of ``render``): the
  packages are layers, and what two of them share lives below both (``spectral.errors``,
  ``spectral.limits``, ``spectral.output``, ``spectral.integrators``);
- modules of at most ~400 lines, functions of at most ~60 lines of code (docstring excluded).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("spectral", "kernels")
MODULE_LINES = 420
FUNCTION_LINES = 60


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in PACKAGES:
        for p in sorted((ROOT / pkg).rglob("*.py")):
            parts = list(p.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = p
    return out


MODULES = _modules()


def _imports(path: Path, name: str) -> set[str]:
    """Every module ``name`` imports (anywhere in it), resolved to modules of the project
    where they are; ``from package import submodule`` counts as the submodule."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[:len(package.split(".")) - node.level + 1]
                                + ([node.module] if node.module else []))
            for a in node.names:
                sub = f"{base}.{a.name}"
                found.add(sub if sub in MODULES else base)
    return found


GRAPH = {m: {i for i in _imports(p, m) if i in MODULES and i != m} for m, p in MODULES.items()}


def test_kernels_import_only_warp_and_themselves():
    stdlib = set(sys.stdlib_module_names)
    for name, path in MODULES.items():
        if not name.startswith("kernels"):
            continue
        for imp in _imports(path, name):
            top = imp.split(".")[0]
            assert top in ("warp", "kernels") or top in stdlib, f"{name} imports {imp}"


def test_spectral_runs_no_code_from_scenes():
    for name, path in MODULES.items():
        if name.startswith("spectral"):
            bad = [i for i in _imports(path, name) if i.split(".")[0] == "scenes"]
            assert not bad, f"{name} imports {bad}"


def _parents(name: str) -> set[str]:
    parts = name.split(".")
    return {".".join(parts[:k]) for k in range(1, len(parts))}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of the directed graph (depth first), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph.get(m, ())):
            if state.get(n) == 1:
                return stack[stack.index(n):] + [n]
            if n not in state and (found := visit(n)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


def test_no_import_cycles():
    # A package's __init__ importing its own submodules, and a submodule's implicit import
    # of its parent packages, are how packages work, not cycles: leave those edges out.
    graph = {m: {i for i in deps if i not in _parents(m) and m not in _parents(i)}
             for m, deps in GRAPH.items()}
    cycle = find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def test_a_cycle_through_a_function_level_import_is_found(tmp_path):
    """The check above can fail: a two-module cycle whose second edge is inside a function."""
    a = tmp_path / "a.py"
    a.write_text("import b\n")
    b = tmp_path / "b.py"
    b.write_text("def f():\n    import a\n")
    graph = {"a": _imports(a, "a"), "b": _imports(b, "b")}
    assert find_cycle(graph) == ["a", "b", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def package_of(module: str) -> str:
    """``spectral.render.plan`` → ``spectral.render``; a ground-floor module is its own."""
    return ".".join(module.split(".")[:2])


def package_pairs(graph: dict[str, set[str]]) -> list[str]:
    """Every pair of packages that import each other, each with one import of either way."""
    edges: dict[tuple[str, str], str] = {}
    for m, deps in sorted(graph.items()):
        for d in sorted(deps):
            a, b = package_of(m), package_of(d)
            if a != b:
                edges.setdefault((a, b), f"{m} -> {d}")
    return [f"{a} <-> {b} ({edges[a, b]}; {edges[b, a]})"
            for a, b in sorted(edges) if a < b and (b, a) in edges]


def test_no_two_packages_import_each_other():
    pairs = package_pairs({m: d for m, d in GRAPH.items() if m.startswith("spectral.")})
    assert not pairs, pairs


def test_a_package_pair_through_other_modules_is_found():
    """The check above can fail: no module cycle, yet p imports q and q imports p."""
    graph = {"s.p.a": {"s.q.b"}, "s.q.c": {"s.p.d"}, "s.p.d": set(), "s.q.b": set()}
    assert find_cycle(graph) is None
    assert package_pairs(graph) == ["s.p <-> s.q (s.p.a -> s.q.b; s.q.c -> s.p.d)"]
    assert package_pairs({"s.p.a": {"s.q.b"}, "s.q.b": {"s.errors"}}) == []


def _code_lines(node: ast.AST) -> int:
    body = node.body
    start = node.lineno
    if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        doc = body[0]
        return (node.end_lineno - start + 1) - (doc.end_lineno - doc.lineno + 1)
    return node.end_lineno - start + 1


def test_modules_and_functions_stay_small():
    big_modules, big_functions = [], []
    for name, path in MODULES.items():
        text = path.read_text(encoding="utf-8")
        if len(text.splitlines()) > MODULE_LINES:
            big_modules.append(f"{name} ({len(text.splitlines())} lines)")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                n = _code_lines(node)
                if n > FUNCTION_LINES:
                    big_functions.append(f"{name}.{node.name} ({n} lines)")
    assert not big_modules, big_modules
    assert not big_functions, big_functions
