"""Lex preprocessor lines into token triples, and scan text for comment state without lexing it.

Tokens are (kind, text, extra) triples. Kinds: "w" blank, "c" comment, "s" string, "n" number,
"i" identifier, "o" other punctuation; inside macro bodies also "#" (paste operator), "a"/"r"
(parameter, expanded / raw), "S" (stringified parameter) and "p" (placemarker). `extra` is the hide
set of an identifier (None when empty) or, for parameter kinds, the parameter's index.
"""

from __future__ import annotations

import functools
import re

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


@functools.lru_cache(maxsize=16384)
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



def _ends_in_backslash(text: str) -> bool:
    return text.endswith("\\")
