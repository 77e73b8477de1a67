"""The package's import structure, read from the source with ``ast`` (nothing imported):

(a) no import cycle among posture_opt's modules, counting the imports inside functions (a lazy
    import that closes a circle is a misplaced piece, not a fix);
(b) the layer contract of pyproject.toml ([tool.importlinter], run by ``lint-imports`` in
    .ci/run, which counts imports inside functions too) names every package of posture_opt,
    ignores no import, and holds; the same order checked here from the ast graph, independently;
(e) posture_opt/ has at most six top-level modules, and no two modules share a file name;
(c) ``matplotlib.use`` appears at most in posture_opt/cli.py (a library module must not switch
    a notebook user's backend);
(d) importing posture_opt.cli and building its parser loads neither casadi, cvxpy nor matplotlib
    (``posture-opt --help`` answers at once), checked in a fresh interpreter.
"""

from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path



PKG = Path(__file__).resolve().parents[1] / "posture_opt"
CONTRACT = tomllib.loads((PKG.parent / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["importlinter"]


def module_name(path: Path) -> str:
    parts = path.relative_to(PKG.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {module_name(p): p for p in sorted(PKG.rglob("*.py"))}


def _resolve(mod: str, path: Path, node: ast.ImportFrom) -> list[str]:
    """The posture_opt modules an ``from X import a, b`` names (a submodule where a, b is one)."""
    if node.level:
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for _ in range(node.level - 1):
            package = package.rpartition(".")[0]
        base = f"{package}.{node.module}" if node.module else package
    else:
        base = node.module or ""
    out = [base]
    out += [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in MODULES]
    return out


def imports(mod: str, module_level_only: bool) -> set[str]:
    """The posture_opt modules ``mod`` imports (at module level only, or anywhere)."""
    path = MODULES[mod]
    tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
    nodes = []
    if module_level_only:
        def walk(body):  # module level, including under if/try (not under def or class)
            for n in body:
                if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                    continue
                nodes.append(n)
                for field in ("body", "orelse", "finalbody", "handlers"):
                    walk(getattr(n, field, []) or [])
        walk(tree.body)
    else:
        nodes = list(ast.walk(tree))
    found = set()
    for n in nodes:
        if isinstance(n, ast.Import):
            found.update(a.name for a in n.names)
        elif isinstance(n, ast.ImportFrom):
            found.update(_resolve(mod, path, n))
    return {m for m in found if m in MODULES and m != mod}


def graph(module_level_only: bool) -> dict[str, set[str]]:
    return {m: imports(m, module_level_only) for m in MODULES}


def cycles(g: dict[str, set[str]]) -> list[set[str]]:
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in g[v]:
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

    sys.setrecursionlimit(max(sys.getrecursionlimit(), 10 * len(g)))
    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def test_graph_sees_the_package():
    g = graph(module_level_only=True)
    assert "posture_opt.study.comparison" in g["posture_opt.report.tables"]
    assert "posture_opt.report.styles" in g["posture_opt.report.case_figures"]
    assert "posture_opt.errors" in graph(module_level_only=False)["posture_opt.backends.ipopt.backend"]


def test_no_import_cycle_counting_imports_inside_functions():
    assert [sorted(c) for c in cycles(graph(module_level_only=False))] == []


def test_cycles_are_found():
    """The cycle finder itself: a two-module circle and a three-module one."""
    g = {"a": {"b"}, "b": {"a"}, "c": {"d"}, "d": {"e"}, "e": {"c"}, "f": {"a"}}
    assert sorted(sorted(c) for c in cycles(g)) == [["a", "b"], ["c", "d", "e"]]


def _layers() -> list[list[str]]:
    (contract,) = CONTRACT["contracts"]
    assert contract["type"] == "layers" and contract["containers"] == ["posture_opt"]
    assert "ignore_imports" not in contract and "exhaustive_ignores" not in contract
    return [[m.strip() for m in layer.split("|")] for layer in contract["layers"]]


def _layer_of(module: str, layers) -> int | None:
    rest = module.split(".", 1)[1] if "." in module else ""
    top = rest.split(".")[0]
    return next((k for k, names in enumerate(layers) if top in names), None)


def test_the_contract_names_every_package_and_top_level_module():
    layers = _layers()
    named = {m for layer in layers for m in layer}
    tops = {p.stem if p.is_file() else p.name for p in PKG.iterdir()
            if (p.suffix == ".py" and p.name != "__init__.py") or (p / "__init__.py").exists()}
    assert tops == named


def test_every_import_goes_down_the_layers():
    """The contract's order read from the ast graph (imports inside functions counted): a module
    imports only modules of its own package or of a lower layer."""
    layers = _layers()
    g = graph(module_level_only=False)
    up = []
    for m, deps in g.items():
        lm = _layer_of(m, layers)
        for d in deps:
            ld = _layer_of(d, layers)
            if lm is not None and ld is not None and ld < lm:
                up.append((m, d))
    assert up == []


def test_import_linter_keeps_the_contract():
    """import-linter (the test extra) on the contract: 0 broken, imports inside functions counted."""
    beside = Path(sys.executable).parent / "lint-imports"
    exe = str(beside) if beside.exists() else shutil.which("lint-imports")
    assert exe, "lint-imports (import-linter, in the test extra) is not installed"
    out = subprocess.run([exe, "--no-cache"], capture_output=True, text=True, cwd=PKG.parent)
    assert out.returncode == 0, out.stdout[-3000:]
    assert "1 kept, 0 broken" in out.stdout


def test_at_most_six_top_level_modules_and_unique_names():
    top = sorted(p.name for p in PKG.glob("*.py"))
    assert len(top) <= 6, top
    names = {}
    for p in PKG.rglob("*.py"):
        if p.name != "__init__.py":
            names.setdefault(p.name, []).append(str(p.relative_to(PKG)))
    assert {n: ps for n, ps in names.items() if len(ps) > 1} == {}


def test_report_never_imports_commands():
    g = graph(module_level_only=False)
    bad = {m: sorted(x for x in deps if x.startswith("posture_opt.commands"))
           for m, deps in g.items() if m.startswith("posture_opt.report")}
    assert {m: d for m, d in bad.items() if d} == {}


def test_matplotlib_use_only_in_the_cli():
    where = sorted(str(p.relative_to(PKG.parent)) for p in MODULES.values()
                   if "matplotlib.use" in p.read_text(encoding="utf-8"))
    assert set(where) <= {"posture_opt/cli.py"}


def test_cli_parser_loads_no_numerical_package():
    code = ("import sys, json; import posture_opt.cli as cli; cli.build_parser(); "
            "print(json.dumps(sorted(m for m in ('casadi', 'cvxpy', 'matplotlib', 'numpy') if m in sys.modules)))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = json.loads(out.stdout)
    assert not {"casadi", "cvxpy", "matplotlib"} & set(loaded), loaded
