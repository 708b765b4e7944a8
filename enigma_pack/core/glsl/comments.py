"""GLSL text with its comments blanked, offsets kept: what searches for declarations and calls read.

A name inside a comment (``// used with in "vaPosition"``) is no declaration and no call; the views
here turn every comment into spaces (newlines kept), so an offset in the view is the same offset in
the text. Shared by the compatibility rewrite (:mod:`enigma_pack.core.glsl.compat`) and the
runtime's scans of fullscreen programs (``enigma_runtime.glsl_text``).
"""

from __future__ import annotations

import re

__all__ = ["code_view"]

_NOT_NEWLINE = re.compile(r"[^\n]")


def _spaces(segment: str) -> str:
    return _NOT_NEWLINE.sub(" ", segment) if "\n" in segment else " " * len(segment)


def code_view(text: str) -> str:
    """``text`` with comments blanked to spaces (newlines kept), so offsets match the original.

    (Found with ``str.find``, not a loop over characters: a large pack's programs are ~14 MB of
    text, scanned at every render.)
    """
    out: list[str] = []
    n = len(text)
    i = 0
    line, block = text.find("//"), text.find("/*")
    while line >= 0 or block >= 0:
        if block < 0 or 0 <= line < block:
            j = text.find("\n", line)
            j = n if j < 0 else j
            out.append(text[i:line])
            out.append(" " * (j - line))
        else:
            j = text.find("*/", block + 2)
            j = n if j < 0 else j + 2
            out.append(text[i:block])
            out.append(_spaces(text[block:j]))
        i = j
        if 0 <= line < i:
            line = text.find("//", i)
        if 0 <= block < i:
            block = text.find("/*", i)
    out.append(text[i:])
    return "".join(out)
