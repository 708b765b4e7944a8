"""enigma-pack: a compiler front end, linter and headless renderer for shader packs.

This module stays import-light: the runtime imports ``enigma_pack.manifest`` and must not pull in lark
or networkx through it. Heavier entry points load lazily on first attribute access.
"""

from __future__ import annotations

__version__ = "0.1.0"

_LAZY = {
    "build_pack": ("enigma_pack.build", "build_pack"),
    "EnigmaError": ("enigma_pack.diagnostics", "EnigmaError"),
    "Diagnostic": ("enigma_pack.diagnostics", "Diagnostic"),
}


def __getattr__(name: str):  # pragma: no cover - trivial
    if name in _LAZY:
        import importlib

        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(name)
