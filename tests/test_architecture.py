"""The architecture's house rules, checked on the source: the import contracts of pyproject.toml
(`lint-imports`), no import cycle, few function-local imports and each one explained, no module
over 800 lines.

The scan reads ``enigma_pack/`` and ``runtime/`` (imported as ``enigma_runtime``) with :mod:`ast`:
every ``import`` counts, at module level, under ``if TYPE_CHECKING:`` or inside a function, with
relative imports resolved against the importing module.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import tokenize
from dataclasses import dataclass
from pathlib import Path

import networkx as nx
import pytest

REPO = Path(__file__).resolve().parent.parent
# Source folder -> the import package it becomes (pyproject.toml's [tool.setuptools.package-dir]).
ROOTS = {"enigma_pack": REPO / "enigma_pack", "enigma_runtime": REPO / "runtime"}
MAX_LOCAL_IMPORTS = 20
MAX_MODULE_LINES = 800


@dataclass(frozen=True)
class Import:
    """One import statement of a project module that names project modules."""

    path: Path
    line: int
    end_line: int
    importer: str
    targets: tuple[str, ...]
    local: bool  # inside a function body

    def where(self) -> str:
        return f"{self.path.relative_to(REPO)}:{self.line}"


def product_modules() -> dict[str, Path]:
    """Dotted module name -> file, for every product module."""
    out = {}
    for package, folder in ROOTS.items():
        for path in sorted(folder.rglob("*.py")):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join([package, *parts])] = path
    return out


def _base(importer: str, path: Path, level: int, module: str | None) -> str:
    """The absolute name a (possibly relative) ``from … import`` refers to."""
    if not level:
        return module or ""
    parts = importer.split(".")
    if path.name != "__init__.py":
        parts = parts[:-1]
    parts = parts[: len(parts) - (level - 1)]
    return ".".join(parts + ([module] if module else []))


def _owner(name: str, modules: dict[str, Path]) -> str | None:
    """The product module ``name`` lives in (``a.b.func`` -> ``a.b``), or None outside the project."""
    if name.split(".")[0] not in ROOTS:
        return None
    while name not in modules and "." in name:
        name = name.rsplit(".", 1)[0]
    return name if name in modules else None


def _local_lines(tree: ast.AST) -> set[int]:
    """Line numbers of import statements inside function bodies."""
    lines = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            for node in ast.walk(fn):
                if isinstance(node, (ast.Import, ast.ImportFrom)):
                    lines.add(node.lineno)
    return lines


def scan_imports(modules: dict[str, Path] | None = None) -> list[Import]:
    modules = product_modules() if modules is None else modules
    found = []
    for importer, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        local = _local_lines(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = _base(importer, path, node.level, node.module)
                # `from pkg import sub` imports the submodule; `from mod import name` the module.
                names = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
            else:
                continue
            targets = tuple(sorted({t for t in (_owner(n, modules) for n in names) if t and t != importer}))
            if targets:
                found.append(Import(path, node.lineno, node.end_lineno or node.lineno, importer, targets,
                                    node.lineno in local))
    return found


def import_graph(imports: list[Import]) -> nx.DiGraph:
    graph = nx.DiGraph()
    for imp in imports:
        for target in imp.targets:
            graph.add_edge(imp.importer, target)
    return graph


def _comments(path: Path) -> dict[int, str]:
    """Line number -> comment text (without ``#``) of every comment in ``path``."""
    out = {}
    with path.open("rb") as fh:
        for tok in tokenize.tokenize(fh.readline):
            if tok.type == tokenize.COMMENT:
                out[tok.start[0]] = tok.string.lstrip("#").strip()
    return out


_DIRECTIVE = re.compile(r"\b(noqa|type:\s*ignore|pragma|pylint|isort|fmt)\b[^#]*", re.IGNORECASE)


def _is_reason(comment: str | None) -> bool:
    """A comment that says something: two words or more once lint directives are taken out."""
    if not comment:
        return False
    words = re.findall(r"[A-Za-z][\w`'-]*", _DIRECTIVE.sub("", comment))
    return len(words) >= 2


def _reason(imp: Import, comments: dict[int, str], source_lines: list[str]) -> str | None:
    """The comment explaining ``imp``: on one of its lines, or a comment-only line just above."""
    for line in range(imp.line, imp.end_line + 1):
        if _is_reason(comments.get(line)):
            return comments[line]
    above = imp.line - 1
    if above >= 1 and source_lines[above - 1].lstrip().startswith("#") and _is_reason(comments.get(above)):
        return comments[above]
    return None


# ------------------------------------------------------------------------------------------ tests


def test_import_contracts_hold():
    """pyproject.toml's [tool.importlinter]: enigma_pack's layers, the runtime sees only core, the
    compiler stages never see the runtime, core sees nothing else of enigma_pack."""
    proc = subprocess.run(
        [sys.executable, "-c", "from importlinter.cli import lint_imports_command; lint_imports_command()",
         "--no-cache"],
        check=False, cwd=REPO, capture_output=True, text=True, timeout=300,
    )
    output = proc.stdout + proc.stderr
    start = output.find("Contracts")
    assert proc.returncode == 0, f"lint-imports exited with {proc.returncode}:\n{output[max(start, 0):][-8000:]}"
    assert "0 broken" in output and "KEPT" in output, output[-4000:]


def test_no_import_cycles():
    graph = import_graph(scan_imports())
    assert graph.number_of_edges() > 50, "the scan found almost no imports"
    cycles = sorted((sorted_cycle(c) for c in nx.simple_cycles(graph)), key=lambda c: (len(c), c))
    shown = "\n".join(" -> ".join([*c, c[0]]) for c in cycles[:40])
    assert not cycles, f"{len(cycles)} import cycles among the project's modules:\n{shown}"


def sorted_cycle(cycle: list[str]) -> list[str]:
    """The cycle rotated to start at its smallest name (so each prints one way)."""
    i = cycle.index(min(cycle))
    return cycle[i:] + cycle[:i]


def test_function_local_imports_are_few_and_explained():
    local = [imp for imp in scan_imports() if imp.local]
    unexplained = []
    for path in sorted({imp.path for imp in local}):
        comments, lines = _comments(path), path.read_text(encoding="utf-8").splitlines()
        for imp in (i for i in local if i.path == path):
            if _reason(imp, comments, lines) is None:
                unexplained.append(f"{imp.where()} imports {', '.join(imp.targets)}")
    listing = "\n".join(f"{imp.where()} imports {', '.join(imp.targets)}" for imp in local)
    assert len(local) <= MAX_LOCAL_IMPORTS, (
        f"{len(local)} function-local imports of project modules (at most {MAX_LOCAL_IMPORTS}):\n{listing}")
    assert not unexplained, ("function-local imports without a `# reason` comment on the line or the line "
                             "above:\n" + "\n".join(unexplained))


def test_no_module_over_800_lines():
    sizes = {path: len(path.read_text(encoding="utf-8").splitlines()) for path in product_modules().values()}
    big = sorted(((n, p) for p, n in sizes.items() if n > MAX_MODULE_LINES), reverse=True)
    assert not big, f"modules over {MAX_MODULE_LINES} lines:\n" + "\n".join(
        f"{p.relative_to(REPO)}: {n}" for n, p in big)


# ------------------------------------------------------------------------------ the scanner itself


def test_scanner_resolves_relative_function_level_and_runtime_imports(tmp_path, monkeypatch):
    pkg = tmp_path / "enigma_pack"
    run = tmp_path / "runtime"
    files = {
        pkg / "__init__.py": "",
        pkg / "core" / "__init__.py": "from . import codes\n",
        pkg / "core" / "codes.py": "X = 1\n",
        pkg / "lint" / "__init__.py": "",
        pkg / "lint" / "run.py": (
            "from ..core.codes import X\n"
            "def f():\n"
            "    # moderngl stays out of commands that do not render\n"
            "    from enigma_runtime import pipeline\n"
            "def g():\n"
            "    from ..core import codes  # noqa: PLC0415\n"
        ),
        run / "__init__.py": "",
        run / "pipeline.py": "import enigma_pack.lint.run\nfrom enigma_pack.core.codes import X as Y\n",
    }
    for path, text in files.items():
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    monkeypatch.setattr(sys.modules[__name__], "ROOTS", {"enigma_pack": pkg, "enigma_runtime": run})
    monkeypatch.setattr(sys.modules[__name__], "REPO", tmp_path)
    imports = scan_imports()
    edges = {(i.importer, t, i.local) for i in imports for t in i.targets}
    assert edges == {
        ("enigma_pack.core", "enigma_pack.core.codes", False),
        ("enigma_pack.lint.run", "enigma_pack.core.codes", False),
        ("enigma_pack.lint.run", "enigma_runtime.pipeline", True),
        ("enigma_pack.lint.run", "enigma_pack.core.codes", True),
        ("enigma_runtime.pipeline", "enigma_pack.lint.run", False),
        ("enigma_runtime.pipeline", "enigma_pack.core.codes", False),
    }
    cycles = [sorted_cycle(c) for c in nx.simple_cycles(import_graph(imports))]
    assert cycles == [["enigma_pack.lint.run", "enigma_runtime.pipeline"]]
    reasons = {}
    for imp in (i for i in imports if i.local):
        src = imp.path.read_text().splitlines()
        reasons[imp.line] = _reason(imp, _comments(imp.path), src)
    # A reason above the line counts; a bare lint directive is no reason.
    assert reasons == {4: "moderngl stays out of commands that do not render", 6: None}


def test_every_package_folder_ships_in_the_wheel():
    """A package folder missing from pyproject's explicit `packages` list would be left out of the
    wheel while every in-checkout test still passed."""
    tomllib = pytest.importorskip("tomllib")  # Python 3.11+

    config = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]
    listed = set(config["packages"])
    roots = {"enigma_pack": REPO / "enigma_pack", "enigma_runtime": REPO / "runtime"}
    found = set()
    for package, folder in roots.items():
        for init in folder.rglob("__init__.py"):
            rel = init.parent.relative_to(folder)
            found.add(".".join([package, *rel.parts]))
    assert found <= listed, f"add to [tool.setuptools] packages: {sorted(found - listed)}"
