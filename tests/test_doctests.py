"""The ``Examples:`` blocks of every product module are run, so a docstring never shows a result the
code no longer gives."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
ROOTS = {"enigma_pack": REPO / "enigma_pack", "enigma_runtime": REPO / "runtime"}


def _modules() -> list[str]:
    names = []
    for package, folder in ROOTS.items():
        for path in sorted(folder.rglob("*.py")):
            rel = path.relative_to(folder).with_suffix("")
            parts = [p for p in rel.parts if p != "__init__"]
            if parts[-1:] != ["__main__"]:  # running it would start the CLI
                names.append(".".join([package, *parts]))
    return names


MODULES = _modules()


def test_every_module_is_collected():
    assert "enigma_pack.core.sourcemap" in MODULES and "enigma_runtime.pipeline" in MODULES
    assert len(MODULES) > 100


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_hold(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE, verbose=False)
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples in {name} fail (run `python -m doctest -v`)"
