"""Read facts from active, flattened GLSL: declared samplers/images and which are actually used.

This is a token scan over comment-stripped, macro-expanded text — not a GLSL parse — which is enough
to tell which render targets a program samples (so only those are allocated) and whether a fullscreen
program could run as a compute dispatch (no derivatives, no ``discard``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..core.vocabulary import SAMPLER_ALIASES

_COMMENT_RE = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
# No leading `\b`: a pattern that starts with its literal lets the regex engine skip to each
# "uniform" (30× faster over a large pack's text); `_uniforms` checks the boundary itself.
_UNIFORM_RE = re.compile(
    r"uniform\s+(?:(?:lowp|mediump|highp|layout\s*\([^)]*\))\s+)*"
    r"(?P<type>[iu]?(?:sampler|image)\w*)\s+(?P<names>[A-Za-z_]\w*(?:\s*,\s*[A-Za-z_]\w*)*)\s*;"
)
_IDENT_RE = re.compile(r"[A-Za-z_]\w*")
_DERIVATIVES = {"dFdx", "dFdy", "fwidth", "dFdxFine", "dFdyFine", "dFdxCoarse", "dFdyCoarse", "fwidthFine", "fwidthCoarse"}

#: Sampler names that refer to pack render targets: the canonical names, Iris's aliases of them, and
#: the image names of the colour targets.
_TARGET_RE = re.compile(
    r"^(?:colortex(?:1[0-5]|[0-9])|depthtex[0-2]|shadowtex[01]|shadowcolor[0-7]|shadow|watershadow|noisetex|"
    r"colorimg(?:1[0-5]|[0-9])|shadowcolorimg[0-7]|" + "|".join(map(re.escape, sorted(SAMPLER_ALIASES))) + ")$"
)

ALIASES = SAMPLER_ALIASES


def strip_comments(text: str) -> str:
    """Replace comments by spaces/newlines so line structure survives.

    Examples:
        >>> strip_comments("a /* x\\ny */ b // c")
        'a \\n b  '
    """
    return _COMMENT_RE.sub(lambda m: "\n" * m.group(0).count("\n") + (" " if "\n" not in m.group(0) else ""), text)


@dataclass(frozen=True, slots=True)
class GlslFacts:
    samplers: dict[str, str]  # declared sampler/image uniform name -> GLSL type
    used: frozenset[str]  # declared samplers/images referenced outside their declaration
    identifiers: frozenset[str]
    uses_derivatives: bool
    uses_discard: bool

    def sampled_targets(self, shadow_names_swap: bool = False) -> set[str]:
        """Canonical target names sampled (``gaux1`` → ``colortex4``; ``shadow``/``watershadow`` per §8.5)."""
        out: set[str] = set()
        has_water = "watershadow" in self.used
        for name in self.used:
            if not _TARGET_RE.match(name):
                continue
            if name == "shadow":
                out.add("shadowtex1" if has_water else "shadowtex0")
            elif name == "watershadow":
                out.add("shadowtex0")
            else:
                out.add(ALIASES.get(name, name))
        return out


def _uniforms(code: str):
    """The matches ``re.finditer(r"\\b" + _UNIFORM_RE.pattern, code)`` gives, in order.

    Examples:
        >>> [m.group("names") for m in _uniforms("xuniform sampler2D a; uniform sampler2D b, c;")]
        ['b, c']
    """
    pos = 0
    while True:
        m = _UNIFORM_RE.search(code, pos)
        if m is None:
            return
        start = m.start()
        if start and (code[start - 1].isalnum() or code[start - 1] == "_"):
            pos = start + 1  # not at a word boundary: look again from the next character
            continue
        yield m
        pos = m.end()


def scan(expanded_text: str) -> GlslFacts:
    code = strip_comments(expanded_text)
    samplers: dict[str, str] = {}
    decl_spans: list[tuple[int, int]] = []
    for m in _uniforms(code):
        for name in re.split(r"\s*,\s*", m.group("names").strip()):
            samplers[name] = m.group("type")
        decl_spans.append(m.span())
    pos = 0
    rest_parts = []
    for a, b in decl_spans:
        rest_parts.append(code[pos:a])
        pos = b
    rest_parts.append(code[pos:])
    idents = set(_IDENT_RE.findall(" ".join(rest_parts)))
    used = frozenset(name for name in samplers if name in idents)
    return GlslFacts(
        samplers=samplers,
        used=used,
        identifiers=frozenset(idents),
        uses_derivatives=bool(idents & _DERIVATIVES),
        uses_discard="discard" in idents,
    )
