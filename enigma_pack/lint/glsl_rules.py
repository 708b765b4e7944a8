"""Turn active preprocessed GLSL lines (and raw program files) into portability diagnostics.

Two families of rules, both text scans rather than a GLSL parse:

* :func:`check_glsl` finds GLSL keywords and reserved words used as declared names (variables,
  functions, parameters, struct members, struct and block names). Drivers disagree here: NVIDIA
  accepts ``vec3 sample;`` in a ``#version 120`` program, AMD and Mesa do not, so
  a pack that works on one machine fails on the next.
* :func:`check_file_layout` checks where ``#version`` and ``#extension`` sit in a program file. Iris
  hoists both to the top, so a late one works there, but the GLSL specification and
  Mesa reject an ``#extension`` after code and every other tool expects ``#version`` first.
"""

from __future__ import annotations

import bisect
import functools
import re
from dataclasses import dataclass
from typing import Sequence

from ..core.diagnostics import Diagnostics, Span
from ..parse.ast import SourceLine
from ..core.glsl.unused import mask_line, mask_source

__all__ = ["RESERVED", "ReservedWord", "check_file_layout", "check_glsl"]


@dataclass(frozen=True, slots=True)
class ReservedWord:
    """Why a word cannot (or should not) name anything.

    ``family`` is ``"future"`` (reserved, or a keyword, in every version that matters) or
    ``"keyword"`` (a keyword or reserved word from GLSL ``since`` on, a plain name before).
    """

    word: str
    family: str
    since: int | None = None

    def reserved_in(self, version: int) -> bool:
        """Whether conforming compilers reject the word as a name under ``#version version``."""
        return self.family == "future" or (self.since is not None and version >= self.since)


def _table() -> dict[str, ReservedWord]:
    # GLSL 4.60 §3.6 "reserved for future use", plus words older versions already reserve and later
    # ones made keywords: no version lets them name anything (Mesa 22 rejects `filter`, `common`,
    # `partition`, `active`, `superp` from 1.30 and `resource` from 4.20, the rest always).
    future = (
        "common partition active asm class union enum typedef template this resource goto inline "
        "noinline public static extern external interface long short half fixed unsigned superp "
        "input output hvec2 hvec3 hvec4 fvec2 fvec3 fvec4 filter sizeof cast namespace using "
        "sampler3DRect packed switch default volatile dvec2 dvec3 dvec4 sampler2DRect "
        "sampler2DRectShadow dmat2 dmat3 dmat4 dmat2x2 dmat2x3 dmat2x4 dmat3x2 dmat3x3 dmat3x4 "
        "dmat4x2 dmat4x3 dmat4x4"
    ).split()
    # Words older versions leave free, by the first version whose compilers reject them as names
    # (checked against Mesa 22.3: a keyword or a reserved word from then on). Keywords of GLSL 1.10
    # itself are left out: no program that uses one as a name compiles anywhere.
    images = " ".join(
        f"{p}image{k}" for p in ("", "i", "u")
        for k in ("1D", "2D", "3D", "2DRect", "Cube", "Buffer", "1DArray", "2DArray", "CubeArray", "2DMS",
                  "2DMSArray")
    )
    since: dict[int, str] = {
        120: (
            "invariant centroid lowp mediump highp precision mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 "
            "mat4x2 mat4x3 mat4x4"
        ),
        130: (
            "flat smooth noperspective uint uvec2 uvec3 uvec4 case double samplerCubeShadow "
            "sampler1DArray sampler2DArray sampler1DArrayShadow sampler2DArrayShadow isampler1D "
            "isampler2D isampler3D isamplerCube isampler1DArray isampler2DArray usampler1D usampler2D "
            "usampler3D usamplerCube usampler1DArray usampler2DArray samplerBuffer " + images
        ),
        140: "layout isampler2DRect usampler2DRect isamplerBuffer usamplerBuffer",
        150: "sampler2DMS isampler2DMS usampler2DMS sampler2DMSArray isampler2DMSArray usampler2DMSArray",
        400: (
            "patch sample subroutine precise samplerCubeArray samplerCubeArrayShadow isamplerCubeArray "
            "usamplerCubeArray"
        ),
        420: "coherent restrict readonly writeonly atomic_uint",
        430: "buffer shared",
    }
    table = {w: ReservedWord(w, "future") for w in future}
    for version, words in since.items():
        for w in words.split():
            table[w] = ReservedWord(w, "keyword", since=version)
    return table


#: Every word the reserved-word rule knows, by spelling.
RESERVED: dict[str, ReservedWord] = _table()

# Base keywords: never a type in front of a declared name, and never one themselves.
_KEYWORDS = frozenset(
    (
        "attribute const uniform varying in out inout struct break continue do for while if else "
        "discard return true false"
    ).split()
)
_BASE_TYPES = frozenset(
    (
        "void bool int float vec2 vec3 vec4 bvec2 bvec3 bvec4 ivec2 ivec3 ivec4 mat2 mat3 mat4 "
        "sampler1D sampler2D sampler3D samplerCube sampler1DShadow sampler2DShadow"
    ).split()
)
_TYPE_KEYWORDS = _BASE_TYPES | {
    w.word for w in RESERVED.values()
    if w.word.startswith(("mat", "dmat", "uvec", "dvec", "uint", "double", "atomic_uint"))
    or "sampler" in w.word or "image" in w.word
}
# Qualifiers that may stand right before an interface block's name.
_BLOCK_QUALIFIERS = frozenset(("uniform", "buffer", "in", "out", "patch", "shared"))
_DECL_FOLLOWERS = frozenset((";", ",", "=", "[", "(", ")"))
_STATEMENT_KEYWORDS = frozenset(("for", "while", "if", "switch"))
_TOKEN_RE = re.compile(r"[A-Za-z_]\w*|\.?\d[\w.]*|\S")
_WORD_RES: dict[str, re.Pattern[str]] = {}
_IDENT_RE = re.compile(r"[A-Za-z_]\w*")


@functools.lru_cache(maxsize=256)
def _words_re(words: frozenset[str]) -> re.Pattern[str]:
    return re.compile(r"\b(?:" + "|".join(sorted(words, key=len, reverse=True)) + r")\b")


def _is_type(tok: str) -> bool:
    if tok in _TYPE_KEYWORDS:
        return True
    return (tok[0].isalpha() or tok[0] == "_") and tok not in _KEYWORDS and tok not in RESERVED


def _dotted(version: int) -> str:
    """``400`` → ``4.00``.

    Examples:
        >>> _dotted(400), _dotted(130)
        ('4.00', '1.30')
    """
    return f"{version // 100}.{version % 100:02d}"


class _Tokens:
    """The tokens of the masked text with bracket pairs and each token's enclosing bracket."""

    def __init__(self, text: str) -> None:
        self.text: list[str] = []
        self.pos: list[int] = []
        for m in _TOKEN_RE.finditer(text):
            self.text.append(m.group())
            self.pos.append(m.start())
        n = len(self.text)
        self.match = [-1] * n
        self.enclosing = [-1] * n
        stack: list[int] = []
        closers = {")": "(", "]": "[", "}": "{"}
        for i, t in enumerate(self.text):
            if t in closers:
                if stack and self.text[stack[-1]] == closers[t]:
                    o = stack.pop()
                    self.match[o], self.match[i] = i, o
                self.enclosing[i] = stack[-1] if stack else -1
                continue
            self.enclosing[i] = stack[-1] if stack else -1
            if t in "([{":
                stack.append(i)

    def __len__(self) -> int:
        return len(self.text)

    def at(self, i: int) -> str:
        return self.text[i] if 0 <= i < len(self.text) else ""

    def is_aggregate_brace(self, close: int) -> bool:
        """Whether the ``}`` at ``close`` ends a struct or interface block (not a body or initialiser)."""
        o = self.match[close]
        if o < 0 or self.text[o] != "{":
            return False
        before = self.at(o - 1)
        # `struct {`, `struct S {` or `uniform Block {`; a body follows `)`, `else` or `do`.
        if before == "struct":
            return True
        return bool(before) and (before[0].isalpha() or before[0] == "_") and before not in _KEYWORDS


def _declared_as(toks: _Tokens, i: int) -> str | None:
    """What the name at token ``i`` declares (``"variable"``, ``"function"`` …), or None for a use."""
    prev, nxt = toks.at(i - 1), toks.at(i + 1)
    if prev == "struct":
        return "struct name"
    if nxt == "{" and prev in _BLOCK_QUALIFIERS:
        return "block name"
    if nxt not in _DECL_FOLLOWERS:
        return None
    if prev == "}" and nxt in (";", ",", "["):
        if not toks.is_aggregate_brace(i - 1):
            return None
        o = toks.match[i - 1]
        return "variable name" if "struct" in (toks.at(o - 1), toks.at(o - 2)) else "block instance name"
    if prev == "]":
        o = toks.match[i - 1]
        while o > 0 and toks.at(o - 1) == "]":
            o = toks.match[o - 1]
        if o <= 0 or not _is_type(toks.at(o - 1)):
            return None
    elif prev == ",":
        if nxt in ("(", ")") or not _in_declaration_list(toks, i - 1):
            return None
    elif not prev or not _is_type(prev):
        return None
    if nxt == "(":
        return "function name"
    enc = toks.enclosing[i]
    if enc >= 0 and toks.text[enc] == "(":
        return "variable name" if toks.at(enc - 1) in _STATEMENT_KEYWORDS else "parameter name"
    if enc >= 0 and toks.text[enc] == "{" and toks.match[enc] >= 0 and toks.is_aggregate_brace(toks.match[enc]):
        return "member name"
    return "variable name"


def _in_declaration_list(toks: _Tokens, comma: int) -> bool:
    """Whether the ``,`` at ``comma`` separates declarators (``float a = f(x, y), b;``)."""
    j = comma - 1
    while j >= 0:
        t = toks.text[j]
        if t in (")", "]"):
            o = toks.match[j]
            if o < 0:
                return False
            j = o - 1
            continue
        if t == "}":
            if toks.is_aggregate_brace(j):
                return True  # `struct S {…} a, b;`
            break
        if t in (";", "{", "("):
            break
        j -= 1
    if j >= 0 and toks.text[j] == "(":
        return False  # inside call arguments or a parameter list
    # The statement must open with `[qualifiers] type name`.
    k = j + 1
    while k < comma and (toks.text[k] in _KEYWORDS or toks.text[k] in RESERVED) and toks.text[k] not in _TYPE_KEYWORDS:
        if toks.text[k] == "layout" and toks.at(k + 1) == "(":
            k = toks.match[k + 1]
            if k < 0:
                return False
        k += 1
    if k >= comma or not _is_type(toks.text[k]):
        return False
    k += 1
    while toks.at(k) == "[" and toks.match[k] > 0:
        k = toks.match[k] + 1
    return k < comma and _is_type(toks.text[k]) and toks.text[k] not in _TYPE_KEYWORDS


def _word_re(word: str) -> re.Pattern[str]:
    pattern = _WORD_RES.get(word)
    if pattern is None:
        pattern = _WORD_RES[word] = re.compile(rf"(?<![\w]){re.escape(word)}(?![\w])")
    return pattern


def _span_of(line: SourceLine, expanded: str, col: int, word: str) -> tuple[Span, bool]:
    """The real span of ``word`` found at 0-based ``col`` of ``expanded``; True if it came from a macro."""
    raw = line.text
    if raw == expanded:
        return Span(line.path, line.line, col + 1, line.line, col + 1 + len(word)), False
    pattern = _word_re(word)
    k = sum(1 for m in pattern.finditer(expanded, 0, col))
    hits = [m.start() for m in pattern.finditer(raw)]
    if k < len(hits):
        c = hits[k]
        return Span(line.path, line.line, c + 1, line.line, c + 1 + len(word)), False
    stripped = raw.rstrip()
    start = len(raw) - len(raw.lstrip()) + 1
    return Span(line.path, line.line, start, line.line, max(len(stripped) + 1, start)), True


def check_glsl(
    lines: Sequence[SourceLine],
    expanded: Sequence[str],
    stage: str,
    diags: Diagnostics,
    *,
    version: int | None = None,
) -> None:
    """Report GLSL keywords and reserved words used as declared names in one stage.

    Args:
        lines: The stage's active lines (``PreprocessResult.lines`` / ``FlatSource.lines``), which
            carry the real pack path and line of each.
        expanded: The same lines with macros expanded (same length as ``lines``); names are read
            from these, so ``#define sample sample0`` is a working fix.
        stage: The stage name (``vertex``, ``fragment`` …), named in a note.
        diags: Collector for EP310 (reserved for future use), EP311 (a keyword of another GLSL
            version) and EP312 (a keyword under this program's own ``#version``).
        version: The program's ``#version`` number when known; it tells EP311 from EP312.
    """
    masked = mask_source(expanded)
    text = "\n".join(masked.lines)
    toks: _Tokens | None = None  # built on the first candidate that survives the quick look
    starts: list[int] = []
    present = RESERVED.keys() & set(_IDENT_RE.findall(text))
    if not present:
        return
    for m in _words_re(frozenset(present)).finditer(text):
        if not _might_declare(text, m.start(), m.end()):
            continue
        if toks is None:
            toks = _Tokens(text)
            starts = [0]
            for line in masked.lines[:-1]:
                starts.append(starts[-1] + len(line) + 1)
        i = bisect.bisect_left(toks.pos, m.start())
        tok = m.group()
        if i >= len(toks) or toks.pos[i] != m.start() or toks.text[i] != tok:
            continue  # part of a longer token (`1.0sample` cannot be, but stay safe)
        kind = _declared_as(toks, i)
        if kind is None:
            continue
        row = bisect.bisect_right(starts, m.start()) - 1
        span, from_macro = _span_of(lines[row], expanded[row], m.start() - starts[row], tok)
        notes = [f"Found in the `{stage}` stage"]
        if from_macro:
            notes.append(f"`{tok}` comes from a macro expanded on this line")
        _report(diags, RESERVED[tok], kind, span, version, notes)


def _might_declare(text: str, start: int, end: int) -> bool:
    """A quick look at the neighbours of a reserved word: can it be a declared name at all?

    Most occurrences are qualifiers (`flat in`, `layout(`, `const uint`); telling them apart from
    text alone saves tokenizing the whole stage.
    """
    j, n = end, len(text)
    while j < n and text[j] in " \t\r\n":
        j += 1
    nxt = text[j] if j < n else ""
    if not nxt or nxt not in ";,=[(){":
        return False
    k = start - 1
    while k >= 0 and text[k] in " \t\r\n":
        k -= 1
    if k < 0:
        return False
    if text[k] == "}":
        return nxt in ";,["
    if text[k] == ",":
        return nxt in ";,=["
    if text[k] == "]":
        return nxt != "{"
    if not (text[k].isalnum() or text[k] == "_"):
        return False
    b = k
    while b > 0 and (text[b - 1].isalnum() or text[b - 1] == "_"):
        b -= 1
    prev = text[b:k + 1]
    if prev == "struct" or (nxt == "{" and prev in _BLOCK_QUALIFIERS):
        return True
    return nxt != "{" and _is_type(prev)


def _report(diags: Diagnostics, info: ReservedWord, kind: str, span: Span, version: int | None,
            notes: list[str]) -> None:
    word = info.word
    if info.family == "future":
        diags.emit(
            "EP310", span, f"Reserved word `{word}` used as a {kind}",
            help=f"Rename it; `{word}` is a reserved word of GLSL and strict drivers reject it as a name",
            notes=notes,
        )
        return
    since = _dotted(info.since or 110)
    if version is not None and info.reserved_in(version):
        diags.emit(
            "EP312", span, f"Keyword `{word}` used as a {kind} under `#version {version}`",
            help=f"Rename it; GLSL {since} and later reserve `{word}`", notes=notes,
        )
        return
    diags.emit(
        "EP311", span, f"`{word}` used as a {kind}, reserved from GLSL {since} on",
        help=f"Rename it; `{word}` is reserved from GLSL {since} on and some drivers reject it in older versions too",
        notes=notes,
    )


# ------------------------------------------------------------------------------------ file layout

_DIRECTIVE_WORD_RE = re.compile(r"\s*#\s*([A-Za-z_]\w*)?")


def _directive_span(path: str, first: int, last: int, raw_lines: Sequence[str]) -> Span:
    head = raw_lines[first]
    column = len(head) - len(head.lstrip()) + 1
    return Span(path, first + 1, column, last + 1, max(len(raw_lines[last].rstrip()) + 1, column + 1))


def check_file_layout(path: str, raw_lines: Sequence[str], diags: Diagnostics) -> None:
    """Check the placement of ``#version`` and ``#extension`` in one raw program file.

    Reports EP313 when ``#version`` is not the first line other than blanks and comments, EP314 for
    each further ``#version`` (even in a ``#if`` branch: the first non-Iris tool to read the file
    sees them all), and EP315 for an ``#extension`` after the first line of code that is not a
    preprocessor directive.

    Args:
        path: Pack-relative path of the file, used in every span.
        raw_lines: The file's lines, without line terminators, before any preprocessing.
        diags: Collector for the diagnostics.
    """
    raw_lines = list(raw_lines)
    if raw_lines and raw_lines[0].startswith("\ufeff"):
        raw_lines[0] = raw_lines[0][1:]  # a byte-order mark is not a column
    in_comment = False
    continuing = False
    first_item: int | None = None  # first line that is neither blank nor a comment
    first_code: int | None = None  # first line of code that is not a directive
    versions: list[int] = []
    group_start = 0
    word = ""
    for i, text in enumerate(raw_lines):
        started_in_comment = in_comment
        masked, in_comment = mask_line(text, in_comment)
        if continuing:
            continuing = text.rstrip("\r").endswith("\\")
        elif not started_in_comment and masked.lstrip().startswith("#"):
            group_start = i
            word = (_DIRECTIVE_WORD_RE.match(masked).group(1) or "")
            continuing = text.rstrip("\r").endswith("\\")
        else:
            if masked.strip():
                if first_item is None:
                    first_item = i
                if first_code is None:
                    first_code = i
            continue
        if continuing:
            continue
        # A whole directive ends on line `i`.
        if first_item is None:
            first_item = group_start
        span = _directive_span(path, group_start, i, raw_lines)
        if word == "version":
            versions.append(group_start)
            if len(versions) == 1 and first_item != group_start:
                diags.emit(
                    "EP313", span, "`#version` is not the first line of the program",
                    help="Move `#version` above everything but comments and blank lines",
                    notes=[f"Line {first_item + 1} comes before it"],
                )
            elif len(versions) > 1:
                diags.emit(
                    "EP314", span, "A second `#version` line in the same file",
                    help="Keep one `#version` line, at the top",
                    notes=[f"The first one is at {path}:{versions[0] + 1}"],
                )
        elif word == "extension" and first_code is not None:
            diags.emit(
                "EP315", span, "`#extension` after the first line of code",
                help="Move the `#extension` line above the first declaration",
                notes=[
                    f"Code starts at {path}:{first_code + 1}",
                    "Mesa rejects a late `#extension`; Iris moves it to the top, other loaders may not",
                ],
            )
