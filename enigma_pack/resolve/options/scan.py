"""Scan one raw source line for what it declares as an option, or tests as a reference.

The scanner is a small cursor in the manner of Iris's ``ParsedString`` helpers; its quirks (Java
``trim``, the number token, single-space splitting of allowed lists) are reproduced on purpose because
packs are written against them. :func:`_scan_line` turns a line's text into a :class:`_LineScan`
(an option, a reference, near-miss references, or a problem), cached by text.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass


def _configurable_consts() -> frozenset[str]:
    names = {
        "shadowMapResolution", "shadowDistance", "voxelDistance", "shadowDistanceRenderMul",
        "entityShadowDistanceMul", "shadowIntervalSize", "generateShadowMipmap",
        "generateShadowColorMipmap", "shadowHardwareFiltering", "shadowtex0Mipmap", "shadowtexMipmap",
        "shadowtex1Mipmap", "shadowtex0Nearest", "shadowtexNearest", "shadow0MinMagNearest",
        "shadowtex1Nearest", "shadow1MinMagNearest", "wetnessHalflife", "drynessHalflife",
        "eyeBrightnessHalflife", "centerDepthHalflife", "sunPathRotation", "ambientOcclusionLevel",
        "superSamplingLevel", "noiseTextureResolution",
    }
    for i in range(8):
        names.update(
            {
                f"shadowcolor{i}Mipmap", f"shadowColor{i}Mipmap", f"shadowcolor{i}Nearest",
                f"shadowColor{i}Nearest", f"shadowcolor{i}MinMagNearest", f"shadowColor{i}MinMagNearest",
                f"shadowHardwareFiltering{i}",
            }
        )
    return frozenset(names)


#: The `const` names that may be options; any other `const` line is plain GLSL.
CONFIGURABLE_CONSTS: frozenset[str] = _configurable_consts()


def _java_trim_bounds(text: str, start: int, end: int) -> tuple[int, int]:
    # Java's String.trim strips every char <= U+0020 (control chars too), nothing else.
    while start < end and text[start] <= " ":
        start += 1
    while end > start and text[end - 1] <= " ":
        end -= 1
    return start, end


def _java_trim(text: str) -> str:
    start, end = _java_trim_bounds(text, 0, len(text))
    return text[start:end]


_JAVA_SPACE_EXCLUDED = frozenset("\u00a0\u2007\u202f")
_JAVA_SPACE_CONTROLS = frozenset("\t\n\x0b\x0c\r\x1c\x1d\x1e\x1f")


def _is_java_whitespace(ch: str) -> bool:
    if ch in _JAVA_SPACE_CONTROLS:
        return True
    return ch.isspace() and ch not in _JAVA_SPACE_EXCLUDED and ch > "\x1f"


def _is_word_char(ch: str) -> bool:
    return ch == "_" or ch.isalpha() or ch.isdecimal()


# What Java's Float.parseFloat accepts once its argument is trimmed: decimal or hex-with-exponent
# literals, NaN/Infinity, an optional sign and an optional f/F/d/D suffix.
_JAVA_FLOAT = re.compile(
    r"[+-]?(?:NaN|Infinity|"
    r"(?:(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
    r"|0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)[pP][+-]?[0-9]+)[fFdD]?)",
    re.ASCII,
)


def _java_parses_float(text: str) -> bool:
    return _JAVA_FLOAT.fullmatch(_java_trim(text)) is not None


class _Cursor:
    """A position inside one trimmed line; offsets stay absolute so spans point into the raw line."""

    __slots__ = ("text", "pos", "end")

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos, self.end = _java_trim_bounds(text, 0, len(text))

    def at_end(self) -> bool:
        return self.pos >= self.end

    def rest(self) -> str:
        return self.text[self.pos : self.end]

    def literal(self, token: str) -> bool:
        if self.text.startswith(token, self.pos, self.end):
            self.pos += len(token)
            return True
        return False

    def whitespace(self) -> bool:
        """Skip whitespace; like Iris, a Java-whitespace first char triggers a Java trim."""
        if self.at_end() or not _is_java_whitespace(self.text[self.pos]):
            return False
        self.pos, self.end = _java_trim_bounds(self.text, self.pos, self.end)
        return True

    def comment(self) -> bool:
        """Skip a `//` comment opener together with any further slashes."""
        if not self.literal("//"):
            return False
        while self.literal("/"):
            pass
        return True

    def _take(self, stop: int) -> tuple[str, int, int]:
        start = self.pos
        self.pos = stop
        return self.text[start:stop], start, stop

    def word(self) -> tuple[str, int, int] | None:
        stop = self.pos
        while stop < self.end and _is_word_char(self.text[stop]):
            stop += 1
        return None if stop == self.pos else self._take(stop)

    def number(self) -> tuple[str, int, int] | None:
        """Iris's number token: run while this char or the next is a digit, then maybe an `f`.

        The run may swallow non-digits next to digits (``a1``, ``1.5.2``); the final check against
        Java's float syntax then rejects most of those, and the caller falls back to a word.
        """
        text, start, end = self.text, self.pos, self.end
        stop = start
        while stop < end:
            if stop + 1 < end:
                if not (text[stop].isdecimal() or text[stop + 1].isdecimal()):
                    break
            elif not text[stop].isdecimal():
                break
            stop += 1
        # The suffix only counts when more text follows it: a line-final `1.0f` stays `1.0` + `f`.
        if stop > start and stop + 1 < end and text[stop] in "fF":
            stop += 1
        if not _java_parses_float(text[start:stop]):
            return None
        return self._take(stop)

    def word_or_number(self) -> tuple[str, int, int] | None:
        return self.number() or self.word()


@dataclass(frozen=True, slots=True)
class _LineOption:
    is_bool: bool
    kind: str  # "define" | "const"
    name: str
    start: int
    end: int
    default: str  # "true"/"false" for booleans
    comment: str | None
    allowed: tuple[str, ...]
    commented: bool  # a boolean `#define` behind a leading `//`


@dataclass(frozen=True, slots=True)
class _Problem:
    code: str
    start: int
    end: int
    message: str
    help: str | None = None


@dataclass(frozen=True, slots=True)
class _LineScan:
    option: _LineOption | None = None
    reference: tuple[str, int, int] | None = None
    # Tests of a name that Iris does not count as references: (name, start, end, how it was written).
    near_references: tuple[tuple[str, int, int, str], ...] = ()
    problem: _Problem | None = None


_EMPTY_SCAN = _LineScan()
_ANNOTATED = re.compile(r"//.*\[.*\]")
_FIRST_LIST = re.compile(r"\[([^\]]*)\]")
_VALUE_LIKE = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)[fF]?|true|false")
_DEFINED = re.compile(r"\bdefined\s*\(?\s*([A-Za-z_]\w*)")
_NEAR_IFDEF = re.compile(r"#\s*ifn?def\s+([A-Za-z_]\w*)")


def _split_allowed(comment: str, default: str) -> tuple[tuple[str, ...], str] | None:
    """Cut the ``[...]`` list out of a comment, as Iris's string options read it.

    Examples:
        >>> _split_allowed("[16 32  64] Rays", "8")
        (('16', '32', '', '64', '8'), 'Rays')
        >>> _split_allowed("no list", "1") is None
        True
    """
    opening = comment.find("[")
    if opening < 0:
        return None
    closing = comment.find("]", opening)
    if closing < 0:
        return None
    inner = comment[opening + 1 : closing]
    # Java's String.split(" ") keeps inner and leading empty entries but drops trailing ones.
    parts = inner.split(" ")
    while len(parts) > 1 and parts[-1] == "":
        parts.pop()
    if inner and all(p == "" for p in parts):
        parts = []
    if default not in parts:
        parts.append(default)
    rest = _java_trim(comment[:opening] + comment[closing + 1 :])
    return tuple(parts), rest


def _comment_text(raw: str) -> str | None:
    text = _java_trim(raw)
    return text or None


def _near_references(text: str) -> tuple[tuple[str, int, int, str], ...]:
    stripped = text.lstrip()
    if not stripped.startswith("#"):
        return ()
    found: list[tuple[str, int, int, str]] = []
    directive = re.match(r"#\s*(\w+)", stripped)
    if directive and directive.group(1) in ("if", "elif"):
        for m in _DEFINED.finditer(text):
            found.append((m.group(1), m.start(1), m.end(1), f"`#{directive.group(1)} defined`"))
    else:
        # `# ifdef X`: the preprocessor accepts the space after `#`, the option scan does not.
        m = _NEAR_IFDEF.search(text)
        if m:
            found.append((m.group(1), m.start(1), m.end(1), "a space between `#` and `ifdef`/`ifndef`"))
    return tuple(found)


@functools.lru_cache(maxsize=65536)
def _scan_line(text: str) -> _LineScan:
    """What one raw source line declares or references (pure, so it is cached by text)."""
    if "#" not in text and "const" not in text:
        return _EMPTY_SCAN
    cur = _Cursor(text)
    if cur.literal("#ifdef") or cur.literal("#ifndef"):
        return _scan_ifdef(cur)
    if cur.literal("const"):
        return _scan_const(cur)
    if "#define" in cur.rest():
        return _scan_define(cur)
    near = _near_references(text)
    return _LineScan(near_references=near) if near else _EMPTY_SCAN


def _scan_ifdef(cur: _Cursor) -> _LineScan:
    if not cur.whitespace():
        return _EMPTY_SCAN
    name = cur.word()
    cur.whitespace()
    if name is None:
        return _EMPTY_SCAN
    if cur.at_end():
        return _LineScan(reference=name)
    how = "an `#ifdef`/`#ifndef` with text after the name"
    return _LineScan(near_references=((name[0], name[1], name[2], how),))


def _scan_const(cur: _Cursor) -> _LineScan:
    line_start = cur.pos - len("const")
    annotated = _ANNOTATED.search(cur.rest()) is not None

    def near_miss(code: str, message: str, help: str | None = None) -> _LineScan:
        # Ordinary GLSL consts fail these checks all the time; only an allowed-values list shows
        # that the author meant an option, so only then is the miss worth a word.
        if not annotated:
            return _EMPTY_SCAN
        return _LineScan(problem=_Problem(code, line_start, cur.end, message, help))

    if not cur.whitespace():
        return _EMPTY_SCAN
    if cur.literal("int") or cur.literal("float"):
        is_bool = False
    elif cur.literal("bool"):
        is_bool = True
    else:
        return near_miss(
            "EP224",
            "Only `int`, `float` and `bool` consts can be options",
            help="Use a `#define` option and build the vector from it",
        )
    if not cur.whitespace():
        return _EMPTY_SCAN
    name = cur.word()
    if name is None:
        return _EMPTY_SCAN
    cur.whitespace()
    if not cur.literal("="):
        return _EMPTY_SCAN
    cur.whitespace()
    value = cur.word_or_number()
    if value is None:
        return near_miss("EP223", f"The value of const `{name[0]}` is not a single word or number")
    cur.whitespace()
    if not cur.literal(";"):
        return near_miss("EP223", f"The value of const `{name[0]}` is not a single word or number")
    cur.whitespace()
    if cur.comment():
        comment: str | None = _java_trim(cur.rest())
    elif not cur.at_end():
        return _EMPTY_SCAN
    else:
        comment = None
    configurable = name[0] in CONFIGURABLE_CONSTS
    if not configurable:
        listed = _FIRST_LIST.search(comment or "")
        entries = [e for e in listed.group(1).split(" ") if e] if listed else []
        if not entries or not (value[0] in entries or all(_VALUE_LIKE.fullmatch(e) for e in entries)):
            # A bracketed word that is neither this const's value nor a list of values (`[RGB]
            # previous colour`) is a comment, not an option the author meant.
            return _EMPTY_SCAN
        return near_miss(
            "EP224",
            f"`{name[0]}` is not a configurable const, so its allowed-values list is ignored",
            help="Use a `#define` option, or one of the shadow/lighting const names Iris allows",
        )
    if is_bool:
        if value[0] not in ("true", "false"):
            return _LineScan(
                problem=_Problem(
                    "EP225",
                    value[1],
                    value[2],
                    f"Const bool `{name[0]}` has value `{value[0]}` instead of `true` or `false`",
                    help="Write `true` or `false`",
                )
            )
        return _LineScan(
            option=_LineOption(
                True, "const", name[0], name[1], name[2], value[0], _comment_text(comment or ""), (), False
            )
        )
    if comment is None:
        return _EMPTY_SCAN
    split = _split_allowed(comment, value[0])
    if split is None:
        if "[" in comment:
            return _LineScan(
                problem=_Problem(
                    "EP222",
                    name[1],
                    cur.end,
                    f"The allowed-values list of `{name[0]}` has no closing `]`",
                    help="Close the list with `]`",
                )
            )
        return _EMPTY_SCAN
    allowed, rest = split
    return _LineScan(
        option=_LineOption(False, "const", name[0], name[1], name[2], value[0], rest or None, allowed, False)
    )


def _scan_define(cur: _Cursor) -> _LineScan:
    line_start = cur.pos
    commented = cur.comment()
    cur.whitespace()
    if not cur.literal("#define"):
        # `#define` somewhere inside prose or after code: not a declaration, and too common to flag.
        return _EMPTY_SCAN
    if not cur.whitespace():
        return _LineScan(
            problem=_Problem(
                "EP221", line_start, cur.end, "Expected whitespace and a name after `#define`",
                help="Write `#define NAME`",
            )
        )
    name = cur.word()
    if name is None:
        return _LineScan(
            problem=_Problem(
                "EP221",
                line_start,
                cur.end,
                "`#define` is not followed by a name, so this line is no option",
                help="Write `#define NAME` or `//#define NAME`",
            )
        )
    took_space = cur.whitespace()
    if cur.at_end():
        return _LineScan(option=_LineOption(True, "define", name[0], name[1], name[2],
                                            "false" if commented else "true", None, (), commented))
    if cur.comment():
        return _LineScan(option=_LineOption(True, "define", name[0], name[1], name[2],
                                            "false" if commented else "true", _comment_text(cur.rest()), (),
                                            commented))
    if not took_space:
        # A function-like macro (`#define F(x) ...`) or similar: plain GLSL.
        return _EMPTY_SCAN
    annotated = _ANNOTATED.search(cur.rest()) is not None
    if commented:
        if not annotated:
            return _EMPTY_SCAN
        return _LineScan(
            problem=_Problem(
                "EP221", name[1], name[2],
                f"`{name[0]}` has a value and a leading `//`, so it is no option",
                help="Remove the leading `//`: only boolean options may be commented out",
            )
        )
    value = cur.word_or_number()
    if value is None:
        return _value_miss(name, cur, annotated)
    # Whitespace before the `//` is optional (`#define X 0//[0]`).
    cur.whitespace()
    if cur.at_end():
        return _EMPTY_SCAN  # a plain constant: `#define PI 3.14`
    if not cur.comment():
        return _value_miss(name, cur, annotated)
    comment = _java_trim(cur.rest())
    split = _split_allowed(comment, value[0])
    if split is None:
        if "[" in comment:
            return _LineScan(
                problem=_Problem(
                    "EP222", name[1], cur.end,
                    f"The allowed-values list of `{name[0]}` has no closing `]`",
                    help="Close the list with `]`",
                )
            )
        return _EMPTY_SCAN
    allowed, rest = split
    return _LineScan(
        option=_LineOption(False, "define", name[0], name[1], name[2], value[0], rest or None, allowed, False)
    )


def _value_miss(name: tuple[str, int, int], cur: _Cursor, annotated: bool) -> _LineScan:
    if not annotated:
        return _EMPTY_SCAN
    return _LineScan(
        problem=_Problem(
            "EP223", name[1], cur.end,
            f"The value of `{name[0]}` is not a single word or number, so it is no option",
            help="Write one word or number between the name and the `//` comment",
        )
    )


def _strip_terminator(line: str) -> tuple[str, str]:
    if line.endswith("\r\n"):
        return line[:-2], "\r\n"
    if line.endswith(("\n", "\r")):
        return line[:-1], line[-1]
    return line, ""

