"""Split one preprocessor directive line into its parts (``grammars/ppline.lark``), with spans.

:func:`parse_directive` turns a directive's text (comments removed) into a :class:`DirectiveLine`;
a malformed line still gives what could be recovered, plus an error message and column.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass

from lark import Lark
from lark.exceptions import UnexpectedInput

from ...core.diagnostics import Span
from ...parse.ast import SourceLine
from ...parse.grammars import open_grammar
from .tokens import _WORD_RE

# Directive words the engine knows; the rest are "unknown directive" (EP128).
KNOWN_DIRECTIVES = (
    "define", "undef", "if", "ifdef", "ifndef", "elif", "else", "endif", "include",
    "error", "warning", "pragma", "line", "version", "extension",
)
_CONDITIONALS = frozenset(("if", "ifdef", "ifndef", "elif", "else", "endif"))


@dataclass(frozen=True, slots=True)
class DirectiveLine:
    """One directive line split by ``grammars/ppline.lark``.

    ``directive`` is the word after ``#`` (empty for the null directive ``#``); ``name`` the macro
    name of ``#define``/``#undef``/``#ifdef``/``#ifndef``; ``params`` the parameters of a
    function-like ``#define``; ``body`` the rest of the line. ``error`` is set when the line is
    malformed (``error_column`` is 1-based within the text); the other fields then hold what could
    be recovered. ``missing_space`` marks ``#define X+1``, which C and GLSL accept with a warning.
    """

    directive: str
    name: str | None = None
    params: tuple[str, ...] | None = None
    body: str = ""
    error: str | None = None
    error_column: int | None = None
    missing_space: bool = False


@functools.lru_cache(maxsize=1)
def _ppline_parser() -> Lark:
    return open_grammar("ppline", parser="lalr", lexer="contextual", propagate_positions=True)


_DEFINE_HEAD_RE = re.compile(r"#\s*define\s+([A-Za-z_][A-Za-z0-9_]*)")


# A well-formed `#define` as the grammar reads it (object-like: the name then blanks and a body, or
# nothing; function-like: the name, `(` directly after it, parameters, `)`, an optional body), in
# the grammar's own character classes. Most lines of a large pack are these; each costs ~0.4 ms
# through the LALR parser and ~2 µs here (tests/test_cpp.py holds the two equal).
_PLAIN_DEFINE_RE = re.compile(
    r"#[ \t\f\v]*define[ \t\f\v]+([A-Za-z_][A-Za-z0-9_]*)"
    r"(?:(\((?:[ \t\f\v]*|[ \t\f\v]*[A-Za-z_][A-Za-z0-9_]*[ \t\f\v]*(?:,[ \t\f\v]*[A-Za-z_][A-Za-z0-9_]*[ \t\f\v]*)*)\))"
    r"(?:[ \t\f\v]*(\S.*))?|(?:[ \t\f\v]+(\S.*))?)"
)
# Directive words the lexer would read as keywords where a macro name stands: left to the grammar.
_KEYWORDS = frozenset(("define", "undef", "ifdef", "ifndef"))


def _simple_define(text: str) -> DirectiveLine | None:
    """The :class:`DirectiveLine` of a well-formed ``#define`` without a grammar parse; None for any
    other line (the grammar decides those, errors included)."""
    m = _PLAIN_DEFINE_RE.fullmatch(text)
    if m is None or m.group(1) in _KEYWORDS:
        return None
    name, params = m.group(1), m.group(2)
    if params is None:
        return DirectiveLine("define", name, None, m.group(4) or "")
    names = tuple(p.strip(" \t\f\v") for p in params[1:-1].split(",")) if params[1:-1].strip(" \t\f\v") else ()
    if len(set(names)) != len(names) or _KEYWORDS.intersection(names):
        return None  # the grammar's error for a duplicate parameter
    return DirectiveLine("define", name, names, m.group(3) or "")


@functools.lru_cache(maxsize=16384)
def parse_directive(text: str) -> DirectiveLine:
    """Split a directive line (comments removed, blanks trimmed) into its parts.

    Examples:
        >>> d = parse_directive("#define MIX(a, b) (a + b)")
        >>> (d.directive, d.name, d.params, d.body, d.error)
        ('define', 'MIX', ('a', 'b'), '(a + b)', None)
        >>> parse_directive("#define 1X").error
        'Invalid macro name `1X`'
    """
    simple = _simple_define(text)
    if simple is not None:
        return simple
    return parse_directive_lark(text)


def parse_directive_lark(text: str) -> DirectiveLine:
    """:func:`parse_directive` through the grammar, without the shortcut for plain ``#define`` lines."""
    try:
        tree = _ppline_parser().parse(text)
    except UnexpectedInput as exc:
        return _directive_error(text, exc)
    if len(tree.children) == 1:
        return DirectiveLine("")
    node = tree.children[1]
    kids = node.children
    if node.data == "object_macro":
        return DirectiveLine("define", kids[1].value, None, kids[2].value if len(kids) > 2 else "")
    if node.data == "function_macro":
        params = tuple(tok.value for tok in kids[2].children)
        body = kids[3].value if len(kids) > 3 else ""
        seen: set[str] = set()
        for p in params:
            if p in seen:
                return DirectiveLine(
                    "define", kids[1].value, params, body,
                    error=f"Duplicate parameter `{p}` in macro `{kids[1].value}`",
                    error_column=text.index("(") + 1,
                )
            seen.add(p)
        return DirectiveLine("define", kids[1].value, params, body)
    if node.data == "name_directive":
        return DirectiveLine(kids[0].value, kids[1].value, None, kids[2].value if len(kids) > 2 else "")
    return DirectiveLine(kids[0].value, None, None, kids[1].value if len(kids) > 1 else "")


def _directive_error(text: str, exc: UnexpectedInput) -> DirectiveLine:
    pos = getattr(exc, "pos_in_stream", None)
    if pos is None or pos < 0:
        pos = len(text)
    column = pos + 1
    word_match = _WORD_RE.match(text)
    word = (word_match.group(1) if word_match else None) or ""
    rest = text[word_match.end():].strip() if word_match else text
    if word == "define":
        head = _DEFINE_HEAD_RE.match(text)
        if head is not None and pos >= head.end():
            name = head.group(1)
            if head.end() < len(text) and text[head.end()] == "(":
                return DirectiveLine(
                    "define", name, None, "",
                    error=f"Malformed parameter list of macro `{name}`", error_column=column,
                )
            return DirectiveLine(
                "define", name, None, text[head.end():].strip(),
                error=f"Missing whitespace after the macro name `{name}`",
                error_column=column, missing_space=True,
            )
        if not rest:
            return DirectiveLine("define", error="Missing macro name after `#define`", error_column=column)
        return DirectiveLine("define", error=f"Invalid macro name `{rest.split()[0]}`", error_column=column)
    if word in ("undef", "ifdef", "ifndef"):
        if not rest:
            msg = f"Missing macro name after `#{word}`"
        else:
            msg = f"Invalid macro name `{rest.split()[0]}` after `#{word}`"
        return DirectiveLine(word, error=msg, error_column=column)
    shown = text[: 40] + ("…" if len(text) > 40 else "")
    return DirectiveLine(word, error=f"Invalid directive `{shown}`", error_column=column)


def _directive_span(group: list[SourceLine]) -> Span:
    first, last = group[0], group[-1]
    column = len(first.text) - len(first.text.lstrip()) + 1
    return Span(first.path, first.line, column, last.line, len(last.text) + 1)


def _column_span(span: Span, column: int | None) -> Span:
    """The directive's span, starting at ``column`` of its (trimmed) text when known."""
    if column is None:
        return span
    return Span(span.path, span.line, span.column + column - 1, span.end_line, span.end_column)
