"""What both kinds of directive share: the value grammar, the limits, and positions in joined text.

``grammars/directives.lark`` parses directive values; :class:`_Joined` maps offsets into the joined
lines of one stage back to pack file spans.
"""

from __future__ import annotations

import functools
from bisect import bisect_right
from typing import Sequence

from lark import Lark
from lark.exceptions import UnexpectedInput

from ...core.diagnostics import Span
from ...parse.ast import SourceLine
from ...parse.grammars import open_grammar

MAX_COLOR_BUFFERS = 16
"""Colour targets an Iris pack can use (``colortex0`` … ``colortex15``)."""

DEPTH_TESTS = ("NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS", "OFF")
CULL_FACES = ("BACK", "FRONT", "NONE")
BLEND_OPS = ("ADD", "SUBTRACT", "REVERSE_SUBTRACT", "MIN", "MAX")

_GRAMMAR_STARTS = ("render_targets", "draw_buffers", "word", "const_value")

# Java's String.trim() drops every char up to U+0020 (control characters included) and nothing
# else; Python's str.strip() would also drop Unicode spaces, which Iris keeps.
_JAVA_WS = "".join(chr(c) for c in range(0x21))


@functools.lru_cache(maxsize=1)
def _parser() -> Lark:
    return open_grammar("directives",
        parser="lalr",
        propagate_positions=True,
        start=list(_GRAMMAR_STARTS),
    )


class _Joined:
    """The lines of one stage joined with ``\\n``, with offsets mapped back to their pack files."""

    def __init__(self, lines: Sequence[SourceLine]) -> None:
        self.lines = lines
        self.starts: list[int] = []
        pos = 0
        for line in lines:
            self.starts.append(pos)
            pos += len(line.text) + 1
        self.text = "\n".join(line.text for line in lines)

    def locate(self, offset: int) -> tuple[SourceLine, int]:
        """Return the source line holding ``offset`` and the 1-based column of it there."""
        i = max(bisect_right(self.starts, offset) - 1, 0)
        return self.lines[i], offset - self.starts[i] + 1

    def span(self, start: int, end: int | None = None) -> Span:
        """A span from ``start`` to ``end`` (exclusive); one character wide when ``end`` is missing.

        A range that would cross into another file (a directive split over an include boundary)
        ends at its first character instead, since a span belongs to one file.
        """
        first, column = self.locate(start)
        if end is not None and end > start:
            last, end_column = self.locate(end - 1)
            if last.path == first.path and last.line >= first.line:
                return Span(first.path, first.line, column, last.line, end_column + 1)
        return Span(first.path, first.line, column, first.line, column + 1)


def _error_offset(exc: UnexpectedInput, text: str) -> int:
    """Offset into ``text`` of a lark error, clamped to the text (end of input → its last char)."""
    pos = getattr(exc, "pos_in_stream", None)
    token = getattr(exc, "token", None)
    if pos is None and token is not None:
        pos = getattr(token, "start_pos", None)
    if pos is None or pos >= len(text):
        pos = max(len(text) - 1, 0)
    return pos
