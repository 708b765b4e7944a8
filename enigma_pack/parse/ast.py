"""Syntax records shared by the parse and resolve stages (frozen dataclasses with spans)."""

from __future__ import annotations

from dataclasses import dataclass

from ..core.diagnostics import Span


@dataclass(frozen=True, slots=True)
class SourceLine:
    """One physical line of source text and where it came from.

    ``path`` is pack-relative (``shaders/lib/x.glsl``); files of the engine pack are prefixed
    ``engine:`` and synthesised lines use ``<generated>``. ``line`` is 1-based.
    """

    text: str
    path: str
    line: int

    @property
    def span(self) -> Span:
        return Span(self.path, self.line, 1)


@dataclass(frozen=True, slots=True)
class PropEntry:
    """One logical ``key=value`` entry of a Java-properties file, unescaped, with spans.

    ``key_span`` starts at the key's first character; ``value_span`` at the value's first character
    (after the separator); for continued values it ends on the last physical line.
    """

    key: str
    value: str
    key_span: Span
    value_span: Span
