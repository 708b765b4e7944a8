"""Comment and const directives of preprocessed GLSL turned into draw buffers, render state and settings.

Input is the preprocessed *active* source of one program stage: the verbatim lines (comments kept,
inactive code removed, each with its real pack file and line) and, for const directives, the same lines
with macros expanded. Two kinds of directive are read, the way Iris reads them (IRIS-FORMAT.md §3–4):

* comment directives in fragment sources — ``/* RENDERTARGETS: 0,3 */``, ``/* DRAWBUFFERS:03 */`` and the
  seed's ``DEPTH_TEST``, ``DEPTH_WRITE``, ``CULLFACE``, ``BLEND`` — found by a text search, not a parse;
* const directives — ``const int colortex0Format = RGBA16F;`` and friends — found by a line scan and
  dispatched by name to pack-wide settings (:class:`DirectiveState`) or per-program ones
  (:func:`program_directives`).

Value bodies are parsed with ``grammars/directives.lark``. Where Iris is stricter than the meaning
requires (spaces in ``RENDERTARGETS``, ``const int shadowDistance``), the meaning is accepted and a
warning says what Iris would do.
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Sequence

from lark import Lark, Tree
from lark.exceptions import UnexpectedInput

from ..core.diagnostics import Diagnostics, Span
from ..core.vocabulary import LEGACY_COLOR_NAMES
from ..core.formats import FORMATS, canonical_format, format_names
from ..parse.ast import SourceLine
from ..parse.grammars import open_grammar

MAX_COLOR_BUFFERS = 16
"""Colour targets an Iris pack can use (``colortex0`` … ``colortex15``)."""

DEPTH_TESTS = ("NEVER", "LESS", "EQUAL", "LEQUAL", "GREATER", "NOTEQUAL", "GEQUAL", "ALWAYS", "OFF")
CULL_FACES = ("BACK", "FRONT", "NONE")
BLEND_OPS = ("ADD", "SUBTRACT", "REVERSE_SUBTRACT", "MIN", "MAX")

"""Pre-colortex names of colortex0 … colortex7, still accepted in directive names."""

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


# ---------------------------------------------------------------------------------------------------
# Positions: the joined text of a stage and the way back to pack files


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


# ---------------------------------------------------------------------------------------------------
# 1. Comment directives


@dataclass(frozen=True, slots=True)
class DirectiveMatch:
    """One ``/* KEY: value */`` found by Iris's search.

    Attributes:
        key: The directive key (``"RENDERTARGETS"``).
        value: The value, trimmed like Java's ``String.trim``.
        key_offset: Offset of the key's first character in the searched text.
        value_offset: Offset of the value's first character (of the closing ``*/`` when empty).
        end_offset: Offset of the closing ``*/``.
    """

    key: str
    value: str
    key_offset: int
    value_offset: int
    end_offset: int


def _match_at(text: str, key: str, idx: int) -> DirectiveMatch | str:
    """The directive whose ``KEY:`` starts at ``idx``, or why there is none.

    The reason is ``"line"`` (inside a ``//`` comment), ``"open"`` (no closing ``*/``) or ``"text"``.
    """
    before = text[:idx].rstrip(_JAVA_WS)
    if not before.endswith("/*"):
        return "line" if before.endswith("//") else "text"
    value_start = idx + len(key) + 1
    end = text.find("*/", value_start)
    if end < 0:
        return "open"
    raw = text[value_start:end]
    lead = len(raw) - len(raw.lstrip(_JAVA_WS))
    return DirectiveMatch(key, raw.strip(_JAVA_WS), idx, value_start + lead, end)


def find_comment_directive(text: str, key: str) -> DirectiveMatch | None:
    """Find a comment directive the way Iris does.

    Only the **last** occurrence of ``KEY:`` counts. The text before it, trimmed, must end with
    ``/*`` (so ``/*KEY:`` works too); the value runs to the next ``*/``. If the last occurrence fails
    either test there is no directive, even when an earlier one would have been valid.

    Args:
        text: The whole preprocessed source (lines joined with ``\\n``).
        key: ``"RENDERTARGETS"``, ``"DRAWBUFFERS"``, ``"DEPTH_TEST"``, …

    Returns:
        The match, or None when the source holds no such directive.

    Examples:
        >>> find_comment_directive("x /*DRAWBUFFERS:12*/", "DRAWBUFFERS").value
        '12'
        >>> find_comment_directive("// DRAWBUFFERS:12", "DRAWBUFFERS") is None
        True
    """
    idx = text.rfind(key + ":")
    if idx < 0:
        return None
    found = _match_at(text, key, idx)
    return found if isinstance(found, DirectiveMatch) else None


def _occurrences(text: str, key: str) -> list[int]:
    needle = key + ":"
    out, idx = [], text.find(needle)
    while idx >= 0:
        out.append(idx)
        idx = text.find(needle, idx + 1)
    return out


@dataclass(frozen=True, slots=True)
class CommentDirectives:
    """The comment directives of one fragment source (None everywhere = nothing declared).

    Attributes:
        draw_buffers: Colour targets written, in fragment-output order; None when not declared.
        draw_buffers_key: ``"RENDERTARGETS"`` or ``"DRAWBUFFERS"``, whichever decided.
        depth_test: One of :data:`DEPTH_TESTS` (``"OFF"`` disables the test).
        depth_write: Whether depth is written.
        cull_face: One of :data:`CULL_FACES`.
        blend_op: One of :data:`BLEND_OPS`.
        spans: Directive key → span from the key to the end of its value.
    """

    draw_buffers: tuple[int, ...] | None = None
    draw_buffers_key: str | None = None
    depth_test: str | None = None
    depth_write: bool | None = None
    cull_face: str | None = None
    blend_op: str | None = None
    spans: dict[str, Span] = field(default_factory=dict)


def _locate_directive(joined: _Joined, key: str, diags: Diagnostics) -> DirectiveMatch | None:
    """Iris's search for one key, plus warnings for the directives that search silently drops."""
    text = joined.text
    places = _occurrences(text, key)
    if not places:
        return None
    last = _match_at(text, key, places[-1])
    last_span = joined.span(places[-1], places[-1] + len(key))
    if last == "line":
        diags.emit(
            "EP177",
            last_span,
            f"`{key}` directive in a line comment is ignored",
            help=f"Write it as a block comment: `/* {key}: … */`",
        )
    elif last == "open":
        diags.emit(
            "EP177",
            last_span,
            f"`{key}` directive has no closing `*/`",
            help="Close the comment with `*/` after the value",
        )
    for idx in places[:-1]:
        earlier = _match_at(text, key, idx)
        if not isinstance(earlier, DirectiveMatch):
            continue
        reason = (
            "a later one overrides it"
            if isinstance(last, DirectiveMatch)
            else "a later occurrence of `" + key + ":` is not a directive"
        )
        diags.emit(
            "EP176",
            joined.span(idx, idx + len(key)),
            f"`{key}` directive is ignored because {reason}",
            notes=(f"only the last `{key}:` of the source counts, here {last_span}",),
        )
    return last if isinstance(last, DirectiveMatch) else None


def _directive_span(joined: _Joined, match: DirectiveMatch) -> Span:
    end = match.value_offset + len(match.value) if match.value else match.key_offset + len(match.key)
    return joined.span(match.key_offset, end)


def _parse_body(
    start: str, match: DirectiveMatch, joined: _Joined, diags: Diagnostics, message: str, help: str
) -> Tree | None:
    try:
        return _parser().parse(match.value, start=start)
    except UnexpectedInput as exc:
        at = match.value_offset + _error_offset(exc, match.value)
        bad = joined.text[at] if at < len(joined.text) else ""
        diags.emit(
            "EP172",
            joined.span(at, at + 1),
            message,
            help=help,
            notes=(f"unexpected `{bad}`",) if bad.strip() else (),
        )
        return None


def _check_index(
    value: int, seen: set[int], span: Span, key: str, diags: Diagnostics
) -> bool:
    if not 0 <= value < MAX_COLOR_BUFFERS:
        diags.emit(
            "EP171",
            span,
            f"Render target index {value} is out of range",
            help=f"Use a colortex index from 0 to {MAX_COLOR_BUFFERS - 1}",
        )
        return False
    if value in seen:
        message = f"Render target {value} is listed twice in `{key}`"
        diags.emit("EP173", span, message, help="Remove the repeated index")
        return False
    seen.add(value)
    return True


def _warn_spaces(match: DirectiveMatch, joined: _Joined, diags: Diagnostics) -> None:
    inner = re.search(r"[\x00-\x20]", match.value)
    if inner is None:
        return
    at = match.value_offset + inner.start()
    if match.key == "RENDERTARGETS":
        compact = ",".join(part.strip(_JAVA_WS) for part in match.value.split(","))
        message = f"Iris rejects the spaces in `RENDERTARGETS: {match.value}`"
        suggestion = f"RENDERTARGETS: {compact}"
    else:
        compact = re.sub(r"[\x00-\x20]+", "", match.value)
        message = f"Iris reads each space in `DRAWBUFFERS:{match.value}` as an invalid buffer"
        suggestion = f"DRAWBUFFERS:{compact}"
    diags.emit("EP170", joined.span(at, at + 1), message, help=f"Write `{suggestion}`")


def _render_targets(match: DirectiveMatch, joined: _Joined, diags: Diagnostics) -> tuple[int, ...] | None:
    tree = _parse_body(
        "render_targets",
        match,
        joined,
        diags,
        f"Malformed `RENDERTARGETS` value `{match.value}`",
        "Write a comma-separated list of colortex indices such as `0,3,4`",
    )
    if tree is None:
        return None
    _warn_spaces(match, joined, diags)
    out: list[int] = []
    seen: set[int] = set()
    for token in tree.children:
        if token is None:
            continue
        start = match.value_offset + token.start_pos
        span = joined.span(start, start + len(token))
        # Integer.parseInt takes an optional sign and digits, nothing else.
        if not re.fullmatch(r"[+-]?[0-9]+", token):
            diags.emit(
                "EP172",
                span,
                f"`{token}` in `RENDERTARGETS` is not a render target index",
                help="Write whole colortex indices such as `0,3,4`",
            )
            return None
        if _check_index(int(token), seen, span, "RENDERTARGETS", diags):
            out.append(int(token))
    return tuple(out)


def _draw_buffers(match: DirectiveMatch, joined: _Joined, diags: Diagnostics) -> tuple[int, ...] | None:
    help = "Write one digit per buffer such as `034`, or `RENDERTARGETS: 0,3,4`"
    message = f"Malformed `DRAWBUFFERS` value `{match.value}`"
    tree = _parse_body("draw_buffers", match, joined, diags, message, help)
    if tree is None:
        return None
    _warn_spaces(match, joined, diags)
    out: list[int] = []
    seen: set[int] = set()
    for token in tree.children:
        for i, char in enumerate(token):
            at = match.value_offset + token.start_pos + i
            if char not in "0123456789":
                diags.emit(
                    "EP172",
                    joined.span(at, at + 1),
                    f"Unexpected `{char}` in `DRAWBUFFERS`; every character is one buffer",
                    help=help,
                )
                return None
            if _check_index(int(char), seen, joined.span(at, at + 1), "DRAWBUFFERS", diags):
                out.append(int(char))
    return tuple(out)


def _word(
    match: DirectiveMatch, joined: _Joined, diags: Diagnostics, allowed: Sequence[str]
) -> str | None:
    tree = _parse_body(
        "word",
        match,
        joined,
        diags,
        f"`{match.key}` takes one word, found `{match.value}`",
        "Use one of " + ", ".join(f"`{w}`" for w in allowed),
    )
    if tree is None:
        return None
    token = tree.children[0]
    word = token.upper()
    if word in allowed:
        return word
    start = match.value_offset + token.start_pos
    near = difflib.get_close_matches(word, allowed, n=1, cutoff=0.6)
    diags.emit(
        "EP175",
        joined.span(start, start + len(token)),
        f"Unknown `{match.key}` value `{token}`",
        help=f"Did you mean `{near[0]}`?" if near else "Use one of " + ", ".join(f"`{w}`" for w in allowed),
    )
    return None


def read_comment_directives(lines: Sequence[SourceLine], diags: Diagnostics) -> CommentDirectives:
    """Read the comment directives of one fragment source.

    Draw buffers follow Iris: the last ``RENDERTARGETS:`` / ``DRAWBUFFERS:`` occurrence decides, and
    of the two keys the one found later in the source wins. The seed's render-state directives use
    the same search; their words are case-insensitive and returned in upper case.

    Args:
        lines: The preprocessed active fragment source, comments kept.
        diags: Collector for problems; nothing is raised for bad input.

    Returns:
        What was declared; fields stay None for directives that are absent or unreadable.
    """
    joined = _Joined(lines)
    spans: dict[str, Span] = {}
    found = {key: _locate_directive(joined, key, diags) for key in ("RENDERTARGETS", "DRAWBUFFERS")}
    winner: DirectiveMatch | None = None
    rt, db = found["RENDERTARGETS"], found["DRAWBUFFERS"]
    if rt and db:
        winner, loser = (rt, db) if rt.key_offset > db.key_offset else (db, rt)
        diags.emit(
            "EP176",
            _directive_span(joined, loser),
            f"`{loser.key}` directive is ignored because the later `{winner.key}` overrides it",
            notes=(f"`{winner.key}` is at {_directive_span(joined, winner)}",),
        )
    else:
        winner = rt or db

    draw_buffers = None
    if winner is not None:
        spans[winner.key] = _directive_span(joined, winner)
        reader = _render_targets if winner.key == "RENDERTARGETS" else _draw_buffers
        draw_buffers = reader(winner, joined, diags)
        if draw_buffers == ():
            diags.emit(
                "EP174",
                spans[winner.key],
                f"`{winner.key}` lists no render targets",
                notes=("Iris fails to load a composite, deferred or final pass without a colour output",),
            )

    words: dict[str, object] = {}
    for key, allowed in (
        ("DEPTH_TEST", DEPTH_TESTS),
        ("DEPTH_WRITE", ("TRUE", "FALSE")),
        ("CULLFACE", CULL_FACES),
        ("BLEND", BLEND_OPS),
    ):
        match = _locate_directive(joined, key, diags)
        if match is None:
            continue
        spans[key] = _directive_span(joined, match)
        words[key] = _word(match, joined, diags, allowed)

    depth_write = words.get("DEPTH_WRITE")
    return CommentDirectives(
        draw_buffers=draw_buffers,
        draw_buffers_key=winner.key if winner else None,
        depth_test=words.get("DEPTH_TEST"),  # type: ignore[arg-type]
        depth_write=None if depth_write is None else depth_write == "TRUE",
        cull_face=words.get("CULLFACE"),  # type: ignore[arg-type]
        blend_op=words.get("BLEND"),  # type: ignore[arg-type]
        spans=spans,
    )


# ---------------------------------------------------------------------------------------------------
# 2. Const directives: the line scan


@dataclass(frozen=True, slots=True)
class ConstDirective:
    """One ``const TYPE NAME = VALUE;`` line found by the scan.

    Attributes:
        type: The declared type as written (``"float"``, or an HLSL spelling such as ``"float4"``).
        name: The constant's name.
        value: The text between ``=`` and ``;`` after macro expansion, trimmed.
        span: From the name to the end of the value in the real source line.
    """

    type: str
    name: str
    value: str
    span: Span


# The types Iris recognises, plus the HLSL spellings the seed's ShaderBundles use for the same
# consumers (its rt_formats example declares `const float4 colortex1ClearColor = float4(...)`).
_TYPE_KINDS = {
    "int": "int",
    "float": "float",
    "vec2": "vec2",
    "ivec3": "ivec3",
    "vec4": "vec4",
    "bool": "bool",
    "float2": "vec2",
    "int3": "ivec3",
    "float4": "vec4",
}
_KEY_RE = re.compile(r"[A-Za-z0-9_]+")


def _scan_line(text: str) -> tuple[str, str, str] | None:
    """Iris's const-directive test for one line: (type, name, value) or None."""
    if "const" not in text or "=" not in text or ";" not in text:
        return None
    rest = text.strip(_JAVA_WS)
    if not rest.startswith("const") or len(rest) < 6 or not rest[5].isspace():
        return None
    rest = rest[5:].lstrip()
    for type_name in _TYPE_KINDS:
        n = len(type_name)
        if rest.startswith(type_name) and len(rest) > n and rest[n].isspace():
            break
    else:
        return None
    rest = rest[n:]
    eq = rest.find("=")
    if eq < 0:
        return None
    name = rest[:eq].strip()
    if not _KEY_RE.fullmatch(name):
        return None
    after = rest[eq + 1 :]
    semi = after.find(";")
    if semi < 0:
        return None
    return type_name, name, after[:semi].strip()


def scan_const_directives(lines: Sequence[SourceLine], expanded: Sequence[str]) -> list[ConstDirective]:
    """Find every const-directive candidate line, the way Iris scans (IRIS-FORMAT.md §4.1).

    Each line is tested on its own, so lines inside ``/* … */`` count too (that is how
    ``/* const int colortex0Format = RGBA16F; */`` blocks work, with ``const`` at the line start).
    Every ``const`` of a recognised type is returned, directive name or not; the dispatchers decide.

    Args:
        lines: The verbatim active lines (for positions).
        expanded: The same lines with macros expanded (what is scanned).

    Returns:
        The candidates in source order.
    """
    out: list[ConstDirective] = []
    for line, text in zip(lines, expanded):
        found = _scan_line(text)
        if found is None:
            continue
        type_name, name, value = found
        raw = line.text
        hit = re.search(r"(?<![A-Za-z0-9_])" + re.escape(name) + r"(?![A-Za-z0-9_])", raw)
        if hit is None:
            # The name came out of a macro; point at the start of the line's code instead.
            start = len(raw) - len(raw.lstrip())
            out.append(ConstDirective(type_name, name, value, Span(line.path, line.line, start + 1)))
            continue
        semi = raw.find(";", hit.end())
        # The span runs to the end of the value; spaces before `;` are not part of it.
        end = len(raw[:semi].rstrip()) if semi >= 0 else hit.end()
        span = Span(line.path, line.line, hit.start() + 1, line.line, end + 1)
        out.append(ConstDirective(type_name, name, value, span))
    return out


# ---------------------------------------------------------------------------------------------------
# 2b. Const directives: the names and what they set


@dataclass(frozen=True, slots=True)
class _Setting:
    canonical: str  # the directive's canonical name (aliases resolve to it), key of `spans`
    kind: str  # value kind: int float bool vec2 ivec3 vec4 format
    scope: str  # colortex depthtex shadowtex shadowcolor shadow pack program
    index: int | None  # target index for the per-target scopes
    field: str  # key in the target dict, the shadow/pack dict, or the program result


_TARGET_COUNTS = {"colortex": MAX_COLOR_BUFFERS, "depthtex": 3, "shadowtex": 2, "shadowcolor": 8}


def _build_settings() -> dict[str, _Setting]:
    table: dict[str, _Setting] = {}

    def add(names: Sequence[str], setting: _Setting) -> None:
        for name in names:
            table[name] = setting

    for n in range(MAX_COLOR_BUFFERS):
        prefixes = [f"colortex{n}"] + ([LEGACY_COLOR_NAMES[n]] if n < len(LEGACY_COLOR_NAMES) else [])
        for suffix, kind, scope, fld in (
            ("Format", "format", "colortex", "format"),
            ("Clear", "bool", "colortex", "clear"),
            ("ClearColor", "vec4", "colortex", "clear_color"),
            ("MipmapEnabled", "bool", "program", "mipmap"),
        ):
            add([p + suffix for p in prefixes], _Setting(f"colortex{n}{suffix}", kind, scope, n, fld))
    for n in range(3):
        add([f"depthtex{n}Format"], _Setting(f"depthtex{n}Format", "format", "depthtex", n, "format"))
    for n in range(2):
        add([f"shadowtex{n}Format"], _Setting(f"shadowtex{n}Format", "format", "shadowtex", n, "format"))
    for n in range(8):
        for suffix, kind, fld in (
            ("Format", "format", "format"),
            ("Clear", "bool", "clear"),
            ("ClearColor", "vec4", "clear_color"),
        ):
            add([f"shadowcolor{n}{suffix}"], _Setting(f"shadowcolor{n}{suffix}", kind, "shadowcolor", n, fld))
        # Iris registers these per-index names in a loop over a map that is still empty at that point,
        # so in practice it never reads them (IRIS-FORMAT.md §4.4). OptiFine documents them and the
        # meaning is plain, so enigma-pack implements them.
        add(
            [f"shadowcolor{n}Mipmap", f"shadowColor{n}Mipmap"],
            _Setting(f"shadowcolor{n}Mipmap", "bool", "shadow", None, f"shadowcolor{n}Mipmap"),
        )
        add(
            [f"shadowcolor{n}Nearest", f"shadowColor{n}Nearest", f"shadowColor{n}MinMagNearest"],
            _Setting(f"shadowcolor{n}Nearest", "bool", "shadow", None, f"shadowcolor{n}Nearest"),
        )

    def scalar(scope: str, kind: str, *names: str) -> None:
        canonical = names[0]
        add(names, _Setting(canonical, kind, scope, None, canonical))

    scalar("shadow", "int", "shadowMapResolution")
    for name in (
        "shadowMapFov",
        "shadowDistance",
        "shadowNearPlane",
        "shadowFarPlane",
        "voxelDistance",
        "entityShadowDistanceMul",
        "shadowDistanceRenderMul",
        "shadowIntervalSize",
    ):
        scalar("shadow", "float", name)
    for name in (
        "shadowHardwareFiltering",
        "shadowHardwareFiltering0",
        "shadowHardwareFiltering1",
        "generateShadowMipmap",
        "generateShadowColorMipmap",
        "shadowtex1Mipmap",
    ):
        scalar("shadow", "bool", name)
    scalar("shadow", "bool", "shadowtex0Mipmap", "shadowtexMipmap")
    scalar("shadow", "bool", "shadowtex0Nearest", "shadowtexNearest", "shadow0MinMagNearest")
    scalar("shadow", "bool", "shadowtex1Nearest", "shadow1MinMagNearest")

    scalar("pack", "int", "noiseTextureResolution")
    for name in (
        "sunPathRotation",
        "ambientOcclusionLevel",
        "wetnessHalflife",
        # Iris's handler for drynessHalflife stores the value into the *wetness* half-life (a
        # copy-paste slip, IRIS-FORMAT.md §4.4), so in Iris this directive overwrites
        # wetnessHalflife and the dryness half-life stays 200. We implement the evident intent: the
        # value is the dryness half-life.
        "drynessHalflife",
        "eyeBrightnessHalflife",
        "centerDepthHalflife",
    ):
        scalar("pack", "float", name)

    add(["workGroups"], _Setting("workGroups", "ivec3", "program", None, "work_groups"))
    add(["workGroupsRender"], _Setting("workGroupsRender", "vec2", "program", None, "work_groups_render"))
    return table


_SETTINGS: dict[str, _Setting] = _build_settings()
_SETTINGS_BY_LOWER: dict[str, str] = {name.lower(): name for name in _SETTINGS}
_TARGET_NAME_RE = re.compile(
    r"(colortex|depthtex|shadowtex|shadowcolor|shadowColor)([0-9]+)"
    r"(Format|Clear|ClearColor|MipmapEnabled|Mipmap|Nearest|MinMagNearest)"
)
_POSITIVE = frozenset({"shadowMapResolution", "noiseTextureResolution"})

_KIND_WORDS = {
    "int": "an integer",
    "float": "a number",
    "bool": "`true` or `false`",
    "vec2": "a `vec2(x, y)`",
    "ivec3": "an `ivec3(x, y, z)` of integers",
    "vec4": "a `vec4(r, g, b, a)`",
    "format": "a format name",
}
_KIND_EXAMPLES = {
    "int": "2048",
    "float": "128.0",
    "bool": "true",
    "vec2": "vec2(0.5, 0.5)",
    "ivec3": "ivec3(16, 16, 1)",
    "vec4": "vec4(0.0, 0.0, 0.0, 1.0)",
    "format": "RGBA16F",
}
_VECTOR_SIZES = {"vec2": 2, "ivec3": 3, "vec4": 4}

_IGNORED = object()


@dataclass
class DirectiveState:
    """Pack-wide const-directive settings, accumulated over every scanned source (later wins).

    Only what a directive set is present; defaults belong to whoever consumes the state.

    Attributes:
        colortex: Index → ``{"format", "clear", "clear_color", "spans"}`` (only the keys that were set;
            ``spans`` maps each of them to the directive's span).
        depthtex: Index → ``{"format", "spans"}``.
        shadowtex: Index → ``{"format", "spans"}``.
        shadowcolor: Index → ``{"format", "clear", "clear_color", "spans"}``.
        shadow: Canonical Iris name → value (``shadowMapResolution``, ``shadowtex0Nearest``, …).
        pack: Canonical name → value (``noiseTextureResolution``, ``sunPathRotation``, half-lives, …).
        spans: Canonical directive name (``colortex1Format`` even when written ``gdepthFormat``) → span.
    """

    colortex: dict[int, dict] = field(default_factory=dict)
    depthtex: dict[int, dict] = field(default_factory=dict)
    shadowtex: dict[int, dict] = field(default_factory=dict)
    shadowcolor: dict[int, dict] = field(default_factory=dict)
    shadow: dict[str, object] = field(default_factory=dict)
    pack: dict[str, object] = field(default_factory=dict)
    spans: dict[str, Span] = field(default_factory=dict)


def _java_number(text: str) -> float:
    # Float.parseFloat's optional f/F/d/D suffix; Python's float() reads the rest alike. Values stay
    # float64 (Java rounds to float32) so the manifest shows the number the author wrote.
    return float(text[:-1] if text[-1] in "fFdD" else text)


def _integer(text: str) -> tuple[int, str | None] | None:
    if re.fullmatch(r"[+-]?[0-9]+", text):
        value, note = int(text), None
    else:
        number = _java_number(text)
        if not (math.isfinite(number) and number.is_integer()):
            return None
        value, note = int(number), f"Iris reads it with `Integer.parseInt`, which rejects `{text}`"
    # Integer.parseInt fails outside 32 bits; keeping that bound also keeps absurd sizes out.
    return (value, note) if -(2**31) <= value < 2**31 else None


def _convert(kind: str, value: str) -> tuple[object, str | None] | None:
    """Read a const value as ``kind``: (value, why Iris could not) or None when it has no such meaning."""
    try:
        tree = _parser().parse(value, start="const_value")
    except UnexpectedInput:
        return None
    parts = [c for c in tree.children if c is not None]
    if kind == "format":
        # A number is no format either, but it gets the unknown-format error with a suggestion.
        return (str(parts[0]), None) if tree.data in ("name", "number") else None
    if kind == "bool":
        # Iris compares with exactly `true` / `false`, as GLSL spells them.
        return (parts[0] == "true", None) if tree.data == "name" and parts[0] in ("true", "false") else None
    if kind in ("int", "float"):
        if tree.data != "number":
            return None
        if kind == "int":
            return _integer(parts[0])
        number = _java_number(parts[0])
        return (number, None) if math.isfinite(number) else None
    size = _VECTOR_SIZES[kind]
    if tree.data != "call" or _TYPE_KINDS.get(parts[0]) != kind:
        return None
    args = parts[1:]
    notes: list[str] = []
    if parts[0] != kind:
        notes.append(f"Iris only reads values that start with `{kind}(`")
    if len(args) == 1 and size > 1:
        args = args * size
        notes.append(f"Iris needs all {size} components and fails to load the pack on `{value}`")
    if len(args) != size:
        return None
    items: list[object] = []
    for arg in args:
        if kind == "ivec3":
            read = _integer(arg)
            if read is None:
                return None
            items.append(read[0])
            if read[1]:
                notes.append(read[1])
        else:
            number = _java_number(arg)
            if not math.isfinite(number):
                return None
            items.append(number)
    return tuple(items), (notes[0] if notes else None)


def _read_value(setting: _Setting, directive: ConstDirective, diags: Diagnostics) -> object:
    """The directive's value for its setting, with type warnings; ``_IGNORED`` when unusable."""
    declared = _TYPE_KINDS.get(directive.type, directive.type)
    expected = "int" if setting.kind == "format" else setting.kind
    converted = _convert(setting.kind, directive.value)
    if converted is None:
        if directive.value:
            problem = f"`{directive.value}` is not {_KIND_WORDS[setting.kind]}"
        else:
            problem = "it has no value"
        diags.emit(
            "EP179",
            directive.span,
            f"Const directive `{directive.name}` is ignored: {problem}",
            help=f"Write a literal such as `{_KIND_EXAMPLES[setting.kind]}`",
        )
        return _IGNORED
    value, iris_problem = converted
    if declared != expected or directive.type != declared:
        diags.emit(
            "EP178",
            directive.span,
            f"Iris ignores `const {directive.type} {directive.name}`; it must be declared `const {expected}`",
            help=f"Declare it `const {expected} {directive.name}`",
        )
    elif iris_problem:
        diags.emit(
            "EP180",
            directive.span,
            f"Iris cannot read `{directive.value}` as the value of `{directive.name}`",
            notes=(iris_problem,),
            help=f"Write it as `{_iris_spelling(setting.kind, value)}`",
        )
    return value


def _iris_spelling(kind: str, value: object) -> str:
    if kind == "int":
        return str(value)
    if isinstance(value, tuple):
        return f"{kind}({', '.join(str(v) for v in value)})"
    return str(value)


@functools.lru_cache(maxsize=1)
def _settings_by_length() -> dict[int, tuple[str, ...]]:
    out: dict[int, list[str]] = {}
    for n in _SETTINGS:
        out.setdefault(len(n), []).append(n)
    return {k: tuple(v) for k, v in out.items()}


def _check_unknown(directive: ConstDirective, diags: Diagnostics) -> None:
    """Diagnose a name that is no directive but evidently meant one (out-of-range index, near miss)."""
    name = directive.name
    target = _TARGET_NAME_RE.fullmatch(name)
    if target is not None:
        family = target.group(1).lower()
        count = _TARGET_COUNTS[family]
        if int(target.group(2)) >= count:
            # Iris silently ignores such a const (it is no directive), so this is a warning; a draw
            # buffer index out of range (a comment directive) stays an error (EP171).
            diags.emit(
                "EP186",
                directive.span,
                f"Render target index {int(target.group(2))} in `{name}` is out of range; the directive is ignored",
                help=f"Use a `{family}` index from 0 to {count - 1}",
            )
            return
    declared = _TYPE_KINDS.get(directive.type)
    candidate = _SETTINGS_BY_LOWER.get(name.lower())
    if candidate is None:
        lower = name.lower()
        # A typo keeps the length within one and (nearly always) the first letter: a cheap
        # prefilter before difflib, which is slow over hundreds of consts.
        similar = [
            n for k in (len(name) - 1, len(name), len(name) + 1) for n in _settings_by_length().get(k, ())
            if n[0].lower() == lower[0]
        ]
        for near in difflib.get_close_matches(name, similar, n=3, cutoff=0.9):
            # Appending to a directive name (`shadowDistanceSq`) is a naming habit, not a typo.
            near_lower = near.lower()
            if not (near_lower.startswith(lower) or lower.startswith(near_lower)):
                candidate = near
                break
    if candidate is None:
        return
    expected = _SETTINGS[candidate].kind
    expected = "int" if expected == "format" else expected
    compatible = declared == expected or {declared, expected} <= {"int", "float"}
    if compatible:
        diags.emit(
            "EP184",
            directive.span,
            f"`{name}` is not a const directive, so it sets nothing",
            help=f"Did you mean `{candidate}`?",
        )


def _known(directive: ConstDirective) -> _Setting | None:
    if directive.type not in _TYPE_KINDS:
        return None
    return _SETTINGS.get(directive.name)


def _format_value(setting: _Setting, directive: ConstDirective, raw: str, diags: Diagnostics) -> object:
    canonical = canonical_format(raw)
    if canonical is None:
        near = difflib.get_close_matches(raw.upper(), format_names(), n=1, cutoff=0.6)
        diags.emit(
            "EP181",
            directive.span,
            f"Unknown format `{raw}` for `{directive.name}`",
            help=f"Did you mean `{near[0]}`?" if near else "Use an Iris format name such as `RGBA16F`",
        )
        return _IGNORED
    wants_depth = setting.scope in ("depthtex", "shadowtex")
    if FORMATS[canonical].depth != wants_depth:
        target = f"{setting.scope}{setting.index}"
        what = "depth" if wants_depth else "colour"
        diags.emit(
            "EP182",
            directive.span,
            f"`{raw}` is not a {what} format, but `{target}` needs one",
            help=f"Use a {what} format such as `{'DEPTH_COMPONENT24' if wants_depth else 'RGBA8'}`",
        )
        return _IGNORED
    return canonical


def apply_const_directives(
    state: DirectiveState, directives: Sequence[ConstDirective], diags: Diagnostics
) -> None:
    """Apply one source's const directives to the pack-wide state, in order (later ones overwrite).

    Per-program names (``colortexNMipmapEnabled``, ``workGroups``, ``workGroupsRender``) are left to
    :func:`program_directives`; constants that are no directive are ignored, except that a misspelt
    or out-of-range directive name gets a diagnostic.

    Args:
        state: The accumulator, updated in place.
        directives: Candidates from :func:`scan_const_directives`, in scan order.
        diags: Collector for problems.
    """
    for directive in directives:
        setting = _known(directive)
        if setting is None:
            _check_unknown(directive, diags)
            continue
        if setting.scope == "program":
            continue
        value = _read_value(setting, directive, diags)
        if value is _IGNORED:
            continue
        if setting.kind == "format":
            value = _format_value(setting, directive, str(value), diags)
            if value is _IGNORED:
                continue
        if setting.canonical in _POSITIVE and isinstance(value, int) and value < 1:
            diags.emit(
                "EP185",
                directive.span,
                f"`{directive.name}` must be positive, found {value}",
                help="Use a positive resolution such as `2048`",
            )
            continue
        clamp = setting.canonical == "ambientOcclusionLevel"
        if clamp and isinstance(value, float) and not 0.0 <= value <= 1.0:
            clamped = min(max(value, 0.0), 1.0)
            diags.emit(
                "EP183",
                directive.span,
                f"`ambientOcclusionLevel` of {value!r} is clamped to {clamped!r}",
                help="Use a value from 0.0 to 1.0",
            )
            value = clamped
        if setting.scope in ("shadow", "pack"):
            getattr(state, setting.scope)[setting.field] = value
        else:
            target = getattr(state, setting.scope).setdefault(setting.index, {})
            target[setting.field] = value
            target.setdefault("spans", {})[setting.field] = directive.span
        state.spans[setting.canonical] = directive.span


def program_directives(directives: Sequence[ConstDirective], diags: Diagnostics) -> dict:
    """Read the per-program const directives of one program (its fragment, or its compute source).

    Args:
        directives: Candidates from :func:`scan_const_directives` for that program's source.
        diags: Collector for problems.

    Returns:
        ``{"mipmap": [...], "work_groups": [x, y, z] | None, "work_groups_render": [sx, sy] | None}``;
        ``mipmap`` lists, sorted, the colortex indices whose ``colortexNMipmapEnabled`` (or legacy alias)
        is true after the last directive.
    """
    mipmap: dict[int, bool] = {}
    result: dict[str, object] = {"mipmap": [], "work_groups": None, "work_groups_render": None}
    for directive in directives:
        setting = _known(directive)
        if setting is None:
            _check_unknown(directive, diags)
            continue
        if setting.scope != "program":
            continue
        value = _read_value(setting, directive, diags)
        if value is _IGNORED:
            continue
        if setting.field == "mipmap":
            mipmap[setting.index] = bool(value)
            continue
        assert isinstance(value, tuple)
        if any(v <= 0 for v in value):
            diags.emit(
                "EP185",
                directive.span,
                f"`{directive.name}` must be positive in every component, found `{directive.value}`",
                help=f"Write e.g. `{_KIND_EXAMPLES[setting.kind]}`",
            )
            continue
        result[setting.field] = list(value)
    result["mipmap"] = sorted(index for index, on in mipmap.items() if on)
    return result


__all__ = [
    "BLEND_OPS",
    "CULL_FACES",
    "DEPTH_TESTS",
    "LEGACY_COLOR_NAMES",
    "MAX_COLOR_BUFFERS",
    "CommentDirectives",
    "ConstDirective",
    "DirectiveMatch",
    "DirectiveState",
    "apply_const_directives",
    "find_comment_directive",
    "program_directives",
    "read_comment_directives",
    "scan_const_directives",
]
