"""The package's structure (issue 24, ARCHITECTURE.md): layers, no circles, imports at module level, small modules.

Every figure here is read from the source with :mod:`ast` (imports inside functions included), so a change that
breaks a rule fails the suite; none of them can pass by accident:

- the import-linter contracts in pyproject.toml hold, and they have no ``ignore_imports``;
- no circle among the modules' module-level imports;
- at most 10 internal imports inside functions outside ``damperlab.cli`` (the CLI keeps its sub-commands lazy
  for start-up time; a package's lazy ``__getattr__`` is allowed too);
- no module over 700 lines;
- no private name (``_x``) imported from another module.
"""
from __future__ import annotations

import ast
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PKG = SRC / "damperlab"

MAX_LINES = 700
MAX_FUNCTION_IMPORTS = 10


def _modules() -> dict[str, Path]:
    mods = {}
    for path in sorted(PKG.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


MODULES = _modules()


def _target(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    if not node.level:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _known(name: str) -> str | None:
    while name and name not in MODULES:
        name = name.rpartition(".")[0]
    return name or None


def _imports() -> list[tuple[str, str, str, str]]:
    """(importer, imported module, imported name or "", where: "module" | "function" | "type-checking")."""
    found = []
    for module, path in MODULES.items():
        tree = ast.parse(path.read_text(), str(path))
        parents = {child: node for node in ast.walk(tree) for child in ast.iter_child_nodes(node)}
        for node in ast.walk(tree):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            where, up = "module", parents.get(node)
            while up is not None:
                if isinstance(up, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    where = "getattr" if up.name == "__getattr__" else "function"
                    break
                if isinstance(up, ast.If) and "TYPE_CHECKING" in ast.unparse(up.test):
                    where = "type-checking"
                    break
                up = parents.get(up)
            if isinstance(node, ast.Import):
                pairs = [(a.name, "") for a in node.names]
            else:
                base = _target(module, node, path.name == "__init__.py")
                pairs = [(f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base, a.name) for a in node.names]
            for target, name in pairs:
                if target.split(".")[0] != "damperlab":
                    continue
                known = _known(target)
                if known and known != module:
                    found.append((module, known, "" if known.endswith(name) else name, where))
    return found


IMPORTS = _imports()


def test_import_linter_contract_holds_without_ignores():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    assert config["contracts"], "pyproject.toml declares the layers contract"
    for contract in config["contracts"]:
        assert "ignore_imports" not in contract, f"contract {contract['name']!r} ignores imports: move the code"
    lint = Path(sys.executable).with_name("lint-imports")
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    run = subprocess.run([str(lint)], cwd=ROOT, capture_output=True, text=True, env=env, timeout=300)
    assert run.returncode == 0, run.stdout[-6000:] + run.stderr[-2000:]


def test_no_circle_among_module_level_imports():
    # module level: the imports at the top of a module, those under ``if TYPE_CHECKING:`` included
    graph: dict[str, set[str]] = {m: set() for m in MODULES}
    for a, b, _, where in IMPORTS:
        if where in ("module", "type-checking"):      # an import for annotations only ties the modules too
            graph[a].add(b)
    # a package's __init__ importing its own submodules is how a package exports them, not a circle: drop
    # parent -> child edges (the child importing the parent package is kept)
    for a in graph:
        graph[a] = {b for b in graph[a] if not b.startswith(a + ".")}
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    circles: list[list[str]] = []
    sys.setrecursionlimit(10_000)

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
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert circles == []


def test_internal_imports_live_at_module_level():
    inside = sorted(f"{a} -> {b}" for a, b, _, where in IMPORTS
                    if where == "function" and not (a == "damperlab.cli" or a.startswith("damperlab.cli.")))
    assert len(inside) <= MAX_FUNCTION_IMPORTS, "\n".join(inside)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_over_700_lines(module):
    lines = MODULES[module].read_text().count("\n")
    assert lines <= MAX_LINES, f"{module}: {lines} lines; cut it by responsibility"


def test_no_private_name_imported_across_modules():
    private = sorted(f"{a} imports {b}.{name}" for a, b, name, _ in IMPORTS
                     if name.startswith("_") and not name.startswith("__"))
    assert private == []


def test_the_counts_see_real_imports():
    # the reader above must find the package's real structure, or every check would pass on nothing
    assert len(MODULES) > 150
    assert ("damperlab.solve.simulation", "damperlab.excitation", "Excitation", "module") in IMPORTS or any(
        a == "damperlab.solve.simulation" and b == "damperlab.excitation" for a, b, _, _ in IMPORTS)
    assert any(where == "function" and a.startswith("damperlab.cli.") for a, _b, _n, where in IMPORTS)


def test_the_architecture_page_shows_the_contract():
    # ARCHITECTURE.md's diagram (the first ```text block: a layer, then two or more spaces, then its job) names
    # the same layers, in the same order, as the contract the suite enforces; and it describes every package
    page = (ROOT / "ARCHITECTURE.md").read_text()
    block = page.split("```text", 1)[1].split("```", 1)[0]
    drawn = [line.split("  ", 1)[0].strip() for line in block.strip().splitlines()]
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = next(c for c in config["contracts"] if c["type"] == "layers")["layers"]
    assert drawn == layers
    packages = sorted(p.name for p in PKG.iterdir() if (p / "__init__.py").exists())
    missing = [name for name in packages if f"`{name}/`" not in page]
    assert missing == []
