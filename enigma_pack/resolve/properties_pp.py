"""Preprocess a properties file the way Iris does, keeping every line on its original line number.

Iris (``PropertiesPreprocessor.process``) trims every line, drops blank
lines, keeps a ``#`` line only when a directive word follows the ``#`` immediately (prefix match, so
``#iffy`` counts and ``# define`` is a comment), deletes every ``#`` from the other lines, hides
backslashes from the C preprocessor so continuations survive, runs the preprocessor (which also
macro-expands option names in values), and restores the backslashes.

We do the same with one change: dropped lines become empty lines and each surviving line keeps
its original line number (and its leading blanks, which ``Properties.load`` ignores anyway), so
spans from :func:`enigma_pack.parse.properties.parse_properties` point at the real file.
"""

from __future__ import annotations

import re
from typing import Mapping

from ..core.diagnostics import Diagnostics, Span
from ..parse.ast import PropEntry, SourceLine
from ..parse.properties import parse_properties
from .cpp import Preprocessor

__all__ = ["preprocess_properties", "read_properties", "DIRECTIVE_WORDS"]

# JCPP's directive words as Iris lists them; a `#` line is a directive when it starts with `#` + one.
DIRECTIVE_WORDS = (
    "define", "elif", "else", "endif", "error", "if", "ifdef", "ifndef", "include",
    "include_next", "import", "line", "pragma", "undef", "warning",
)
_DIRECTIVE_RE = re.compile("#(?:" + "|".join(DIRECTIVE_WORDS) + ")")
# `# ifdef NAME`-shaped comments: almost certainly a directive with a stray space (EP122). Kept
# narrow on purpose: prose comments such as `# if you want more fog` must not warn.
_SPACED_DIRECTIVE_RE = re.compile(
    r"#[ \t]+(?:"
    r"(?:define|undef)[ \t]+[A-Za-z_]\w*(?:[ \t].*)?"
    r"|(?:ifdef|ifndef)[ \t]+[A-Za-z_]\w*"
    r"|else|endif"
    r")\Z"
)
_LINE_BREAK = re.compile(r"\r\n|\r|\n")
# Java's String.trim() removes every character up to U+0020, not Unicode whitespace.
_JAVA_TRIM = "".join(chr(c) for c in range(0x21))
_PROPERTIES_BLANKS = " \t\f"


def preprocess_properties(
    text: str,
    path: str,
    defines: Mapping[str, str],
    diags: Diagnostics,
    *,
    empty_as_one: bool = True,
) -> str:
    """Run Iris's properties preprocessing; return text with the same line count as ``text``.

    Args:
        text: The raw properties file.
        path: Pack-relative POSIX path, for spans.
        defines: Option values and environment defines. With ``empty_as_one`` (the default, as Iris
            does for ``shaders.properties`` and the ID maps) an empty value defines the macro as
            ``1``; pass ``empty_as_one=False`` for ``dimension.properties``.
        diags: Collector (EP122, EP123, and the preprocessor's codes).

    Returns:
        The text to feed :func:`~enigma_pack.parse.properties.parse_properties`.

    Examples:
        >>> d = Diagnostics()
        >>> preprocess_properties("#ifdef A\\nx=A\\n#endif\\ny=B", "p", {"A": ""}, d)
        '\\nx=1\\n\\ny=B'
    """
    raw_lines = _LINE_BREAK.split(text)
    marker = _backslash_marker(text, defines)
    prefixes: dict[int, str] = {}
    kept: list[SourceLine] = []
    for number, raw in enumerate(raw_lines, start=1):
        line = raw.strip(_JAVA_TRIM)
        if not line:
            continue
        if line.startswith("#"):
            if not _DIRECTIVE_RE.match(line):
                if _SPACED_DIRECTIVE_RE.match(line):
                    diags.emit(
                        "EP122", _span_at(path, number, raw, 0, len(line)),
                        "Line is a comment because of the space after `#`",
                        help=f"Write `#{line[1:].strip()}` to make it a directive",
                    )
                continue
        elif "#" in line:
            if not line.startswith("!"):
                column = line.index("#")
                diags.emit(
                    "EP123", _span_at(path, number, raw, column, column + 1),
                    "`#` inside a property line is deleted, it does not start a comment",
                    help="Move the comment to its own line",
                )
            line = line.replace("#", "")
        prefix = raw[: len(raw) - len(raw.lstrip(_JAVA_TRIM))]
        if prefix and not prefix.strip(_PROPERTIES_BLANKS):
            prefixes[number] = prefix
        kept.append(SourceLine(line.replace("\\", marker), path, number))

    env = {name: ("1" if empty_as_one and value == "" else value) for name, value in defines.items()}
    result = Preprocessor(env, diags, mode="properties").process(kept)

    out = [""] * len(raw_lines)
    for line in result.lines:
        if line.path == path and 1 <= line.line <= len(out):
            out[line.line - 1] = prefixes.get(line.line, "") + line.text.replace(marker, "\\")
    return "\n".join(out)


def read_properties(
    text: str,
    path: str,
    defines: Mapping[str, str],
    diags: Diagnostics,
    *,
    empty_as_one: bool = True,
) -> list[PropEntry]:
    """Preprocess then parse a properties file (see :func:`preprocess_properties`)."""
    return parse_properties(
        preprocess_properties(text, path, defines, diags, empty_as_one=empty_as_one), path, diags
    )


def _backslash_marker(text: str, defines: Mapping[str, str]) -> str:
    """An identifier that occurs nowhere in the input, to stand in for backslashes.

    It is an identifier (as Iris's `IRIS_PASSTHROUGHBACKSLASH` is) so a name glued to a backslash
    reads as one token and is not expanded, exactly as in Iris.
    """
    n = 0
    while True:
        marker = f"ENIGMA_BACKSLASH_{n}_"
        if marker not in text and not any(marker in k or marker in v for k, v in defines.items()):
            return marker
        n += 1


def _span_at(path: str, number: int, raw: str, start: int, end: int) -> Span:
    """Span of trimmed-line columns ``start``–``end`` on physical line ``number``."""
    lead = len(raw) - len(raw.lstrip(_JAVA_TRIM))
    return Span(path, number, lead + start + 1, number, lead + end + 1)
