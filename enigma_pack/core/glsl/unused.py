"""Turn a flattened GLSL source into the same source with unused top-level functions blanked out.

Iris removes every function that ``main`` cannot reach before it compiles a program ("Removing
unused function X" in its log), so real packs keep helpers that name uniforms or functions a program
never declares. A driver compiling the flattened text as it is would reject those helpers; this pass
does what Iris does, on text, with a cursor scan instead of a GLSL parse.

The scan masks comments and preprocessor lines, then walks the structural characters ``{ } ( ) ;``
at brace depth 0. A function definition is a ``{`` right after a ``)`` whose ``(`` follows
``type name``; a prototype is the same head ended by ``;``. Struct and interface blocks (``{`` after a
name), array initialisers (``{`` after ``=``) and layout qualifiers (no ``type name`` before the
``(``) never match. Blanking keeps the line count, and keeps every preprocessor line (``#line``
markers, ``#define``) even inside a removed body, so the source map and the macro table stay right.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

__all__ = ["MaskedSource", "mask_line", "mask_source", "remove_unused_functions"]

_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_STRUCTURE_RE = re.compile(r"[{}();]")
_HEAD_TOKEN_RE = re.compile(r"[A-Za-z_]\w*|\S")
_DEFINE_RE = re.compile(r"\s*#\s*define\s+([A-Za-z_]\w*)(\([^)]*\))?")
# _DEFINE_RE at the start of each line of a text, with the rest of the line as the body.
_DEFINE_LINES_RE = re.compile(r"^[^\S\n]*#[^\S\n]*define[^\S\n]+([A-Za-z_]\w*)(\([^)\n]*\))?(.*)$", re.M)
_PASTE_RE = re.compile(r"(?<!\w)(\w*)\s*##\s*(\w*)")
# Qualifiers that may stand before a function's return type; a definition's blanked range starts at
# the first of them so nothing of an unrelated earlier construct is swallowed.
_RETURN_QUALIFIERS = frozenset(("highp", "mediump", "lowp", "precise", "const", "inline"))
_WHITESPACE = " \t\r\n\f\v"


@dataclass(frozen=True)
class MaskedSource:
    """Source lines with comments and preprocessor lines replaced by spaces (same lengths).

    ``directive[i]`` tells whether line ``i`` belongs to a preprocessor directive (continuations
    included); ``text`` is the masked lines joined by newlines; ``groups`` holds each directive's
    lines with only their comments masked, in order (what :attr:`defines` is read from, on first
    use: most users of a mask never ask).
    """

    lines: tuple[str, ...]
    directive: tuple[bool, ...]
    text: str
    groups: tuple[tuple[str, ...], ...]

    @cached_property
    def defines(self) -> tuple[tuple[str, str, str], ...]:
        """Each ``#define`` in order: (name, parameter list with its parentheses or "", body)."""
        found = _defines_one_scan(self.groups)
        return found if found is not None else _defines_by_group(self.groups)

    @cached_property
    def pasted(self) -> frozenset[str]:
        """The literal fragments next to a ``##`` in a ``#define`` body (parameters and numbers left out)."""
        found: set[str] = set()
        for _, params, body in self.defines:
            if "##" in body:
                names = set(_IDENT_RE.findall(params))
                for left, right in _PASTE_RE.findall(body):
                    found.update(f for f in (left, right) if f and f not in names and not f.isdigit())
        return frozenset(found)

    @cached_property
    def macros(self) -> dict[str, frozenset[str]]:
        """Every ``#define``d name -> the identifiers of its last body."""
        return {name: frozenset(_IDENT_RE.findall(body)) for name, body in self._last_bodies().items()}

    def macro_names(self) -> set[str]:
        """Every ``#define``d name and every identifier in the last body of each (one scan)."""
        last = self._last_bodies()
        names = set(last)
        names.update(_IDENT_RE.findall(" ".join(last.values())))
        return names

    def _last_bodies(self) -> dict[str, str]:
        return {name: body for name, _, body in self.defines}


def _defines_by_group(groups: Sequence[Sequence[str]]) -> tuple[tuple[str, str, str], ...]:
    """The ``#define`` of each directive (its comment-masked lines) that is one, in order."""
    out: list[tuple[str, str, str]] = []
    for group in groups:
        if any("define" in line for line in group):
            joined = " ".join(line.rstrip("\r").removesuffix("\\") for line in group)
            m = _DEFINE_RE.match(joined)
            if m is not None:
                out.append((m.group(1), m.group(2) or "", joined[m.end():]))
    return tuple(out)


def _defines_one_scan(groups: Sequence[Sequence[str]]) -> tuple[tuple[str, str, str], ...] | None:
    """:func:`_defines_by_group` in one regex scan, where every directive is one line with nothing
    to strip (no continuation, no carriage return); None where that does not hold."""
    if not groups or any(len(g) != 1 for g in groups) or groups[-1][0].endswith("\\"):
        return None
    joined = "\n".join(g[0] for g in groups)
    if "\r" in joined:
        return None
    return tuple(_DEFINE_LINES_RE.findall(joined))


def mask_line(text: str, in_comment: bool) -> tuple[str, bool]:
    """Blank the comments of one line; returns the masked line and whether a ``/*`` stays open.

    Examples:
        >>> mask_line("a /* b */ c // d", False)
        ('a         c     ', False)
        >>> mask_line("x */ y /* z", True)
        ('     y     ', True)
    """
    if not in_comment and "/" not in text:
        return text, False
    pieces: list[str] = []
    i, n = 0, len(text)
    while i < n:
        if in_comment:
            j = text.find("*/", i)
            if j < 0:
                pieces.append(" " * (n - i))
                break
            pieces.append(" " * (j + 2 - i))
            i = j + 2
            in_comment = False
            continue
        j = text.find("/", i)
        while 0 <= j < n - 1 and text[j + 1] not in "/*":
            j = text.find("/", j + 1)
        if j < 0 or j >= n - 1:
            pieces.append(text[i:])
            break
        pieces.append(text[i:j])
        if text[j + 1] == "/":
            pieces.append(" " * (n - j))
            break
        pieces.append("  ")
        i = j + 2
        in_comment = True
    return "".join(pieces), in_comment


def mask_source(lines: Sequence[str]) -> MaskedSource:
    """Mask comments and preprocessor lines of ``lines``, and collect ``#define`` bodies.

    A line is a directive when its first non-blank character is ``#`` and no block comment is open
    at its start (the rule our preprocessor uses); a trailing backslash continues it. The
    ``#define`` lines are only kept here and read when :attr:`MaskedSource.defines` is first asked
    for: a large pack's flattened stages are a third ``#define`` lines, and most masks (the compat
    rewrite's, the lint rules') never look at them.

    Examples:
        >>> m = mask_source(["#define F(x) get_##x + helper(x)", "float a; // c"])
        >>> m.lines, m.directive
        (('                                ', 'float a;     '), (True, False))
        >>> sorted(m.macros["F"]), sorted(m.pasted)
        (['get_', 'helper', 'x'], ['get_'])
    """
    out: list[str] = []
    directive: list[bool] = []
    groups: list[tuple[str, ...]] = []
    in_comment = False
    continuing = False
    group: list[str] = []
    for text in lines:
        started_in_comment = in_comment
        masked, in_comment = mask_line(text, in_comment)
        if continuing or (not started_in_comment and masked.lstrip().startswith("#")):
            out.append(" " * len(text))
            directive.append(True)
            group.append(masked)
            continuing = text.rstrip("\r").endswith("\\")
            if not continuing:
                groups.append(tuple(group))
                group = []
        else:
            out.append(masked)
            directive.append(False)
    if group:
        groups.append(tuple(group))
    return MaskedSource(tuple(out), tuple(directive), "\n".join(out), tuple(groups))


@dataclass(frozen=True, slots=True)
class _Function:
    name: str
    start: int  # offset of the first character of the qualifiers/return type
    body: int  # offset of the `{` (or of the `;` for a prototype)
    end: int  # offset just past the closing `}` (or the `;`)
    subroutine: bool


class _Unbalanced(Exception):
    """The braces or parentheses do not pair up; the source is left untouched."""


def _prev_nonspace(text: str, pos: int) -> int:
    """Index of the last non-blank character before ``pos`` (-1 if none)."""
    i = pos - 1
    while i >= 0 and text[i] in _WHITESPACE:
        i -= 1
    return i


def _head(text: str, stmt_start: int, open_paren: int) -> tuple[str, int, bool] | None:
    """Read ``[qualifiers] type name`` before a ``(``; returns (name, start offset, subroutine).

    Examples:
        >>> _head("  vec3 foo ", 0, 11)
        ('foo', 2, False)
        >>> _head("const vec3 x = vec3", 0, 19) is None  # a global initialiser
        True
        >>> _head("layout", 0, 6) is None  # a layout qualifier
        True
    """
    toks = [(m.group(), m.start()) for m in _HEAD_TOKEN_RE.finditer(text, stmt_start, open_paren)]
    if len(toks) < 2 or not _IDENT_RE.fullmatch(toks[-1][0]):
        return None
    words = [t for t, _ in toks]
    if "=" in words:
        return None
    i = len(toks) - 2
    # An array return type: `float[3] name(`.
    while i >= 0 and toks[i][0] == "]":
        depth = 0
        while i >= 0:
            if toks[i][0] == "]":
                depth += 1
            elif toks[i][0] == "[":
                depth -= 1
                if depth == 0:
                    break
            i -= 1
        i -= 1
    if i < 0 or not _IDENT_RE.fullmatch(toks[i][0]):
        return None
    first = i
    while first > 0 and toks[first - 1][0] in _RETURN_QUALIFIERS:
        first -= 1
    subroutine = "subroutine" in words[:first]
    if subroutine:
        first = words.index("subroutine")
    return toks[-1][0], toks[first][1], subroutine


def _find_functions(text: str) -> list[_Function]:
    """Every top-level definition and prototype of the masked ``text``, in source order."""
    found: list[_Function] = []
    depth = 0
    parens: list[int] = []
    stmt_start = 0
    group: tuple[int, int] | None = None  # last depth-0 (...) of the current statement
    pending: tuple[str, int, int, bool] | None = None  # a definition whose body is open
    for m in _STRUCTURE_RE.finditer(text):
        c = m.group()
        p = m.start()
        if c == "(":
            parens.append(p)
        elif c == ")":
            if not parens:
                raise _Unbalanced
            o = parens.pop()
            if depth == 0 and not parens:
                group = (o, p)
        elif c == "{":
            if depth == 0:
                if parens:
                    raise _Unbalanced
                if group is not None and _prev_nonspace(text, p) == group[1]:
                    head = _head(text, stmt_start, group[0])
                    if head is not None:
                        pending = (head[0], head[1], p, head[2])
            depth += 1
        elif c == "}":
            depth -= 1
            if depth < 0 or parens:
                raise _Unbalanced
            if depth == 0 and pending is not None:
                name, start, body, sub = pending
                found.append(_Function(name, start, body, p + 1, sub))
                pending = None
                stmt_start, group = p + 1, None
        elif depth == 0 and not parens:  # `;` ending a top-level statement
            if group is not None and _prev_nonspace(text, p) == group[1]:
                head = _head(text, stmt_start, group[0])
                if head is not None:
                    found.append(_Function(head[0], head[1], p, p + 1, head[2]))
            stmt_start, group = p + 1, None
    if depth != 0 or parens:
        raise _Unbalanced
    return found


def remove_unused_functions(text: str) -> tuple[str, list[str]]:
    """Blank every top-level function (definitions and prototypes) that ``main`` cannot reach.

    A function is used when its name occurs, as an identifier outside comments, in ``main``, in a
    used function, in code outside any function (global initialisers), or in a ``#define`` body.
    Overloads share their fate. Functions named like a macro, named by a ``##`` fragment of a macro
    body, or declared ``subroutine`` are always kept, as is everything when there is no ``main`` or
    the braces do not balance.

    Args:
        text: A flattened GLSL source (comments, ``#define`` and ``#line`` lines may be present).

    Returns:
        The source with each removed function's lines emptied (partly covered lines keep their other
        text, preprocessor lines are kept), and the sorted names removed.

    Examples:
        >>> src = "float unused() { return rainStrength; }\\nvoid main() {}\\n"
        >>> remove_unused_functions(src)
        ('\\nvoid main() {}\\n', ['unused'])
    """
    lines = text.split("\n")
    masked = mask_source(lines)
    flat = masked.text
    try:
        functions = _find_functions(flat)
    except _Unbalanced:
        return text, []
    if not any(f.name == "main" and f.end > f.body + 1 for f in functions):
        return text, []

    calls: dict[str, set[str]] = {}
    for f in functions:
        names = calls.setdefault(f.name, set())
        if f.end > f.body + 1:
            names.update(_IDENT_RE.findall(flat, f.body, f.end))
    outside: list[str] = []
    last = 0
    for f in functions:
        outside.append(flat[last:f.start])
        last = f.end
    outside.append(flat[last:])
    roots = set(_IDENT_RE.findall(" ".join(outside)))
    roots.add("main")
    roots.update(masked.macro_names())
    roots.update(f.name for f in functions if f.subroutine)
    if masked.pasted:
        roots.update(n for n in calls if any(frag in n for frag in masked.pasted))

    used: set[str] = set()
    stack = [n for n in calls if n in roots]
    while stack:
        name = stack.pop()
        if name in used:
            continue
        used.add(name)
        stack.extend(n for n in calls[name] if n in calls and n not in used)
    removed = sorted(set(calls) - used)
    if not removed:
        return text, []

    starts = [0]
    for line in lines[:-1]:
        starts.append(starts[-1] + len(line) + 1)
    out = list(lines)
    gone = set(removed)
    for f in functions:
        if f.name in gone:
            _blank(out, masked.directive, starts, f.start, f.end)
    return "\n".join(out), removed


def _blank(out: list[str], directive: Sequence[bool], starts: list[int], start: int, end: int) -> None:
    """Blank ``[start, end)`` of the joined text in ``out``, keeping preprocessor lines."""
    first = bisect.bisect_right(starts, start) - 1
    last = bisect.bisect_right(starts, end - 1) - 1
    for i in range(first, last + 1):
        if directive[i]:
            continue
        line = out[i]
        cr = "\r" if line.endswith("\r") else ""
        a = max(start - starts[i], 0)
        b = min(end - starts[i], len(line))
        kept = line[:a] + " " * (b - a) + line[b:]
        out[i] = kept if kept.strip() else cr
