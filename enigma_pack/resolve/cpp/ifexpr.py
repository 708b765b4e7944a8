"""Evaluate `#if` expressions: text (already macro-expanded) parsed by ``grammars/ppexpr.lark``, then
evaluated with C semantics (64-bit integers, short-circuit logic, truncating ``/``).

:func:`evaluate_condition` expands the macros of an ``#if``/``#elif`` expression, parses it
(:func:`_parse_expr`: a lark tree or an :class:`_ExprError`) and evaluates it (:class:`_Evaluator`),
reporting every problem; the result is an int, or a float (reported as EP196).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Callable

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ...core.diagnostics import Diagnostics, Span
from ...parse.grammars import open_grammar
from .macros import MacroTable
from .tokens import _tokenize


@functools.lru_cache(maxsize=1)
def _ppexpr_parser() -> Lark:
    return open_grammar("ppexpr", parser="lalr", lexer="contextual", propagate_positions=True)


@dataclass(frozen=True, slots=True)
class _ExprError:
    message: str
    column: int


@dataclass(frozen=True, slots=True)
class _Prefix:
    """A complete expression followed by text that cannot continue it: Iris's preprocessor (JCPP)
    evaluates the expression and only warns about the rest (EP199)."""

    tree: Tree | Token
    rest: str


@functools.lru_cache(maxsize=4096)
def _parse_expr(text: str) -> Tree | Token | _ExprError | _Prefix:
    try:
        return _ppexpr_parser().parse(text)
    except UnexpectedInput as exc:
        failed = exc
    # JCPP reads an expression by precedence climbing and stops at the first token after a complete
    # operand that is no binary operator; the parser fails at that same token, so a prefix that
    # parses whole is what JCPP evaluates.
    at = _failure_offset(failed)
    if at is not None and text[:at].strip():
        try:
            return _Prefix(_ppexpr_parser().parse(text[:at]), text[at:].strip())
        except UnexpectedInput:
            pass
    return _error_of(text, failed)


def _failure_offset(exc: UnexpectedInput) -> int | None:
    """Where the parse failed (None at the end of the text: nothing is left over)."""
    if isinstance(exc, UnexpectedCharacters):
        return exc.pos_in_stream
    if isinstance(exc, UnexpectedToken) and exc.token.type != "$END":
        return exc.token.start_pos
    return None


def _error_of(text: str, exc: UnexpectedInput) -> _ExprError:
    if isinstance(exc, UnexpectedCharacters):
        ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        return _ExprError(f"unexpected character `{ch}`", exc.column)
    if isinstance(exc, UnexpectedEOF) or (isinstance(exc, UnexpectedToken) and exc.token.type == "$END"):
        return _ExprError("unexpected end of expression", len(text) + 1)
    tok = exc.token if isinstance(exc, UnexpectedToken) else ""
    return _ExprError(f"unexpected `{tok}`", getattr(exc, "column", 1) or 1)


class _EvalError(Exception):
    def __init__(self, code: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.message = message


_INT64 = 1 << 63
_UINT64 = 1 << 64


def _wrap(v: int) -> int:
    """Reduce to the signed 64-bit range, as `intmax_t` arithmetic would."""
    return ((v + _INT64) % _UINT64) - _INT64


def _int_literal(text: str) -> int:
    digits = text.rstrip("uUlL")
    if digits[:2] in ("0x", "0X"):
        value = int(digits[2:], 16)
    elif len(digits) > 1 and digits[0] == "0":
        if not set(digits) <= set("01234567"):
            raise _EvalError("EP191", f"Invalid octal literal `{text}`")
        value = int(digits, 8)
    else:
        try:
            value = int(digits)
        except ValueError:  # more digits than Python converts; far beyond 64 bits anyway
            raise _EvalError("EP191", f"Integer literal `{text[:20]}…` is too large") from None
    if value >= _UINT64:
        raise _EvalError("EP191", f"Integer literal `{text}` is too large for 64 bits")
    return _wrap(value)


def _float_literal(text: str) -> float:
    return float(text.rstrip("fFlL"))


def _trunc_div(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return -q if (a < 0) != (b < 0) else q


class _Evaluator:
    """Evaluates a parsed `#if` expression with C semantics (64-bit, short-circuit, truncating `/`)."""

    def __init__(self, is_defined: Callable[[str], bool]) -> None:
        self.is_defined = is_defined
        self.first_float: str | None = None
        self.shift_warning: str | None = None

    def eval(self, node) -> int | float:
        if isinstance(node, Token):
            if node.type == "INT":
                return _int_literal(node.value)
            if node.type == "FLOAT":
                self.first_float = self.first_float or node.value
                return _float_literal(node.value)
            return 0  # an identifier that is not a macro
        op = node.data
        kids = node.children
        if op == "defined":
            return int(self.is_defined(kids[0].value))
        if op == "and":
            return int(bool(self.eval(kids[0])) and bool(self.eval(kids[1])))
        if op == "or":
            return int(bool(self.eval(kids[0])) or bool(self.eval(kids[1])))
        if op == "cond":
            return self.eval(kids[1]) if self.eval(kids[0]) else self.eval(kids[2])
        if len(kids) == 1:
            return self._unary(op, self.eval(kids[0]))
        return self._binary(op, self.eval(kids[0]), self.eval(kids[1]))

    @staticmethod
    def _unary(op: str, v: int | float) -> int | float:
        if op == "not":
            return int(not v)
        if op == "inv":
            return _wrap(~int(v))
        if op == "neg":
            return -v if isinstance(v, float) else _wrap(-v)
        return v  # pos

    def _binary(self, op: str, a: int | float, b: int | float) -> int | float:
        cmp = _COMPARISONS.get(op)
        if cmp is not None:
            return int(cmp(a, b))
        if op in ("div", "mod") and b == 0:
            what = "Division" if op == "div" else "Modulo"
            raise _EvalError("EP192", f"{what} by zero in `#if`")
        if isinstance(a, float) or isinstance(b, float):
            if op in _FLOAT_OPS:
                return _FLOAT_OPS[op](float(a), float(b))
            a, b = int(a), int(b)  # bitwise operators on floats: truncate, as a float-tolerant reading
        if op in ("shl", "shr"):
            return self._shift(op, a, b)
        return _wrap(_INT_OPS[op](a, b))

    def _shift(self, op: str, a: int, b: int) -> int:
        if b < 0 or b >= 64:
            self.shift_warning = f"Shift count `{b}` is outside 0…63 in `#if`"
            return 0 if op == "shl" or a >= 0 else -1
        return _wrap(a << b) if op == "shl" else a >> b


_COMPARISONS: dict[str, Callable] = {
    "eq": lambda a, b: a == b,
    "ne": lambda a, b: a != b,
    "lt": lambda a, b: a < b,
    "gt": lambda a, b: a > b,
    "le": lambda a, b: a <= b,
    "ge": lambda a, b: a >= b,
}
_INT_OPS: dict[str, Callable[[int, int], int]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": _trunc_div,
    "mod": lambda a, b: a - b * _trunc_div(a, b),
    "band": lambda a, b: a & b,
    "bor": lambda a, b: a | b,
    "bxor": lambda a, b: a ^ b,
}
_FLOAT_OPS: dict[str, Callable[[float, float], float]] = {
    "add": lambda a, b: a + b,
    "sub": lambda a, b: a - b,
    "mul": lambda a, b: a * b,
    "div": lambda a, b: a / b,
    "mod": math.fmod,
}


def evaluate_condition(
    table: MacroTable, expr: str, span: Span, word: str, diags: Diagnostics
) -> int | float | None:
    """Expand and evaluate an `#if`/`#elif` expression; None after a reported error."""
    toks = list(_tokenize(expr, False)[0])
    out = table.expand_condition(toks, span)
    if out is None:
        return None
    text = "".join(" " if kind == "c" else t for kind, t, _ in out).strip()
    notes = [f"After macro expansion: `{text}`"] if text != expr.strip() else []
    parsed = _parse_expr(text)
    if isinstance(parsed, _ExprError):
        diags.emit(
            "EP191", span, f"Invalid `#{word}` expression: {parsed.message}",
            help="Write a C integer expression", notes=notes,
        )
        return None
    if isinstance(parsed, _Prefix):
        rest = parsed.rest if len(parsed.rest) <= 40 else parsed.rest[:40] + "…"
        diags.emit(
            "EP199", span, f"`#{word}` expression ends before `{rest}`, which is ignored",
            help="Correct the expression so every part of it counts (a misspelt `defined`?)",
            notes=[("Iris's preprocessor evaluates the expression up to there and warns about the rest;"
                    " enigma-pack does the same"), *notes],
        )
        parsed = parsed.tree
    evaluator = _Evaluator(table.is_defined)
    try:
        value = evaluator.eval(parsed)
    except _EvalError as err:
        diags.emit(err.code, span, err.message, notes=notes)
        return None
    except RecursionError:
        diags.emit("EP191", span, f"Invalid `#{word}` expression: nested too deeply")
        return None
    if evaluator.first_float is not None:
        diags.emit(
            "EP196", span, f"Floating-point value `{evaluator.first_float}` in `#{word}`",
            help="Compare integers (for example `MC_RENDER_QUALITY` scaled by 100)",
            notes=[
                "C and Iris's preprocessor reject floats in `#if`; enigma-pack compares them as floats",
                *notes,
            ],
        )
    if evaluator.shift_warning is not None:
        diags.emit("EP198", span, evaluator.shift_warning, help="Shift by 0 to 63 bits")
    return value
