"""Where a pack file's lines break: the one convention every span and every snippet shares.

A line ends at CR LF, a lone CR or a lone LF — what the GLSL specification (§3.1: "terminated by
carriage-return or line-feed; both together count as one") and Java's ``Properties`` (which Iris reads
``shaders.properties`` and ``block.properties`` with) both say, and what editors show. Python's
``str.splitlines`` also breaks at form feed, vertical tab, the file/group/record separators, NEL and
U+2028/U+2029, so a file holding one of those would number its lines unlike the editor and the driver;
nothing that numbers a pack file's lines uses it.
"""

from __future__ import annotations

__all__ = ["split_lines"]


def split_lines(text: str) -> list[str]:
    """``text`` cut into lines at CR LF, CR and LF, without the breaks; a final break ends the last
    line instead of starting an empty one (as ``splitlines`` does).

        >>> split_lines("a\\r\\nb\\rc\\fd\\n")
        ['a', 'b', 'c\\x0cd']
        >>> split_lines("")
        []
    """
    if "\r" in text:
        text = text.replace("\r\n", "\n").replace("\r", "\n")
    lines = text.split("\n")
    if lines[-1] == "":
        lines.pop()
    return lines
