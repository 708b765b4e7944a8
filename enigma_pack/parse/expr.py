"""Parse custom-uniform expression text (`uniform.float.x=<expr>`) into a plain JSON-serialisable AST.

The AST is made of dicts only (it is written into the manifest and evaluated by
``enigma_runtime.expr``). Every node has an ``"op"`` key; the node set is closed:

======================================================  =============================================
node                                                    meaning
======================================================  =============================================
``{"op": "num", "value": 1.5}``                         float literal (always finite)
``{"op": "int", "value": 2}``                           int literal (fits a signed 32-bit int)
``{"op": "bool", "value": true}``                       the words ``true`` / ``false``
``{"op": "var", "name": "rainStrength"}``               a uniform or custom uniform/variable
``{"op": "field", "of": AST, "field": "y"}``            component ``x y z w``/``r g b a``/``s t p q``
                                                        or index ``0``–``3``; on a matrix: a column
``{"op": "call", "fn": "clamp", "args": [AST, ...]}``   function call (names checked by the resolver)
``{"op": "neg", "arg": AST}``                           unary ``-``
``{"op": "not", "arg": AST}``                           unary ``!``
``{"op": "bin", "fn": "+", "lhs": AST, "rhs": AST}``    ``fn`` is one of ``* / % + - == != < > <= >=
                                                        && ||`` (the Unicode ``≠ ≤ ≥`` are normalised
                                                        to ``!= <= >=``)
======================================================  =============================================

Parentheses leave no node, so ``a`` and ``(a)`` give equal ASTs. Spans are not stored in the AST (it
must compare equal across formatting); :func:`parse_expr_located` returns them in a side table for
the resolver's diagnostics.

Syntax (Iris's custom-uniform language) lives in ``grammars/expr.lark``.
Numbers are read like Iris (a run of digits, dots and letters starting with a digit or a dot) and then
validated: ``12``, ``1.5``, ``.5``, ``2.``, ``1e3``, ``1.0f``, ``1d``; an int literal beyond the
32-bit range becomes a float. We also accept a signed exponent (``1e-5``), which Iris's tokenizer
splits into ``1e``, ``-``, ``5`` and rejects.
"""

from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass
from typing import Mapping

from lark import Lark, Token, Transformer, Tree, v_args
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ..core.diagnostics import Diagnostics, Span
from .grammars import open_grammar

__all__ = [
    "BINARY_OPS",
    "MAX_DEPTH",
    "ParsedExpr",
    "parse_expr",
    "parse_expr_located",
    "span_in_value",
    "tree_depth",
]

#: Binary operator spellings as they appear in ``{"op": "bin", "fn": ...}``.
BINARY_OPS = ("*", "/", "%", "+", "-", "==", "!=", "<", ">", "<=", ">=", "&&", "||")

_INT_RE = re.compile(r"[0-9]+")
# Java's Float.parseFloat for decimal text (what Iris ends up accepting), plus our signed exponent.
_FLOAT_RE = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[fFdD]?")
_MEMBER_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*|[0-9]+")
_INT_MAX = 2**31 - 1

# Deeper trees would exhaust Python's recursion in the transformer, the checker or the runtime; no
# real expression comes close.
MAX_DEPTH = 200

# Terminal names lark gives the tokens that may start an operand (used to word syntax errors).
_OPERAND_START = {"NAME", "NUMBER", "LPAR", "MINUS", "BANG"}


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return open_grammar("expr", parser="lalr", propagate_positions=True
    )


def tree_depth(tree: Tree) -> int:
    """The nesting depth of a lark tree, computed without recursion."""
    deepest, stack = 0, [(tree, 1)]
    while stack:
        node, depth = stack.pop()
        deepest = max(deepest, depth)
        stack.extend((child, depth + 1) for child in node.children if isinstance(child, Tree))
    return deepest


def span_in_value(base: Span, start: int, end: int | None = None) -> Span:
    """The span of ``text[start:end]`` of a value whose first character is at ``base``.

    Offsets are 0-based into the value text; the end column is exclusive. Values of
    properties entries are single logical lines: for a value continued over several physical
    lines the offsets are applied to the first physical line (best effort, the joined text no
    longer says where the breaks were).

    Examples:
        >>> span_in_value(Span("shaders/shaders.properties", 4, 21), 3, 7)
        Span(path='shaders/shaders.properties', line=4, column=24, end_line=4, end_column=28)
    """
    column = base.column + start
    if end is None:
        return Span(base.path, base.line, column)
    return Span(base.path, base.line, column, base.line, base.column + max(end, start + 1))


@dataclass(frozen=True, slots=True)
class ParsedExpr:
    """An expression AST plus, for each of its nodes, the span of the text it came from."""

    ast: dict
    spans: Mapping[int, Span]

    def span_of(self, node: dict, default: Span | None = None) -> Span | None:
        """The span of ``node`` (a dict inside :attr:`ast`), or ``default``."""
        return self.spans.get(id(node), default)


def _binary(fn: str):
    def method(self: _ToAst, meta, lhs: dict, rhs: dict) -> dict:
        return self._node(meta, {"op": "bin", "fn": fn, "lhs": lhs, "rhs": rhs})

    method.__name__ = f"bin_{fn}"
    return method


@v_args(meta=True, inline=True)
class _ToAst(Transformer):
    """Lark tree → plain dict AST; records each node's offsets and collects literal errors."""

    def __init__(self) -> None:
        super().__init__()
        self.offsets: dict[int, tuple[int, int]] = {}
        self.bad_numbers: list[Token] = []
        self.bad_fields: list[Token] = []

    def _node(self, meta, node: dict) -> dict:
        if not meta.empty:
            self.offsets[id(node)] = (meta.start_pos, meta.end_pos)
        return node

    # -- atoms ---------------------------------------------------------------------------------

    def number(self, meta, token: Token) -> dict:
        return self._node(meta, self._literal(token))

    def _literal(self, token: Token) -> dict:
        text = str(token)
        if _INT_RE.fullmatch(text):
            value = int(text)
            if value <= _INT_MAX:
                return {"op": "int", "value": value}
            return {"op": "num", "value": float(value)}
        if _FLOAT_RE.fullmatch(text):
            value = float(text.rstrip("fFdD"))
            if math.isfinite(value):
                return {"op": "num", "value": value}
        self.bad_numbers.append(token)
        return {"op": "num", "value": 0.0}

    def name(self, meta, token: Token) -> dict:
        text = str(token)
        if text in ("true", "false"):
            return self._node(meta, {"op": "bool", "value": text == "true"})
        return self._node(meta, {"op": "var", "name": text})

    def call(self, meta, token: Token, arguments) -> dict:
        args = list(arguments) if arguments is not None else []
        return self._node(meta, {"op": "call", "fn": str(token), "args": args})

    def arguments(self, meta, *items) -> list:
        return [item for item in items if item is not None]

    def member(self, meta, token: Token) -> Token:
        return token

    def field(self, meta, of: dict, token: Token) -> dict:
        # A NUMBER token such as `0.1` (from `m.0.1`) is several accesses in a row.
        parts = str(token).split(".") if token.type == "NUMBER" else [str(token)]
        if len(parts) > 4:  # a matrix element needs two; this also bounds the AST's depth
            self.bad_fields.append(token)
            parts = parts[:1]
        node = of
        for part in parts:
            if not _MEMBER_RE.fullmatch(part):
                self.bad_fields.append(token)
                part = "0"
            node = self._node(meta, {"op": "field", "of": node, "field": part})
        return node

    # -- operators -----------------------------------------------------------------------------

    def neg(self, meta, arg: dict) -> dict:
        return self._node(meta, {"op": "neg", "arg": arg})

    def not_(self, meta, arg: dict) -> dict:
        return self._node(meta, {"op": "not", "arg": arg})

    # Binary operators, one method per alias of the grammar.
    mul, div, mod, add, sub = _binary("*"), _binary("/"), _binary("%"), _binary("+"), _binary("-")
    eq, ne, le, ge = _binary("=="), _binary("!="), _binary("<="), _binary(">=")
    lt, gt = _binary("<"), _binary(">")
    and_, or_ = _binary("&&"), _binary("||")


def _shorten(text: str, limit: int = 24) -> str:
    text = str(text)
    return text if len(text) <= limit else text[: limit - 1] + "…"


def _describe_error(exc: UnexpectedInput, text: str) -> tuple[int, int, str, str | None]:
    """(start, end, message, help) for a lark syntax error, offsets 0-based into ``text``."""
    if isinstance(exc, UnexpectedCharacters):
        char = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
        if char in "&|":
            return exc.pos_in_stream, exc.pos_in_stream + 1, f"Unexpected character `{char}`", (
                f"Write `{char * 2}`; a single `{char}` is not an operator"
            )
        return exc.pos_in_stream, exc.pos_in_stream + 1, f"Unexpected character `{char}`", None
    if not isinstance(exc, UnexpectedToken):  # lark's LALR raises only the two above; be safe
        return 0, len(text), "Invalid expression", None
    token = exc.token
    expected = set(exc.expected)
    wants_operand = bool(expected & _OPERAND_START) and not expected & {"DOT", "STAR", "PLUS"}
    if token.type == "$END":
        end = len(text.rstrip())
        if not text.strip():
            return 0, 0, "Empty expression", "Write an expression after `=`"
        if wants_operand:
            return end, end, "Expression ends where an operand is expected", None
        if "RPAR" in expected:
            return end, end, "Missing closing parenthesis `)`", None
        return end, end, "Unexpected end of the expression", None
    start = token.start_pos if token.start_pos is not None else 0
    end = token.end_pos if token.end_pos is not None else start + len(token)
    shown = _shorten(token)
    if token.type == "COMMA":
        return start, end, "Unexpected `,`", "Use commas only between the arguments of a function call"
    if token.type == "RPAR" and "RPAR" not in expected:
        if wants_operand:
            return start, end, "Expected an operand before `)`", None
        return start, end, "Unmatched closing parenthesis `)`", None
    if wants_operand:
        return start, end, f"Expected an operand before `{shown}`", None
    if token.type == "NAME":
        return start, end, f"Missing operator before `{shown}`", (
            "Join the words or put an operator between them; names cannot contain spaces"
        )
    if token.type in ("NUMBER", "LPAR"):
        return start, end, f"Missing operator before `{shown}`", None
    return start, end, f"Unexpected `{shown}`", None


def parse_expr_located(text: str, span: Span, diags: Diagnostics) -> ParsedExpr | None:
    """Parse ``text`` and keep a span for every AST node.

    Args:
        text: The expression (a properties value, already unescaped).
        span: Where ``text`` starts in the pack (a ``PropEntry.value_span``).
        diags: Receives an EP150 (syntax) or EP151 (number literal) error.

    Returns:
        The AST with its spans, or None when the text does not parse.
    """
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as exc:
        start, end, message, help_ = _describe_error(exc, text)
        diags.emit("EP150", span_in_value(span, start, end), message, help=help_)
        return None
    if tree_depth(tree) > MAX_DEPTH:
        diags.emit(
            "EP150", span_in_value(span, 0, len(text)), "Expression is nested too deeply",
            help=f"Split it into `variable.*` definitions of at most {MAX_DEPTH} levels",
        )
        return None
    builder = _ToAst()
    ast = builder.transform(tree)
    for token in builder.bad_fields:
        diags.emit(
            "EP150",
            span_in_value(span, token.start_pos, token.end_pos),
            f"Invalid field name `{_shorten(token)}`",
            help="Write a component such as `x`, `y` or `0` after the dot",
        )
    if builder.bad_numbers or builder.bad_fields:
        for token in builder.bad_numbers:
            diags.emit(
                "EP151",
                span_in_value(span, token.start_pos, token.end_pos),
                f"Invalid number `{_shorten(token)}`",
                help="Write a decimal number such as `2`, `0.5` or `1.0e3`",
            )
        return None
    spans = {key: span_in_value(span, a, b) for key, (a, b) in builder.offsets.items()}
    return ParsedExpr(ast, spans)


def parse_expr(text: str, span: Span, diags: Diagnostics) -> dict | None:
    """Parse a custom-uniform expression into the plain AST described in the module docstring.

    Syntax errors become an EP150/EP151 diagnostic at the offending column inside the value and
    the result is None; nothing is raised for any input.

    Examples:
        >>> parse_expr("sunPosition.y * 2", Span("shaders.properties", 1, 1), Diagnostics())["op"]
        'bin'
    """
    parsed = parse_expr_located(text, span, diags)
    return parsed.ast if parsed is not None else None
