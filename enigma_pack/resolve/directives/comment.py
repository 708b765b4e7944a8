"""Read the comment directives of one fragment source into draw buffers and render state.

``/* RENDERTARGETS: 0,3 */``, ``/* DRAWBUFFERS:03 */`` and the seed's ``DEPTH_TEST``, ``DEPTH_WRITE``,
``CULLFACE``, ``BLEND`` are found by Iris's text search (the last ``KEY:`` counts), not a parse; their
values are parsed with ``grammars/directives.lark``.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field
from typing import Sequence

from lark import Tree
from lark.exceptions import UnexpectedInput

from ...core.diagnostics import Diagnostics, Span
from ...parse.ast import SourceLine
from .text import (
    _JAVA_WS,
    BLEND_OPS,
    CULL_FACES,
    DEPTH_TESTS,
    MAX_COLOR_BUFFERS,
    _error_offset,
    _Joined,
    _parser,
)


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
