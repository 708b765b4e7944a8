"""Load the lark grammars of ``grammars/`` — the one place that opens them.

LALR tables are built once per grammar version and cached by lark in the temp folder, so a fresh
interpreter loads all grammars in milliseconds instead of ~0.6 s (the cost is in every CLI call).
"""

from __future__ import annotations

from lark import Lark

from .._paths import grammar_path


def open_grammar(name: str, **options) -> Lark:
    options.setdefault("parser", "lalr")
    options.setdefault("cache", True)
    return Lark.open(str(grammar_path(name)), **options)
