"""enigma-pack: a compiler front end, linter and headless renderer for shader packs.

This module stays import-light: the runtime imports ``enigma_pack.core`` and must not pull in lark,
networkx or the command line through it. ``build_pack`` and ``Diagnostic`` load on first access.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_LAZY = {
    "build_pack": ("enigma_pack.build", "build_pack"),
    "Diagnostic": ("enigma_pack.core.diagnostics", "Diagnostic"),
}


def __getattr__(name: str):  # pragma: no cover - trivial
    if name in _LAZY:
        module, attr = _LAZY[name]
        return getattr(importlib.import_module(module), attr)
    raise AttributeError(name)
