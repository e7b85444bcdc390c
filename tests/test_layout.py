"""The package's layout rules, read from its imports: arrows point one way.

- the library (everything outside ``pymoo_hmobbpso/app/``) never imports the application;
- no import cycle between modules, lazy (function-level) imports included.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "pymoo_hmobbpso"


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Every ``pymoo_hmobbpso`` module the file imports, at any depth of the code."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and \
                node.module.startswith("pymoo_hmobbpso"):
            found.add(node.module)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.startswith("pymoo_hmobbpso")}
    return found


def _graph() -> dict[str, set[str]]:
    files = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: {m for m in _imports(path) if m in files and m != name}
            for name, path in files.items()}


def test_the_library_never_imports_the_application():
    offenders = {name: sorted(m for m in deps if m.startswith("pymoo_hmobbpso.app"))
                 for name, deps in _graph().items()
                 if not name.startswith("pymoo_hmobbpso.app") and name != "pymoo_hmobbpso.__main__"}
    assert not {k: v for k, v in offenders.items() if v}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    state: dict[str, int] = {}
    cycles: list[list[str]] = []

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for dep in sorted(graph[node]):
            if state.get(dep) == 1:
                cycles.append(stack[stack.index(dep):] + [dep])
            elif dep not in state:
                visit(dep, stack + [dep])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [node])
    return cycles


def test_no_import_cycle_between_modules():
    assert not _cycles(_graph())


def test_the_checker_sees_a_cycle(tmp_path, monkeypatch):
    """The rule above can fail: a planted pair of modules importing each other is a cycle."""
    pkg = tmp_path / "pymoo_hmobbpso"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from pymoo_hmobbpso.b import g\n")
    (pkg / "b.py").write_text("from pymoo_hmobbpso.a import f\n")
    monkeypatch.setattr(__import__(__name__), "PACKAGE", pkg)
    assert _cycles(_graph()) == [["pymoo_hmobbpso.a", "pymoo_hmobbpso.b", "pymoo_hmobbpso.a"]]


def test_one_progress_bar_and_one_clock():
    """The run bar and the study bar draw with the one ProgressBar; times use the one clock."""
    from pymoo_hmobbpso.app.progress import Progress as RunProgress
    from pymoo_hmobbpso.progress import ProgressBar, clock
    from pymoo_hmobbpso.study.progress import Progress as StudyProgress

    assert isinstance(RunProgress(10).bar, ProgressBar)
    assert isinstance(StudyProgress(3, 0, enabled=False).bar, ProgressBar)
    assert [clock(s) for s in (0, 59.6, 61, 3599, 3600, 3725, -5)] == \
        ["0:00", "1:00", "1:01", "59:59", "1:00:00", "1:02:05", "0:00"]
    sources = [p.read_text(encoding="utf-8") for p in PACKAGE.rglob("*.py")]
    assert sum("def clock(" in s or "def _clock(" in s for s in sources) == 1


def _code_lines(node: ast.FunctionDef) -> int:
    """Lines of a function's body, its docstring left out."""
    body = node.body
    first = body[0]
    if isinstance(first, ast.Expr) and isinstance(first.value, ast.Constant) and \
            isinstance(first.value.value, str):
        if len(body) == 1:
            return 0
        first = body[1]
    return node.end_lineno - first.lineno + 1


def test_library_functions_are_short_or_say_why():
    """No library function over 60 lines of code without a '# long:' reason above it."""
    too_long = []
    for path in PACKAGE.rglob("*.py"):
        if "app" in path.relative_to(PACKAGE).parts:
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        for node in ast.walk(ast.parse("\n".join(lines))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and \
                    _code_lines(node) > 60:
                top = min([node.lineno] + [d.lineno for d in node.decorator_list])
                if not lines[top - 2].strip().startswith("# long:"):
                    too_long.append(f"{path.relative_to(PACKAGE)}:{node.lineno} {node.name}")
    assert not too_long


def _checkout_first(path: Path) -> bool:
    """True when the file's module-level statements put its checkout on sys.path before
    its first module-level import of the package or of ``benchmarks`` (or import neither)."""
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Expr) and "sys.path.insert(0" in ast.unparse(node):
            return True
        names = [node.module or ""] if isinstance(node, ast.ImportFrom) else \
            [a.name for a in node.names] if isinstance(node, ast.Import) else []
        if any(n.split(".")[0] in ("pymoo_hmobbpso", "benchmarks") for n in names):
            return False
    return True


def test_benchmark_scripts_measure_their_own_checkout():
    """``python benchmarks/X.py`` puts ``benchmarks/`` first on sys.path, not the checkout:
    without its own insert a script would import an installed package, perhaps another
    checkout's, and measure that code."""
    scripts = [p for p in (PACKAGE.parent / "benchmarks").glob("*.py")
               if '__name__ == "__main__"' in p.read_text(encoding="utf-8")]
    assert len(scripts) >= 8
    assert [p.name for p in scripts if not _checkout_first(p)] == []


def test_the_checkout_check_sees_a_late_insert(tmp_path):
    late = tmp_path / "late.py"
    late.write_text("import sys\nfrom pymoo_hmobbpso import x\nsys.path.insert(0, '.')\n")
    early = tmp_path / "early.py"
    early.write_text("import sys\nsys.path.insert(0, '.')\nfrom pymoo_hmobbpso import x\n")
    assert not _checkout_first(late) and _checkout_first(early)
