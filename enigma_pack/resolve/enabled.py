"""Evaluate a `program.<name>.enabled` boolean expression against option values into enabled/disabled.

Iris semantics (``BooleanParser.java``): words are option names or the
literals ``true 1 false 0``; ``!``, ``&&``, ``||`` and parentheses combine them, ``&&`` binding tighter
than ``||``. An unknown name counts as **true** (so ``!TYPO`` is false), and an expression that does
not parse leaves the program **enabled**. Iris only logs both; we emit a warning at the column so the
author learns that the condition has no effect.

Deviation: Iris's scanner takes ``&`` followed by *any* character as ``&&`` (and likewise for ``|``);
we require the doubled operator and report anything else as a syntax error (which, as in Iris, keeps
the program enabled).
"""

from __future__ import annotations

import difflib
import functools
from typing import Mapping

from lark import Lark, Token, Transformer, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ..core.diagnostics import Diagnostics, Span
from ..parse.expr import MAX_DEPTH, span_in_value, tree_depth
from ..parse.grammars import open_grammar

__all__ = ["evaluate_enabled"]

_LITERALS = {"true": True, "1": True, "false": False, "0": False}


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return open_grammar("boolexpr", parser="lalr", propagate_positions=True
    )


@v_args(inline=True)
class _Evaluate(Transformer):
    """Folds the tree to a bool; collects unknown names (which count as true)."""

    def __init__(self, values: Mapping[str, bool]) -> None:
        super().__init__()
        self.values = values
        self.unknown: list[Token] = []

    def word(self, token: Token) -> bool:
        text = str(token)
        if text in _LITERALS:
            return _LITERALS[text]
        if text in self.values:
            return bool(self.values[text])
        self.unknown.append(token)
        return True

    def not_(self, value: bool) -> bool:
        return not value

    def and_(self, lhs: bool, rhs: bool) -> bool:
        return lhs and rhs

    def or_(self, lhs: bool, rhs: bool) -> bool:
        return lhs or rhs


def _syntax_message(exc: UnexpectedInput, text: str) -> tuple[int, str]:
    if isinstance(exc, UnexpectedCharacters):
        char = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        return exc.pos_in_stream, f"Unexpected character `{char}` in the condition"
    if not isinstance(exc, UnexpectedToken):  # lark's LALR raises only the two above; be safe
        return 0, "Invalid condition"
    if exc.token.type == "$END":
        if not text.strip():
            return 0, "Empty condition"
        return len(text.rstrip()), "Condition ends where a name or `(` is expected" if (
            "WORD" in exc.expected
        ) else "Missing closing parenthesis `)` in the condition"
    start = exc.token.start_pos or 0
    return start, f"Unexpected `{exc.token}` in the condition"


def evaluate_enabled(text: str, span: Span, values: Mapping[str, bool], diags: Diagnostics) -> bool:
    """Decide whether a program stays enabled.

    Args:
        text: The value of ``program.<name>.enabled``.
        span: Where the value starts in ``shaders.properties``.
        values: Current boolean option values by name.
        diags: Receives EP163 (syntax, the program stays enabled) and EP164 (unknown name, counted
            as true) warnings.

    Returns:
        The value of the expression; True when it does not parse.

    Examples:
        >>> evaluate_enabled("BLOOM && !LOW", Span("shaders.properties"), {"BLOOM": True, "LOW": False},
        ...                  Diagnostics())
        True
    """
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        offset, message = _syntax_message(exc, text)
        diags.emit(
            "EP163", span_in_value(span, offset, offset + 1), message,
            help="Combine option names with `!`, `&&`, `||` and parentheses",
            notes=["the program stays enabled, as in Iris"],
        )
        return True
    if tree_depth(tree) > MAX_DEPTH:
        diags.emit(
            "EP163", span_in_value(span, 0, len(text)), "Condition is nested too deeply",
            notes=["the program stays enabled, as in Iris"],
        )
        return True
    evaluator = _Evaluate(values)
    result = evaluator.transform(tree)
    for token in evaluator.unknown:
        close = difflib.get_close_matches(str(token), list(values), n=1)
        diags.emit(
            "EP164", span_in_value(span, token.start_pos, token.end_pos),
            f"Unknown option `{token}` counts as true",
            help=(f"Did you mean `{close[0]}`?" if close
                  else "Define the option or remove it from the condition"),
        )
    return bool(result)
