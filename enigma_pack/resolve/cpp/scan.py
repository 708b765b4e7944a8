"""The context-free half of preprocessing a file, computed once per file and reused by every stage.

Which physical lines form a directive (a ``#`` line outside a block comment and not continuing a
backslash line, with its own continuations), the directive's comment-free text, word and span,
whether a block comment is open at the start of each text line, each text line's identifiers, and
where an unterminated block comment starts: none of it depends on the macro table or on the
conditional stack, only on the file's text. A large pack includes the same headers in every stage
(Photon: 73 stages over ~900 include sites), so :func:`scan_lines` runs once per file and the
engine's line loop (:meth:`.engine.Preprocessor._process`) only does what does depend on the state:
conditionals, definitions, includes and macro expansion.

A :class:`SourceLines` list carries its scan, so a file loaded once (``flatten_stage``'s ``sources``)
is scanned once; a plain list is scanned on each use.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Sequence

from ...core.diagnostics import Span
from ...parse.ast import SourceLine
from .directives import _directive_span
from .tokens import _WORD_RE, _comment_after, _ends_in_backslash, _tokenize

_IDENT_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True, slots=True)
class Directive:
    """One (possibly backslash-continued) directive: its lines, comment-free text, word and span."""

    group: tuple[SourceLine, ...]
    clean: str
    word: str
    rest: str
    span: Span


@dataclass(frozen=True, slots=True)
class FileScan:
    """A file's lines as the engine walks them.

    ``items`` holds :class:`Directive` records and, for every other line, a tuple ``(line,
    in_comment, idents)``: the line (NULs removed in glsl mode), whether a block comment is open at
    its start, and its distinct identifiers in order (comments and strings included: a superset, so
    a line none of whose identifiers is a macro needs no expansion). ``unterminated`` is the line
    whose ``/*`` is never closed (EP138), or None.
    """

    items: tuple
    unterminated: SourceLine | None


class SourceLines(list):
    """A file's :class:`SourceLine` list that remembers its scans (one per preprocessing mode)."""

    __slots__ = ("scans",)

    def __init__(self, lines=()) -> None:
        super().__init__(lines)
        self.scans: dict[bool, FileScan] = {}


def scan_of(lines: Sequence[SourceLine], glsl: bool) -> FileScan:
    """The scan of ``lines``: remembered on a :class:`SourceLines`, computed afresh for anything else."""
    if isinstance(lines, SourceLines):
        scan = lines.scans.get(glsl)
        if scan is None:
            scan = lines.scans[glsl] = scan_lines(lines, glsl)
        return scan
    return scan_lines(lines, glsl)


def scan_lines(lines: Sequence[SourceLine], glsl: bool) -> FileScan:
    """Split ``lines`` into directives and text lines with their comment state (see :class:`FileScan`).

    Examples:
        >>> from enigma_pack.parse.ast import SourceLine
        >>> src = ["#define A 1 /* open", "still comment */ x = A;", "#if A", "y;"]
        >>> scan = scan_lines([SourceLine(t, "f", i) for i, t in enumerate(src, 1)], True)
        >>> [(type(it).__name__, it.word if isinstance(it, Directive) else it[1]) for it in scan.items]
        [('Directive', 'define'), ('tuple', True), ('Directive', 'if'), ('tuple', False)]
        >>> scan.items[1][2]
        ('still', 'comment', 'x', 'A')
    """
    items: list = []
    in_comment = False
    comment_start: SourceLine | None = None
    after_backslash = False
    n = len(lines)
    i = 0
    while i < n:
        line = lines[i]
        text = line.text
        if glsl and "\0" in text:
            # Iris strips NULs before preprocessing (JcppProcessor).
            line = SourceLine(text.replace("\0", ""), line.path, line.line)
            text = line.text
        if not in_comment and not after_backslash and text.lstrip().startswith("#"):
            group = [line]
            while _ends_in_backslash(group[-1].text) and i + 1 < n:
                i += 1
                group.append(lines[i])
            i += 1
            directive, open_comment = _directive(group)
            items.append(directive)
            if open_comment:
                in_comment, comment_start = True, group[0]
            continue
        i += 1
        after_backslash = _ends_in_backslash(text)
        items.append((line, in_comment, tuple(dict.fromkeys(_IDENT_RE.findall(text)))))
        now = _comment_after(text, in_comment)
        if now and not in_comment:
            comment_start = line
        in_comment = now
    unterminated = comment_start if in_comment and comment_start is not None else None
    return FileScan(tuple(items), unterminated)


def _directive(group: list[SourceLine]) -> tuple[Directive, bool]:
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
    return Directive(tuple(group), clean, word, clean[word_match.end():].strip(), span), open_comment


def conditionals_balanced(lines: Sequence[str]) -> bool:
    """Whether one file's conditional directives close exactly what they open.

    False when an ``#endif`` (or ``#elif``/``#else``) would act on a conditional opened before the
    file, or an ``#if`` is still open at its end. The lines are read by :func:`scan_lines`, as the
    engine reads them: block comments, backslash continuations and NULs (glsl mode) hide or join
    directive lines alike. Spliced on an inactive line, a balanced file changes nothing: every line
    of it stays inactive.

    Examples:
        >>> conditionals_balanced(["#ifdef A", "/*", "#endif", "*/", "#endif"])
        True
        >>> conditionals_balanced(["x", "#else", "y"]), conditionals_balanced(["#if 1"])
        (False, False)
    """
    depth = 0
    for item in scan_lines([SourceLine(t, "", i) for i, t in enumerate(lines, 1)], True).items:
        if item.__class__ is not Directive:
            continue
        if item.word in ("if", "ifdef", "ifndef"):
            depth += 1
        elif item.word in ("elif", "else", "endif"):
            if depth == 0:
                return False
            depth -= item.word == "endif"
    return depth == 0
