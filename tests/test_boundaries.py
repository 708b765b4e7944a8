"""Stage boundaries: the runtime never loads the compiler stages (lark, networkx,
enigma_pack.parse/resolve); `build`, `graph`, `explain` and `lint --no-driver` never load moderngl."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

RUNTIME_MODULES = [
    "enigma_runtime.pipeline", "enigma_runtime.targets", "enigma_runtime.uniforms", "enigma_runtime.scene",
    "enigma_runtime.world", "enigma_runtime.mesh", "enigma_runtime.atlas", "enigma_runtime.expr",
    "enigma_runtime.mipmaps", "enigma_runtime.lowering", "enigma_runtime.debug", "enigma_runtime.state_cache",
    "enigma_runtime.context", "enigma_runtime.capture", "enigma_runtime.formats", "enigma_pack.core.glsl.compat",
    "enigma_pack.core.glsl.unused",
]


def _run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO)


def test_runtime_never_loads_compiler_stages():
    code = (
        "import sys, importlib\n"
        f"for m in {RUNTIME_MODULES!r}:\n    importlib.import_module(m)\n"
        "bad = [m for m in sys.modules if m in ('lark', 'networkx') or m.startswith(('enigma_pack.parse', 'enigma_pack.resolve', 'enigma_pack.lint'))]\n"
        "assert not bad, bad\n"
    )
    r = _run(code)
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize(
    "argv",
    [["build", "tests/packs/flips", "-o", "{tmp}/o"], ["graph", "tests/packs/flips"], ["explain", "EP201"],
     ["lint", "tests/packs/flips", "--no-driver"]],
    ids=["build", "graph", "explain", "lint-no-driver"],
)
def test_commands_without_gl_never_load_moderngl(argv, tmp_path):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    code = (
        "import sys\nfrom enigma_pack.cli import main\n"
        f"sys.argv = ['enigma-pack', *{argv!r}]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert e.code in (0, None), e.code\n"
        "assert 'moderngl' not in sys.modules and 'enigma_runtime.pipeline' not in sys.modules\n"
    )
    r = _run(code)
    assert r.returncode == 0, r.stderr
