"""The macro table of one preprocessor and the expander that applies it to token lists.

Expansion follows the C rules: arguments are fully expanded before substitution (except operands of
``#`` and ``##``), the result is rescanned together with the rest of the line, and each token carries
the set of macro names that produced it (a "hide set"), so a macro never expands inside its own
expansion. Work is bounded (nesting depth, tokens per line, tokens per run): past a bound the
expansion reports EP133 and the text stays unexpanded.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

from ...core.diagnostics import Diagnostics, Span
from ...parse.ast import SourceLine
from .tokens import (
    _IDENT_RE,
    _NAME_RE,
    _PLACEMARKER,
    _body_tokens,
    _hide_add,
    _normalize_blanks,
    _stringify,
    _tokenize,
)

# Predefined by every GLSL compiler (GLSL spec §3.4); values come from the current line/version.
_GLSL_BUILTINS = frozenset(("__LINE__", "__FILE__", "__VERSION__"))
# Tokens one line (or one `#if`) may produce (at least; long lines get 8 per input token), and tokens
# one `process` run may produce in total.
_LINE_BUDGET = 100_000
_RUN_BUDGET = 5_000_000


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


@functools.lru_cache(maxsize=4096)
def _env_macro(name: str, value: str) -> Macro:
    """An environment define's macro: the same object for every preprocessor that gets it (every
    stage of a build), so comparing macro states (``subtrees.py``) is mostly an identity check."""
    return Macro(name, None, value, None, _body_tokens(value, None))


class _Limit(Exception):
    """Macro expansion went past a bound; unwinds to the top-level expansion."""


class MacroTable:
    """The macros in effect and the bounded expander over them.

    Args:
        diags: Collector for expansion problems (EP125, EP127, EP133, EP134).
        glsl: Whether the GLSL builtins (``__LINE__``, ``__FILE__``, ``__VERSION__``) are predefined
            and ``GL_`` names reserved.
        max_expansion_depth: Deepest macro nesting allowed before EP133.

    Attributes:
        macros: Name -> definition.
        version: The number of the active ``#version`` line (``__VERSION__``), None before one.
        line: The line being expanded (``__LINE__``).
    """

    __slots__ = (
        "diags", "glsl", "max_expansion_depth", "macros", "version", "line",
        "_poisoned", "_in_if", "_budget", "_limit", "_run_budget", "_run_exhausted", "_root", "_at_span",
        "demand",
    )

    def __init__(self, diags: Diagnostics, *, glsl: bool, max_expansion_depth: int) -> None:
        self.diags = diags
        self.glsl = glsl
        self.max_expansion_depth = max_expansion_depth
        self.macros: dict[str, Macro] = {}
        self.version: str | None = None
        self.line = 0
        self._poisoned: set[str] = set()  # macros whose expansion hit a bound: left unexpanded
        self._in_if = False
        self._budget = self._limit = _LINE_BUDGET
        self._run_budget = _RUN_BUDGET
        self._run_exhausted = False
        self._root: str | None = None
        self._at_span: Span | None = None
        #: The most any expansion so far wanted beyond the run budget left (a line's budget is
        #: clipped when this is > 0): the subtree memo (``subtrees.py``) reads it.
        self.demand = -(1 << 62)

    def new_run(self) -> None:
        """Start a fresh per-run token budget."""
        self._run_budget = _RUN_BUDGET
        self._run_exhausted = False

    # ------------------------------------------------------------------------------ definitions

    def define_env(self, name: str, value: str) -> None:
        if not _NAME_RE.match(name):
            self.diags.emit(
                "EP125", None, f"Invalid macro name `{name}` in the defines", help="Use a C identifier"
            )
            return
        self.macros[name] = _env_macro(name, str(value))

    def undefine(self, name: str) -> None:
        self.macros.pop(name, None)
        self._poisoned.discard(name)

    def check_reserved(self, name: str, span: Span, verb: str) -> None:
        if name == "defined":
            self.diags.emit(
                "EP127", span, f"`defined` cannot be used with `#{verb}`", help="Pick another name"
            )
        elif self.glsl and (name in _GLSL_BUILTINS or name.startswith("GL_")):
            self.diags.emit(
                "EP127", span, f"Macro name `{name}` is reserved by GLSL",
                help="Pick a name without the `GL_` prefix or double underscores",
            )

    def is_defined(self, name: str) -> bool:
        return name in self.macros or (self.glsl and name in _GLSL_BUILTINS)

    def _builtin(self, name: str) -> str | None:
        if name == "__LINE__":
            return str(self.line)
        if name == "__FILE__":
            return "0"
        if name == "__VERSION__":
            return self.version or "110"
        return None

    # ----------------------------------------------------------------------------- expansion

    def _might_expand(self, idents) -> bool:
        """Whether any of ``idents`` names a macro (or, in GLSL, a built-in like ``__LINE__``)."""
        macros = self.macros
        for ident in idents:
            if ident in macros or (self.glsl and ident in _GLSL_BUILTINS):
                return True
        return False

    def expand_line(self, text: str, idents: tuple[str, ...], at: SourceLine | None, in_comment: bool) -> str:
        """:meth:`expand_text` for a line whose identifiers ``idents`` are known (a scanned line)."""
        if not self._might_expand(idents):
            return text
        toks, _ = _tokenize(text, in_comment)
        self.line = at.line if at is not None else 0
        out = self._expand_top(list(toks), at.span if at is not None else None)
        return text if out is None else "".join(tok[1] for tok in out)

    def expand_text(self, text: str, at: SourceLine | None, in_comment: bool) -> str:
        """``text`` with every macro expanded (comments and strings kept); unchanged past a bound."""
        return self.expand_line(text, _IDENT_RE.findall(text), at, in_comment)

    def expand_condition(self, toks: list[tuple], span: Span) -> list[tuple] | None:
        """Expand the tokens of an `#if`/`#elif` expression (``defined X`` operands stay as written)."""
        self.line = span.line
        self._in_if = True
        try:
            return self._expand_top(toks, span)
        finally:
            self._in_if = False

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
        want = max(_LINE_BUDGET, 8 * len(toks))
        if want - self._run_budget > self.demand:
            self.demand = want - self._run_budget
        start = self._budget = min(want, self._run_budget)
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
        macros = self.macros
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
                value = self._builtin(name) if macro is None and self.glsl else None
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
