"""Run the C-like preprocessor over source lines: conditionals, macros and includes in, active lines out.

One engine serves GLSL programs and (``mode="properties"``) Iris properties files. It is line based:
every output line is a :class:`SourceLine` that still names the file and line it came from, so later
stages (directive readers, the flattener's source map) never lose the origin.

Differences between the modes:

============================  ===============================  ==================================
                              ``glsl``                         ``properties``
============================  ===============================  ==================================
text lines in ``lines``       verbatim (the driver expands)    macro-expanded (Iris §1.1 step 6)
``#define`` / ``#undef``      kept in ``lines``                dropped
``#version`` / ``#extension`` hoisted into the result          unknown directive
``__LINE__`` and friends      predefined                       not defined
============================  ===============================  ==================================

Only directive lines and ``#if`` expressions go through lark (``grammars/ppline.lark`` and
``grammars/ppexpr.lark``, both cached by text); ordinary text is scanned with compiled regexes, and a
line is tokenized only when it names a macro or holds a comment that can change the comment state.

Macro expansion follows the C rules: arguments are fully expanded before substitution (except
operands of ``#`` and ``##``), the result is rescanned together with the rest of the line, and each
token carries the set of macro names that produced it (a "hide set"), so a macro never expands
inside its own expansion. Expansion works within one line: a function-like invocation whose ``)``
is on a later line is left unexpanded. Work is bounded (nesting depth, tokens per line, tokens per
run), so hostile input ends with a diagnostic instead of a hang.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..core.diagnostics import Diagnostics, Span
from ..parse.ast import SourceLine
from ..parse.grammars import open_grammar

__all__ = [
    "DirectiveLine",
    "Macro",
    "PreprocessResult",
    "Preprocessor",
    "parse_directive",
]

IncludeFn = Callable[[str, SourceLine], "list[SourceLine] | None"]

MODES = ("glsl", "properties")
# Directive words the engine knows; the rest are "unknown directive" (EP128).
KNOWN_DIRECTIVES = (
    "define", "undef", "if", "ifdef", "ifndef", "elif", "else", "endif", "include",
    "error", "warning", "pragma", "line", "version", "extension",
)
_CONDITIONALS = frozenset(("if", "ifdef", "ifndef", "elif", "else", "endif"))
# Predefined by every GLSL compiler (GLSL spec §3.4); values come from the current line/version.
_GLSL_BUILTINS = frozenset(("__LINE__", "__FILE__", "__VERSION__"))
_MAX_INCLUDE_DEPTH = 100
# Tokens one line (or one `#if`) may produce (at least; long lines get 8 per input token), and tokens
# one `process` run may produce in total.
_LINE_BUDGET = 100_000
_RUN_BUDGET = 5_000_000

# --------------------------------------------------------------------------------------------------
# Records


@dataclass(frozen=True, slots=True)
class Macro:
    """A macro definition.

    ``params`` is None for an object-like macro and a tuple of names (possibly empty) for a
    function-like one. ``origin`` is the ``#define`` line, or None for a define given to the
    :class:`Preprocessor`. ``tokens`` is the pre-tokenized body the expander works on.
    """

    name: str
    params: tuple[str, ...] | None
    body: str
    origin: SourceLine | None = None
    tokens: tuple = field(default=(), repr=False, compare=False)

    @property
    def is_function(self) -> bool:
        return self.params is not None


@dataclass(frozen=True, slots=True)
class PreprocessResult:
    """What :meth:`Preprocessor.process` returns.

    ``lines`` and ``expanded`` have the same length: ``expanded[i]`` is ``lines[i].text`` with every
    macro expanded (with the macro table as it stood at that line).
    """

    lines: list[SourceLine]
    expanded: list[str]
    macros: dict[str, Macro]
    version: list[SourceLine]
    extensions: list[SourceLine]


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


# --------------------------------------------------------------------------------------------------
# Lexing
#
# Tokens are (kind, text, extra) triples. Kinds: "w" blank, "c" comment, "s" string, "n" number,
# "i" identifier, "o" other punctuation; inside macro bodies also "#" (paste operator), "a"/"r"
# (parameter, expanded / raw), "S" (stringified parameter) and "p" (placemarker). `extra` is the hide
# set of an identifier (None when empty) or, for parameter kinds, the parameter's index.

_TOKEN_RE = re.compile(
    r"""
      (?P<w>[ \t\f\v\r]+)
    | (?P<c>//.*|/\*.*?\*/)
    | (?P<u>/\*.*)
    | (?P<s>"(?:[^"\\]|\\.)*"?)
    | (?P<n>\.?[0-9](?:[eEpP][+-]|[.A-Za-z0-9_])*)
    | (?P<i>[A-Za-z_][A-Za-z0-9_]*)
    | (?P<o>\#\#|.)
    """,
    re.X | re.S,
)
_SCAN_RE = re.compile(r'//|/\*|"(?:[^"\\]|\\.)*"?', re.S)
_IDENT_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
_WORD_RE = re.compile(r"#\s*([A-Za-z_][A-Za-z0-9_]*)?")
_BLANK = ("w", " ", None)
_PLACEMARKER = ("p", "", None)


@functools.lru_cache(maxsize=65536)
def _tokenize(text: str, in_comment: bool) -> tuple[tuple, bool]:
    """Split one line into tokens; also say whether a block comment is still open at its end."""
    toks: list[tuple] = []
    pos = 0
    if in_comment:
        end = text.find("*/")
        if end < 0:
            return ((("c", text, None),) if text else ()), True
        toks.append(("c", text[: end + 2], None))
        pos = end + 2
    still_open = False
    for m in _TOKEN_RE.finditer(text, pos):
        kind = m.lastgroup
        if kind == "u":
            kind, still_open = "c", True
        toks.append((kind, m.group(), None))
    return tuple(toks), still_open


def _comment_after(text: str, in_comment: bool) -> bool:
    """Whether a block comment is open at the end of ``text`` (cheaper than tokenizing)."""
    if "/" not in text and '"' not in text:
        return in_comment
    pos = 0
    while True:
        if in_comment:
            end = text.find("*/", pos)
            if end < 0:
                return True
            pos, in_comment = end + 2, False
        m = _SCAN_RE.search(text, pos)
        if m is None:
            return False
        tok = m.group()
        if tok == "//":
            return False
        if tok == "/*":
            in_comment = True
        pos = m.end()


@functools.lru_cache(maxsize=256)
def _single(name: str) -> frozenset:
    return frozenset((name,))


def _hide_add(hide: frozenset | None, name: str) -> frozenset:
    return _single(name) if hide is None else hide | _single(name)


def _normalize_blanks(toks) -> list[tuple]:
    """Comments become blanks, blank runs become one space, ends are trimmed (C phase 3 rules)."""
    out: list[tuple] = []
    for tok in toks:
        if tok[0] in ("w", "c"):
            if out and out[-1][0] != "w":
                out.append(_BLANK)
        else:
            out.append(tok)
    if out and out[-1][0] == "w":
        out.pop()
    return out


def _body_tokens(body: str, params: tuple[str, ...] | None) -> tuple[tuple, ...]:
    toks = _normalize_blanks(_tokenize(body, False)[0])
    index = {p: i for i, p in enumerate(params or ())}
    out: list[tuple] = []
    i = 0
    while i < len(toks):
        kind, text, _ = toks[i]
        if kind == "o" and text == "##":
            out.append(("#", "##", None))
        elif kind == "o" and text == "#" and params is not None:
            j = i + 1 if i + 1 < len(toks) and toks[i + 1][0] != "w" else i + 2
            if j < len(toks) and toks[j][0] == "i" and toks[j][1] in index:
                out.append(("S", toks[j][1], index[toks[j][1]]))
                i = j + 1
                continue
            out.append(toks[i])
        elif kind == "i" and toks[i][1] in index:
            out.append(("a", text, index[text]))
        else:
            out.append(toks[i])
        i += 1
    # A parameter next to `##` is pasted unexpanded (C 6.10.3.1).
    for i, tok in enumerate(out):
        if tok[0] == "a":
            before = out[i - 2] if i >= 2 and out[i - 1][0] == "w" else (out[i - 1] if i else None)
            j = i + 2 if i + 1 < len(out) and out[i + 1][0] == "w" else i + 1
            after = out[j] if j < len(out) else None
            if (before is not None and before[0] == "#") or (after is not None and after[0] == "#"):
                out[i] = ("r", tok[1], tok[2])
    return tuple(out)


def _stringify(arg: list[tuple]) -> str:
    parts = []
    for kind, text, _ in arg:
        if kind == "s":
            text = text.replace("\\", "\\\\").replace('"', '\\"')
        parts.append(text)
    return '"' + "".join(parts) + '"'


# --------------------------------------------------------------------------------------------------
# Directive lines (grammars/ppline.lark)


@functools.lru_cache(maxsize=1)
def _ppline_parser() -> Lark:
    return open_grammar("ppline", parser="lalr", lexer="contextual", propagate_positions=True)


@functools.lru_cache(maxsize=1)
def _ppexpr_parser() -> Lark:
    return open_grammar("ppexpr", parser="lalr", lexer="contextual", propagate_positions=True)


_DEFINE_HEAD_RE = re.compile(r"#\s*define\s+([A-Za-z_][A-Za-z0-9_]*)")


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


# --------------------------------------------------------------------------------------------------
# `#if` expressions (grammars/ppexpr.lark)


@dataclass(frozen=True, slots=True)
class _ExprError:
    message: str
    column: int


@functools.lru_cache(maxsize=4096)
def _parse_expr(text: str) -> Tree | Token | _ExprError:
    try:
        return _ppexpr_parser().parse(text)
    except UnexpectedInput as exc:
        if isinstance(exc, UnexpectedCharacters):
            ch = text[exc.pos_in_stream] if exc.pos_in_stream < len(text) else ""
            return _ExprError(f"unexpected character `{ch}`", exc.column)
        if isinstance(exc, (UnexpectedEOF,)) or (
            isinstance(exc, UnexpectedToken) and exc.token.type == "$END"
        ):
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


# --------------------------------------------------------------------------------------------------
# The engine


class _Limit(Exception):
    """Macro expansion went past a bound; unwinds to the top-level expansion."""


@dataclass(slots=True)
class _Cond:
    opener: Span
    parent_active: bool
    taking: bool
    taken: bool
    seen_else: bool = False


class Preprocessor:
    """A C-like preprocessor over :class:`SourceLine` sequences.

    Args:
        defines: Object-like macros defined before the first line (environment and option values).
            Values are taken as they are; ``properties_pp`` turns empty values into ``1``.
        diags: Collector for every problem found (EP125–EP138, EP190–EP198).
        mode: ``"glsl"`` or ``"properties"`` (see the module docstring).
        include: Called for an active ``#include`` with the target (quotes or angle brackets
            removed) and the directive line; returns the lines to splice in, or None when the
            include failed and the callback already reported it.
        max_expansion_depth: Deepest macro nesting allowed before EP133.

    The macro table survives :meth:`process`, so a header can be processed before a program.
    """

    def __init__(
        self,
        defines: Mapping[str, str],
        diags: Diagnostics,
        *,
        mode: str = "glsl",
        include: IncludeFn | None = None,
        max_expansion_depth: int = 64,
    ) -> None:
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, not {mode!r}")
        self.diags = diags
        self.mode = mode
        self.include = include
        self.max_expansion_depth = max_expansion_depth
        self._glsl = mode == "glsl"
        self._macros: dict[str, Macro] = {}
        self._poisoned: set[str] = set()
        self._budget = self._limit = _LINE_BUDGET
        self._run_budget = _RUN_BUDGET
        self._root: str | None = None
        self._line = 0
        self._at_span: Span | None = None
        self._in_if = False
        self._version: str | None = None
        self._reset_run()
        for name, value in defines.items():
            self._define_env(name, value)

    # ----------------------------------------------------------------------------------------- API

    @property
    def macros(self) -> dict[str, Macro]:
        return self._macros

    def process(self, lines: Sequence[SourceLine]) -> PreprocessResult:
        """Preprocess ``lines`` (one file, includes spliced in through the callback).

        Returns:
            The active lines with origins, their expanded text, the macro table at the end, and (in
            glsl mode) the active ``#version``/``#extension`` lines, which are not in ``lines``.
        """
        self._reset_run()
        self._version = None
        self._process(lines, 0)
        for cond in self._conds:
            self.diags.emit(
                "EP194", cond.opener, "Unterminated conditional: no `#endif` before the end of input",
                help="Add the missing `#endif`",
            )
        result = PreprocessResult(
            lines=self._out_lines,
            expanded=self._out_expanded,
            macros=dict(self._macros),
            version=self._out_version,
            extensions=self._out_extensions,
        )
        self._reset_run()
        return result

    def expand(self, text: str) -> str:
        """Expand every macro in ``text`` with the current macro table (comments and strings kept)."""
        return self._expand_text(text, None, False)

    def evaluate(self, expr: str, at: SourceLine) -> int:
        """Evaluate an ``#if`` expression; errors are reported at ``at`` and give 0.

        A floating-point result is returned as its truth value (1 or 0).
        """
        value = self._evaluate(expr, at.span, "if")
        if value is None:
            return 0
        if isinstance(value, float):
            return int(value != 0.0)
        return value

    # ----------------------------------------------------------------------------------- the loop

    def _reset_run(self) -> None:
        self._conds: list[_Cond] = []
        self._on = True
        self._out_lines: list[SourceLine] = []
        self._out_expanded: list[str] = []
        self._out_version: list[SourceLine] = []
        self._out_extensions: list[SourceLine] = []
        self._run_budget = _RUN_BUDGET
        self._run_exhausted = False

    def _process(self, lines: Sequence[SourceLine], depth: int) -> None:
        in_comment = False
        comment_start: SourceLine | None = None
        after_backslash = False
        n = len(lines)
        i = 0
        while i < n:
            line = lines[i]
            text = line.text
            if self._glsl and "\0" in text:
                # Iris strips NULs before preprocessing (JcppProcessor).
                line = SourceLine(text.replace("\0", ""), line.path, line.line)
                text = line.text
            if not in_comment and not after_backslash and text.lstrip().startswith("#"):
                group = [line]
                while _ends_in_backslash(group[-1].text) and i + 1 < n:
                    i += 1
                    group.append(lines[i])
                i += 1
                if self._directive(group, depth):
                    in_comment, comment_start = True, group[0]
                continue
            i += 1
            after_backslash = _ends_in_backslash(text)
            if self._on:
                expanded = self._expand_text(text, line, in_comment)
                if self._glsl:
                    self._out_lines.append(line)
                else:
                    if expanded != text:
                        line = SourceLine(expanded, line.path, line.line)
                    self._out_lines.append(line)
                self._out_expanded.append(expanded)
            now = _comment_after(text, in_comment)
            if now and not in_comment:
                comment_start = line
            in_comment = now
        if in_comment and comment_start is not None:
            self.diags.emit(
                "EP138", comment_start.span, "Unterminated block comment: `/*` is never closed",
                help="Close the comment with `*/`",
            )

    def _emit_kept(self, group: list[SourceLine]) -> None:
        for line in group:
            self._out_lines.append(line)
            self._out_expanded.append(line.text)

    def _directive(self, group: list[SourceLine], depth: int) -> bool:
        """Handle one (possibly continued) directive; return whether a block comment stays open."""
        if len(group) == 1:
            joined = group[0].text
        else:
            joined = "".join(line.text[:-1] for line in group[:-1]) + group[-1].text
        toks, open_comment = _tokenize(joined, False)
        if any(tok[0] == "c" for tok in toks):
            joined = "".join(" " if kind == "c" else text for kind, text, _ in toks)
        clean = joined.strip()
        word_match = _WORD_RE.match(clean)
        word = word_match.group(1) or ""
        span = _directive_span(group)
        if word in _CONDITIONALS:
            self._conditional(word, clean, clean[word_match.end():].strip(), span)
            return open_comment
        if not self._on:
            return open_comment
        handler = _HANDLERS.get(word)
        if (
            handler is None
            or (not word and clean[1:].strip())  # `#` followed by something that is not a word
            or (not self._glsl and word in ("version", "extension"))
        ):
            self._unknown_directive(word, clean, span)
        else:
            handler(self, group, clean, clean[word_match.end():].strip(), span, depth)
        return open_comment

    # ---------------------------------------------------------------------------- conditionals

    def _set_on(self) -> None:
        self._on = not self._conds or self._conds[-1].taking

    def _conditional(self, word: str, clean: str, rest: str, span: Span) -> None:
        if word in ("if", "ifdef", "ifndef"):
            parent = self._on
            value = False
            if parent:
                value = self._eval_if(rest, span) if word == "if" else self._eval_ifdef(word, clean, span)
            self._conds.append(_Cond(span, parent, parent and value, parent and value))
            self._set_on()
            return
        if not self._conds:
            self.diags.emit(
                "EP193", span, f"`#{word}` without a matching `#if`",
                help=f"Remove the `#{word}` or add the `#if` it belongs to",
            )
            return
        cond = self._conds[-1]
        if word == "endif":
            if rest and cond.parent_active:
                self._extra_tokens(word, rest, span)
            self._conds.pop()
            self._set_on()
            return
        if cond.seen_else:
            self.diags.emit(
                "EP195", span, f"`#{word}` after `#else`",
                help="Move this branch before the `#else`",
                notes=[f"The `#else` belongs to the conditional opened at {cond.opener}"],
            )
            cond.taking = False
            self._set_on()
            return
        if word == "else":
            if rest and cond.parent_active:
                self._extra_tokens(word, rest, span)
            cond.seen_else = True
            cond.taking = cond.parent_active and not cond.taken
            cond.taken = True
        else:  # elif: evaluated only when no earlier branch was taken
            cond.taking = False
            if cond.parent_active and not cond.taken:
                cond.taking = self._eval_if(rest, span, "elif")
                cond.taken = cond.taking
        self._set_on()

    def _eval_if(self, expr: str, span: Span, word: str = "if") -> bool:
        if not expr:
            self.diags.emit("EP191", span, f"Missing expression after `#{word}`", help="Write a condition")
            return False
        value = self._evaluate(expr, span, word)
        return bool(value) if value is not None else False

    def _eval_ifdef(self, word: str, clean: str, span: Span) -> bool:
        parsed = parse_directive(clean)
        if parsed.error is not None or parsed.name is None:
            self.diags.emit(
                "EP137",
                _column_span(span, parsed.error_column),
                parsed.error or f"Missing macro name after `#{word}`",
                help="Write one macro name after the directive",
            )
            return False
        if parsed.body:
            self._extra_tokens(word, parsed.body, span)
        defined = self._is_defined(parsed.name)
        return defined if word == "ifdef" else not defined

    def _extra_tokens(self, word: str, rest: str, span: Span) -> None:
        self.diags.emit(
            "EP129", span, f"Extra text after `#{word}` is ignored: `{rest}`",
            help="Remove the text or turn it into a comment",
        )

    # -------------------------------------------------------------------------- other directives

    def _do_define(self, group, clean, rest, span, depth) -> None:
        parsed = parse_directive(clean)
        if self._glsl:
            self._emit_kept(group)
        if parsed.error is not None:
            where = _column_span(span, parsed.error_column)
            if parsed.missing_space:
                self.diags.emit(
                    "EP135", where, parsed.error, help=f"Put a space between `{parsed.name}` and its value",
                )
            else:
                self.diags.emit(
                    "EP125", where, parsed.error,
                    help="Write `#define NAME value` or `#define NAME(a, b) value`",
                )
                return
        if parsed.name is None:
            return
        tokens = _body_tokens(parsed.body, parsed.params)
        if tokens and (tokens[0][0] == "#" or tokens[-1][0] == "#"):
            self.diags.emit(
                "EP125", span, f"`##` cannot start or end the body of macro `{parsed.name}`",
                help="Put a token on both sides of `##`",
            )
            return
        self._check_reserved(parsed.name, span, "define")
        macro = Macro(parsed.name, parsed.params, parsed.body, group[0], tokens)
        old = self._macros.get(parsed.name)
        if old is not None and (old.params != macro.params or _spelling(old) != _spelling(macro)):
            where = f"at {old.origin.span}" if old.origin else "in the environment defines"
            self.diags.emit(
                "EP126", span, f"Macro `{parsed.name}` redefined with a different value",
                help=f"Add `#undef {parsed.name}` before redefining it",
                notes=[f"The previous definition is {where}"],
            )
        self._macros[parsed.name] = macro

    def _do_undef(self, group, clean, rest, span, depth) -> None:
        parsed = parse_directive(clean)
        if self._glsl:
            self._emit_kept(group)
        if parsed.error is not None or parsed.name is None:
            self.diags.emit(
                "EP137",
                _column_span(span, parsed.error_column),
                parsed.error or "Missing macro name after `#undef`",
                help="Write one macro name after `#undef`",
            )
            return
        if parsed.body:
            self._extra_tokens("undef", parsed.body, span)
        self._check_reserved(parsed.name, span, "undef")
        self._macros.pop(parsed.name, None)
        self._poisoned.discard(parsed.name)

    def _do_include(self, group, clean, rest, span, depth) -> None:
        target = rest
        if len(target) >= 2 and (target[0], target[-1]) in (('"', '"'), ("<", ">")):
            target = target[1:-1].strip()
        if not target:
            self.diags.emit(
                "EP137", span, "`#include` needs a file name", help='Write `#include "path/to/file.glsl"`'
            )
            return
        if self.include is None:
            self.diags.emit(
                "EP131", span, f"`#include \"{target}\"` cannot be followed here and is dropped",
                help="Move the shared text into the file itself",
            )
            return
        if depth >= _MAX_INCLUDE_DEPTH:
            self.diags.emit(
                "EP132", span, f"Includes nested deeper than {_MAX_INCLUDE_DEPTH} levels",
                help="Check for an include cycle",
            )
            return
        included = self.include(target, group[0])
        if included is not None:
            self._process(included, depth + 1)

    def _do_version(self, group, clean, rest, span, depth) -> None:
        if self._out_version:
            self.diags.emit(
                "EP136", span, "More than one active `#version` line",
                help="Keep one `#version` line per program",
                notes=[f"The first one is at {self._out_version[0].span}"],
            )
        else:
            number = re.match(r"\d+", rest)
            self._version = number.group() if number else None
        self._out_version.extend(group)

    def _do_extension(self, group, clean, rest, span, depth) -> None:
        self._out_extensions.extend(group)

    def _do_pragma(self, group, clean, rest, span, depth) -> None:
        self._emit_kept(group)

    def _do_line(self, group, clean, rest, span, depth) -> None:
        self.diags.emit(
            "EP130", span, "`#line` is dropped: it would break the source map",
            help="Remove the `#line` directive",
        )

    def _do_error(self, group, clean, rest, span, depth) -> None:
        message = f"`#error` directive: {rest}" if rest else "`#error` directive reached"
        self.diags.emit("EP190", span, message)

    def _do_warning(self, group, clean, rest, span, depth) -> None:
        message = f"`#warning` directive: {rest}" if rest else "`#warning` directive reached"
        self.diags.emit("EP197", span, message)

    def _do_null(self, group, clean, rest, span, depth) -> None:
        pass  # `#` alone is the null directive: allowed and meaningless

    def _unknown_directive(self, word: str, clean: str, span: Span) -> None:
        if not word:
            self.diags.emit(
                "EP128", span, f"Invalid preprocessor directive `{clean[:40]}`",
                help="Start the line with a directive word after `#`",
            )
            return
        known = [w for w in KNOWN_DIRECTIVES if self._glsl or w not in ("version", "extension")]
        close = difflib.get_close_matches(word, known, n=1)
        self.diags.emit(
            "EP128", span, f"Unknown preprocessor directive `#{word}`; the line is dropped",
            help=f"Use `#{close[0]}`, the closest directive" if close else "Make the line a comment",
        )

    # ------------------------------------------------------------------------------ macro table

    def _define_env(self, name: str, value: str) -> None:
        if not _NAME_RE.match(name):
            self.diags.emit(
                "EP125", None, f"Invalid macro name `{name}` in the defines", help="Use a C identifier"
            )
            return
        value = str(value)
        tokens = _body_tokens(value, None)
        self._macros[name] = Macro(name, None, value, None, tokens)

    def _check_reserved(self, name: str, span: Span, verb: str) -> None:
        if name == "defined":
            self.diags.emit(
                "EP127", span, f"`defined` cannot be used with `#{verb}`", help="Pick another name"
            )
        elif self._glsl and (name in _GLSL_BUILTINS or name.startswith("GL_")):
            self.diags.emit(
                "EP127", span, f"Macro name `{name}` is reserved by GLSL",
                help="Pick a name without the `GL_` prefix or double underscores",
            )

    def _is_defined(self, name: str) -> bool:
        return name in self._macros or (self._glsl and name in _GLSL_BUILTINS)

    def _builtin(self, name: str) -> str | None:
        if name == "__LINE__":
            return str(self._line)
        if name == "__FILE__":
            return "0"
        if name == "__VERSION__":
            return self._version or "110"
        return None

    # ----------------------------------------------------------------------------- expansion

    def _might_expand(self, text: str) -> bool:
        macros = self._macros
        for ident in _IDENT_RE.findall(text):
            if ident in macros or (self._glsl and ident in _GLSL_BUILTINS):
                return True
        return False

    def _expand_text(self, text: str, at: SourceLine | None, in_comment: bool) -> str:
        if not self._might_expand(text):
            return text
        toks, _ = _tokenize(text, in_comment)
        self._line = at.line if at is not None else 0
        out = self._expand_top(list(toks), at.span if at is not None else None)
        return text if out is None else "".join(tok[1] for tok in out)

    def _expand_top(self, toks: list[tuple], span: Span | None) -> list[tuple] | None:
        """Expand a token list; on hitting a bound report EP133 and return None."""
        if self._run_budget <= 0:
            if not self._run_exhausted:
                self._run_exhausted = True
                self.diags.emit(
                    "EP133", span, f"Macro expansion stopped: more than {_RUN_BUDGET} tokens in this run",
                    help="Check the macros for exponential growth",
                )
            return None
        # Long lines get proportionally more room; exponential growth still hits the bound.
        start = self._budget = min(max(_LINE_BUDGET, 8 * len(toks)), self._run_budget)
        self._limit = start
        self._root = None
        self._at_span = span
        try:
            out = self._expand(toks, 0)
        except _Limit as limit:
            self._run_budget -= start - self._budget
            culprit = self._root
            if culprit:
                self._poisoned.add(culprit)
            what = f"of `{culprit}` " if culprit else ""
            self.diags.emit(
                "EP133", span, f"Macro expansion {what}stopped: {limit}",
                help="Check the macro for runaway recursion or exponential growth",
            )
            return None
        finally:
            self._at_span = None
        self._run_budget -= start - self._budget
        return out

    def _charge(self, count: int) -> None:
        self._budget -= count
        if self._budget < 0:
            raise _Limit(f"more than {self._limit} tokens produced")

    def _expand(self, toks: list[tuple], depth: int) -> list[tuple]:
        if depth > self.max_expansion_depth:
            raise _Limit(f"nesting deeper than {self.max_expansion_depth} levels")
        macros = self._macros
        out: list[tuple] = []
        stack = toks[::-1]
        while stack:
            tok = stack.pop()
            if tok[0] != "i":
                out.append(tok)
                continue
            name, hide = tok[1], tok[2]
            if hide is not None and name in hide:
                out.append(tok)
                continue
            if name == "defined" and self._in_if:
                # The operand of `defined` is never expanded, also when `defined` itself came out of
                # a macro (as gcc allows): paint it with its own name.
                out.append(tok)
                j = len(stack) - 1
                while j >= 0 and stack[j][0] in ("w", "c"):
                    j -= 1
                if j >= 0 and stack[j][1] == "(":
                    j -= 1
                    while j >= 0 and stack[j][0] in ("w", "c"):
                        j -= 1
                if j >= 0 and stack[j][0] == "i":
                    stack[j] = ("i", stack[j][1], _hide_add(stack[j][2], stack[j][1]))
                continue
            macro = macros.get(name)
            if macro is None or name in self._poisoned:
                value = self._builtin(name) if macro is None and self._glsl else None
                out.append(("n", value, None) if value is not None else tok)
                continue
            if depth == 0 and hide is None:
                self._root = name
            if macro.params is None:
                hs = _hide_add(hide, name)
                if len(hs) > self.max_expansion_depth:
                    raise _Limit(f"nesting deeper than {self.max_expansion_depth} levels")
                repl = self._substitute(macro, (), hs, depth)
            else:
                j = len(stack) - 1
                while j >= 0 and stack[j][0] in ("w", "c"):
                    j -= 1
                if j < 0 or stack[j][0] != "o" or stack[j][1] != "(":
                    out.append(tok)  # a function-like macro name without `(` is just a name
                    continue
                collected, scanned = _collect_args(stack, j)
                # Scanning counts against the budget: a line of many unclosed calls would
                # otherwise rescan its tail once per call.
                self._charge(scanned)
                if collected is None:
                    out.append(tok)  # `)` not on this line: leave it to the driver
                    continue
                args, end = collected
                rparen = stack[end]
                if len(args) == 1 and not args[0] and not macro.params:
                    args = []
                if len(args) != len(macro.params):
                    count = len(macro.params)
                    self.diags.emit(
                        "EP134", self._at_span,
                        f"Macro `{name}` takes {count} argument{'s' if count != 1 else ''}, "
                        f"{len(args)} given",
                        help=f"Call it as `{name}({', '.join(macro.params)})`",
                    )
                    out.append(tok)
                    continue
                del stack[end:]
                shared = hide & rparen[2] if hide is not None and rparen[2] is not None else None
                hs = _hide_add(shared, name)
                if len(hs) > self.max_expansion_depth:
                    raise _Limit(f"nesting deeper than {self.max_expansion_depth} levels")
                repl = self._substitute(macro, args, hs, depth)
            stack.extend(reversed(repl))
        return out

    def _substitute(self, macro: Macro, args, hs: frozenset, depth: int) -> list[tuple]:
        body = macro.tokens
        out: list[tuple] = []
        expanded: dict[int, list[tuple]] = {}
        pastes = False
        for tok in body:
            kind = tok[0]
            if kind == "a":
                idx = tok[2]
                if idx not in expanded:
                    expanded[idx] = self._expand(list(args[idx]), depth + 1)
                self._charge(len(expanded[idx]))
                out.extend(expanded[idx])
            elif kind == "r":
                self._charge(len(args[tok[2]]))
                out.extend(args[tok[2]] or (_PLACEMARKER,))
            elif kind == "S":
                out.append(("s", _stringify(args[tok[2]]), None))
            else:
                pastes = pastes or kind == "#"
                out.append(tok)
        self._charge(len(body))
        if pastes:
            out = _paste(out)
        result = []
        for kind, text, extra in out:
            if kind == "p":
                continue
            if kind == "i":
                result.append((kind, text, hs if extra is None else extra | hs))
            else:
                result.append((kind, text, None))
        return result

    def _evaluate(self, expr: str, span: Span, word: str) -> int | float | None:
        """Expand and evaluate an `#if`/`#elif` expression; None after a reported error."""
        toks = list(_tokenize(expr, False)[0])
        self._line = span.line
        self._in_if = True
        try:
            out = self._expand_top(toks, span)
        finally:
            self._in_if = False
        if out is None:
            return None
        text = "".join(" " if kind == "c" else t for kind, t, _ in out).strip()
        notes = [f"After macro expansion: `{text}`"] if text != expr.strip() else []
        parsed = _parse_expr(text)
        if isinstance(parsed, _ExprError):
            self.diags.emit(
                "EP191", span, f"Invalid `#{word}` expression: {parsed.message}",
                help="Write a C integer expression", notes=notes,
            )
            return None
        evaluator = _Evaluator(self._is_defined)
        try:
            value = evaluator.eval(parsed)
        except _EvalError as err:
            self.diags.emit(err.code, span, err.message, notes=notes)
            return None
        except RecursionError:
            self.diags.emit("EP191", span, f"Invalid `#{word}` expression: nested too deeply")
            return None
        if evaluator.first_float is not None:
            self.diags.emit(
                "EP196", span, f"Floating-point value `{evaluator.first_float}` in `#{word}`",
                help="Compare integers (for example `MC_RENDER_QUALITY` scaled by 100)",
                notes=[
                    "C and Iris's preprocessor reject floats in `#if`; enigma-pack compares them as floats",
                    *notes,
                ],
            )
        if evaluator.shift_warning is not None:
            self.diags.emit("EP198", span, evaluator.shift_warning, help="Shift by 0 to 63 bits")
        return value


_HANDLERS: dict[str, Callable] = {
    "define": Preprocessor._do_define,
    "undef": Preprocessor._do_undef,
    "include": Preprocessor._do_include,
    "version": Preprocessor._do_version,
    "extension": Preprocessor._do_extension,
    "pragma": Preprocessor._do_pragma,
    "line": Preprocessor._do_line,
    "error": Preprocessor._do_error,
    "warning": Preprocessor._do_warning,
    "": Preprocessor._do_null,
}


# --------------------------------------------------------------------------------------------------
# Helpers


def _ends_in_backslash(text: str) -> bool:
    return text.endswith("\\")


def _directive_span(group: list[SourceLine]) -> Span:
    first, last = group[0], group[-1]
    column = len(first.text) - len(first.text.lstrip()) + 1
    return Span(first.path, first.line, column, last.line, len(last.text) + 1)


def _column_span(span: Span, column: int | None) -> Span:
    """The directive's span, starting at ``column`` of its (trimmed) text when known."""
    if column is None:
        return span
    return Span(span.path, span.line, span.column + column - 1, span.end_line, span.end_column)


def _spelling(macro: Macro) -> tuple[str, ...]:
    return tuple(tok[1] for tok in macro.tokens)


def _collect_args(stack: list[tuple], lparen: int) -> tuple[tuple[list[list[tuple]], int] | None, int]:
    """Read a parenthesised argument list off the reversed token ``stack``.

    Returns the arguments (blank-normalized, in order) and the stack index of the closing ``)``,
    or None when the line ends first; and the number of tokens looked at.
    """
    args: list[list[tuple]] = []
    current: list[tuple] = []
    level = 0
    k = lparen - 1
    while k >= 0:
        tok = stack[k]
        if tok[0] == "o":
            text = tok[1]
            if text == "(":
                level += 1
            elif text == ")":
                if level == 0:
                    args.append(_normalize_blanks(current))
                    return (args, k), lparen - k
                level -= 1
            elif text == "," and level == 0:
                args.append(_normalize_blanks(current))
                current = []
                k -= 1
                continue
        current.append(tok)
        k -= 1
    return None, lparen


def _paste(toks: list[tuple]) -> list[tuple]:
    """Apply the `##` operators of a substituted body."""
    out: list[tuple] = []
    i = 0
    n = len(toks)
    while i < n:
        tok = toks[i]
        if tok[0] != "#":
            out.append(tok)
            i += 1
            continue
        while out and out[-1][0] == "w":
            out.pop()
        left = out.pop() if out else _PLACEMARKER
        i += 1
        while i < n and toks[i][0] == "w":
            i += 1
        right = toks[i] if i < n else _PLACEMARKER
        i += 1
        if left[0] == "p":
            out.append(right)
        elif right[0] == "p":
            out.append(left)
        else:
            pasted, _ = _tokenize(left[1] + right[1], False)
            if len(pasted) == 1:
                out.append(pasted[0])
            else:  # not one valid token: keep both, as the text would read
                out.extend((left, right))
    return out
