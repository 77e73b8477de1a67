"""The package's import structure, read from the source with ``ast`` (nothing imported):

(a) no import cycle among posture_opt's modules at module level (imports inside functions are
    the lazy ones, made to break such cycles or to keep the CLI light, and do not count);
(b) nothing in posture_opt/report/ imports posture_opt.commands, at any level;
(c) ``matplotlib.use`` appears at most in posture_opt/cli.py (a library module must not switch
    a notebook user's backend);
(d) importing posture_opt.cli and building its parser loads neither casadi, cvxpy nor matplotlib
    (``posture-opt --help`` answers at once), checked in a fresh interpreter.
"""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path


PKG = Path(__file__).resolve().parents[1] / "posture_opt"
# The one cycle known and owned elsewhere (backends/, another engineer breaks it): expected until then.
KNOWN_CYCLES = [{"posture_opt.backends.ipopt.backend", "posture_opt.backends.ipopt.equilibrium"}]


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


def test_no_import_cycle_at_module_level():
    found = cycles(graph(module_level_only=True))
    unexpected = [sorted(c) for c in found if c not in KNOWN_CYCLES]
    assert unexpected == []


def test_known_backend_cycle_is_gone():
    """backends/ipopt.py <-> ipopt_push.py: their shared NLP pieces live in backends/nlp.py."""
    assert not [c for c in cycles(graph(module_level_only=True)) if c in KNOWN_CYCLES]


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
