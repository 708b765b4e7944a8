"""Regular-expression searches that must start at a word, without a leading ``\\b`` in the pattern.

A pattern that starts with ``\\b`` (``\\bout\\s+vec4 …``) makes Python's regex engine try the pattern
at every position of the text: it cannot use its fast scan for a literal first character. On the
200–400 KB stages that real packs flatten to, that is milliseconds a search — a large pack's source
preparation spent about a second in such searches. The helpers here take the pattern *without* the
leading ``\\b`` (so it starts with a literal word character) and check the boundary by hand: a match
counts when the character before it is not a word character, which is exactly what ``\\b`` before a
word character means (``\\w`` in a ``str`` pattern is ``str.isalnum()`` or ``_``). A match rejected
for its left neighbour is retried one character later, so the results are those of the ``\\b``
pattern, match for match (``tests/test_words.py`` checks that against the ``\\b`` forms).
"""

from __future__ import annotations

import re
from typing import Callable, Iterator

__all__ = ["word_findall", "word_finditer", "word_search", "word_sub"]


def _starts_word(text: str, start: int) -> bool:
    if start == 0:
        return True
    c = text[start - 1]
    return not (c.isalnum() or c == "_")


def word_search(pattern: re.Pattern, text: str, pos: int = 0) -> re.Match | None:
    """The first match of ``pattern`` at or after ``pos`` that starts a word (``\\b`` + pattern).

    Examples:
        >>> word_search(re.compile(r"out\\s+vec4"), "layout vec4; out vec4 c;").start()
        13
    """
    while True:
        m = pattern.search(text, pos)
        if m is None or _starts_word(text, m.start()):
            return m
        pos = m.start() + 1


def word_finditer(pattern: re.Pattern, text: str) -> Iterator[re.Match]:
    """The non-overlapping matches of ``\\b`` + ``pattern``, as :func:`re.finditer` gives them.

    Examples:
        >>> [m.group() for m in word_finditer(re.compile(r"in\\b"), "in pin in")]
        ['in', 'in']
    """
    pos, n = 0, len(text)
    while pos <= n:
        m = word_search(pattern, text, pos)
        if m is None:
            return
        yield m
        pos = m.end() if m.end() > m.start() else m.end() + 1


def word_findall(pattern: re.Pattern, text: str) -> list:
    """:func:`re.findall` of ``\\b`` + ``pattern`` (the whole match, the group, or the groups)."""
    groups = pattern.groups
    if groups == 0:
        return [m.group() for m in word_finditer(pattern, text)]
    if groups == 1:
        return [m.group(1) or "" for m in word_finditer(pattern, text)]
    return [tuple(g or "" for g in m.groups()) for m in word_finditer(pattern, text)]


def word_sub(pattern: re.Pattern, repl: str | Callable[[re.Match], str], text: str) -> str:
    """:func:`re.sub` of ``\\b`` + ``pattern`` (``repl`` a template string or a function of the match).

    Examples:
        >>> word_sub(re.compile(r"unsigned\\s+int\\b"), "uint", "unsigned int a; xunsigned int b;")
        'uint a; xunsigned int b;'
    """
    out: list[str] = []
    last = 0
    for m in word_finditer(pattern, text):
        out.append(text[last:m.start()])
        out.append(repl(m) if callable(repl) else m.expand(repl))
        last = m.end()
    if not out:
        return text
    out.append(text[last:])
    return "".join(out)
