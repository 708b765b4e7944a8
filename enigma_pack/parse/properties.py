"""Turn Java-properties text into ordered, unescaped `PropEntry` records with spans.

The rules are those of ``java.util.Properties.load``: ``#``/``!`` comment lines, blank lines, a key
ended by the first unescaped ``=``, ``:`` or blank, a separator of blanks with at most one ``=``/``:``,
backslash line continuation (the next line's leading blanks dropped), and the escapes ``\\t \\n \\r \\f
\\uXXXX`` plus ``\\X`` → ``X`` in keys and values. The syntax is the lark grammar
``grammars/properties.lark``; this module turns its tree into records and reports errors.

Duplicated keys are all returned, in file order: deciding which one wins is the resolver's job.
"""

from __future__ import annotations

import functools
import re

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedInput

from ..core.diagnostics import Diagnostics, Span
from .ast import PropEntry
from .grammars import open_grammar

_SIMPLE_ESCAPES = {"t": "\t", "n": "\n", "r": "\r", "f": "\f"}
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
# Whole-file re-parses after an unexpected syntax error are bounded so hostile input stays linear-ish.
_MAX_RECOVERIES = 32


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return open_grammar("properties",
        parser="lalr",
        lexer="contextual",
        propagate_positions=True,
    )


def parse_properties(text: str, path: str, diags: Diagnostics) -> list[PropEntry]:
    """Parse a Java-properties file into entries, in file order, duplicates included.

    Args:
        text: The file's text (already decoded).
        path: Pack-relative POSIX path used in spans.
        diags: Collector for EP121 (malformed ``\\uXXXX`` escape or other syntax error).

    Returns:
        One entry per logical line that has a key. An entry with a malformed escape is dropped; the
        lines after it are still parsed.

    Examples:
        >>> d = Diagnostics()
        >>> [(e.key, e.value) for e in parse_properties("a = 1\\nb:2\\\\\\n  3\\n", "p", d)]
        [('a', '1'), ('b', '23')]
    """
    if text.count("\r") == text.count("\r\n") and _CONTINUATIONS_ONLY.fullmatch(text):
        # (A lone `\r` ends a line for Java, but the grammar's positions count `\n` only.)
        entries = _entries_by_line(text, path)
        if entries is not None:
            return entries
    return parse_properties_lark(text, path, diags)


def parse_properties_lark(text: str, path: str, diags: Diagnostics) -> list[PropEntry]:
    """:func:`parse_properties` through the grammar (the path for any text with a backslash)."""
    # Two line breaks: one ends the last line, the other ends it even when it is a continuation.
    text += "\n\n"
    for _ in range(_MAX_RECOVERIES):
        try:
            tree = _parser().parse(text)
        except UnexpectedInput as exc:
            # The grammar accepts every character sequence, so this is a safety net: report, blank
            # the offending logical line (keeping the line count) and parse again.
            diags.emit(
                "EP121",
                Span(path, exc.line, exc.column),
                "Invalid properties syntax",
                help="Check this line for a stray backslash",
            )
            text = _blank_logical_line(text, exc.line)
            continue
        return _entries(tree, path, diags)
    return []


_BLANKS = " \t\f"
_KEY_END = re.compile(r"[ \t\f=:]|\Z")
# Texts the line reader takes: every backslash ends a line (a continuation) and follows a character
# that is neither a backslash nor a line break; anything else (escapes, `\\\\`, a backslash at the
# start of a line or at the very end) goes to the grammar.
_CONTINUATIONS_ONLY = re.compile(r"(?:[^\\]|(?<=[^\\\n\r])\\(?=\r?\n))*")


def _entries_by_line(text: str, path: str) -> list[PropEntry] | None:
    """The grammar's entries of a text whose only backslashes continue lines, a line at a time.

    There are no escapes, so every logical line is blank, a comment (first non-blank ``#`` or ``!``;
    a backslash at its end is comment text) or one entry: blanks, a key up to the first blank, ``=``
    or ``:``, the separator (blanks with at most one ``=``/``:``), and the rest as the value. A
    backslash at a line's end joins the next line, its leading blanks dropped, as the grammar's
    ignored continuation does. The spans are those the grammar's tokens give (``tests/test_properties.py``
    holds the two equal); files of thousands of lines are read ~4–20× faster. None where a
    continued line holds only blanks before its backslash (where the grammar's reading depends on
    whether a blank token came first): the caller parses those with the grammar.
    """
    out: list[PropEntry] = []
    lines = _LINE_BREAK.split(text)
    ln, count = 0, len(lines)
    while ln < count:
        line = lines[ln]
        ln += 1
        i = len(line) - len(line.lstrip(_BLANKS))
        if i == len(line) or line[i] in "#!":
            continue  # a blank line or a comment
        # The logical line: [line number, column of its first character, start in the joined text].
        pieces = [line[:-1] if line.endswith("\\") else line]
        frags = [(ln, 1, 0)]
        while line.endswith("\\") and ln < count:
            if not pieces[-1].strip(_BLANKS):
                return None
            line = lines[ln]
            ln += 1
            blank = len(line) - len(line.lstrip(_BLANKS))
            frags.append((ln, blank + 1, sum(map(len, pieces))))
            pieces.append(line[blank:-1] if line.endswith("\\") else line[blank:])
        if line.endswith("\\") and not pieces[-1].strip(_BLANKS):
            return None
        joined = pieces[0] if len(pieces) == 1 else "".join(pieces)
        n = len(joined)
        if joined[i] in "=:":  # the empty key: the separator stands first
            row, col = _at(frags, i)
            key, key_span = "", Span(path, row, col, row, col)
            j = i + 1
        else:
            k = _KEY_END.search(joined, i).start()
            key, key_span = joined[i:k], _span(path, frags, i, k)
            j = k
            if j < n:
                while j < n and joined[j] in _BLANKS:
                    j += 1
                if j < n and joined[j] in "=:":
                    j += 1
        while j < n and joined[j] in _BLANKS:
            j += 1
        value, value_span = (joined[j:], _span(path, frags, j, n)) if j < n else ("", _span(path, frags, j, j))
        out.append(PropEntry(_java_text(key), _java_text(value), key_span, value_span))
    return out


def _at(frags: list[tuple[int, int, int]], o: int) -> tuple[int, int]:
    """(line, column) of offset ``o`` of a logical line made of ``frags`` (line, column, offset)."""
    for row, col, start in reversed(frags):
        if o >= start:
            return row, col + o - start
    return frags[0][0], frags[0][1] + o


def _span(path: str, frags: list[tuple[int, int, int]], a: int, b: int) -> Span:
    """The span of the logical line's [a, b) (b > a), or the empty span just after its a - 1 (b == a)."""
    if b == a:
        row, col = _at(frags, a - 1)
        return Span(path, row, col + 1, row, col + 1)
    (r0, c0), (r1, c1) = _at(frags, a), _at(frags, b - 1)
    return Span(path, r0, c0, r1, c1 + 1)


def _java_text(text: str) -> str:
    if any("\ud800" <= ch <= "\udfff" for ch in text):
        # Java strings are UTF-16: `\uD83D\uDE00` is one character there, so pair the halves here too.
        text = text.encode("utf-16-le", "surrogatepass").decode("utf-16-le", "replace")
    return text


def _entries(tree: Tree, path: str, diags: Diagnostics) -> list[PropEntry]:
    out: list[PropEntry] = []
    for item in tree.children:
        if isinstance(item, Tree) and item.data == "entry":
            entry = _entry(item, path, diags)
            if entry is not None:
                out.append(entry)
    return out


def _entry(tree: Tree, path: str, diags: Diagnostics) -> PropEntry | None:
    key_tree: Tree | None = None
    value_tree: Tree | None = None
    # Where a missing value would start: right after the last token before it; a missing key
    # is placed on the separator.
    after: Token | None = None
    first: Token | None = None
    for child in tree.children:
        if isinstance(child, Token):
            if child.type == "SEP" and first is None:
                first = child
            after = child
        elif child.data == "key":
            key_tree = child
            after = child.children[-1]
        elif child.data == "sep":
            after = child.children[-1]
        elif child.data == "value":
            value_tree = child
    ok = True
    if key_tree is not None:
        key, ok_key = _unescape(key_tree.children, path, diags)
        key_span = _span_of(key_tree.children, path)
        ok = ok and ok_key
    else:
        key = ""
        anchor = first
        key_span = Span(path, anchor.line, anchor.column, anchor.line, anchor.column)
    if value_tree is not None:
        value, ok_value = _unescape(value_tree.children, path, diags)
        value_span = _span_of(value_tree.children, path)
        ok = ok and ok_value
    else:
        value = ""
        value_span = Span(path, after.end_line, after.end_column, after.end_line, after.end_column)
    return PropEntry(key, value, key_span, value_span) if ok else None


def _span_of(tokens: list[Token], path: str) -> Span:
    head, tail = tokens[0], tokens[-1]
    return Span(path, head.line, head.column, tail.end_line, tail.end_column)


def _unescape(tokens: list[Token], path: str, diags: Diagnostics) -> tuple[str, bool]:
    parts: list[str] = []
    ok = True
    for tok in tokens:
        kind = tok.type
        if kind == "UESC":
            parts.append(chr(int(tok.value[2:], 16)))
        elif kind == "ESC":
            ch = tok.value[1]
            parts.append(_SIMPLE_ESCAPES.get(ch, ch))
        elif kind == "BAD_U":
            diags.emit(
                "EP121",
                Span(path, tok.line, tok.column, tok.end_line, tok.end_column),
                "Malformed `\\uXXXX` escape",
                help="Write exactly four hexadecimal digits after `\\u`, or `\\\\u` for a backslash",
            )
            ok = False
        else:
            parts.append(tok.value)
    return _java_text("".join(parts)), ok


def _blank_logical_line(text: str, line: int) -> str:
    """Empty the logical line holding physical line ``line`` (1-based), keeping every line break."""
    pieces = _LINE_BREAK.split(text)
    breaks = _LINE_BREAK.findall(text)
    start = line - 1
    while start > 0 and _continues(pieces[start - 1]):
        start -= 1
    end = line - 1
    while end < len(pieces) - 1 and _continues(pieces[end]):
        end += 1
    for i in range(start, min(end, len(pieces) - 1) + 1):
        pieces[i] = ""
    return "".join(p + b for p, b in zip(pieces, breaks + [""]))


def _continues(line: str) -> bool:
    stripped = line.lstrip(" \t\f")
    if stripped.startswith(("#", "!")):
        return False
    trailing = len(line) - len(line.rstrip("\\"))
    return trailing % 2 == 1


__all__ = ["parse_properties"]
