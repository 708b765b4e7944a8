"""Turn annotated `#define`/`const` lines into options, values into a selection, a selection into edits.

The format is Iris's (IRIS-FORMAT.md §6): every line of every file of the include graph is scanned on
its own, *before* preprocessing, for

* ``#define NAME`` / ``//#define NAME`` (optionally followed by ``// comment``): a boolean option whose
  default is "not commented out";
* ``#define NAME VALUE // comment [a b c]``: a string option with an allowed-values list;
* ``const int|float|bool NAME = VALUE; // [a b c]`` for the configurable-const names of
  :data:`CONFIGURABLE_CONSTS`;
* ``#ifdef NAME`` / ``#ifndef NAME`` (nothing after the name): a reference. A boolean only becomes an
  option if its name is referenced somewhere in the pack.

Applying a selection edits those same lines in place (line numbers never move), and profiles
(``profile.NAME=...`` in the original ``shaders.properties``) are named sets of values.

The line scanner is a small cursor in the manner of Iris's ``ParsedString`` helpers; its quirks
(Java ``trim``, the number token, single-space splitting of allowed lists) are reproduced on purpose
because packs are written against them.
"""

from __future__ import annotations

import difflib
import functools
import re
from dataclasses import dataclass, field
from typing import Iterable, Mapping, Sequence

from ..core.diagnostics import Diagnostics, Span
from ..parse.ast import PropEntry

__all__ = [
    "CONFIGURABLE_CONSTS",
    "CHANGED_MARKER",
    "BoolOption",
    "StringOption",
    "OptionSet",
    "Profile",
    "Selection",
    "discover_options",
    "apply_options",
    "parse_profiles",
    "resolve_selection",
    "macro_defines",
]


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


#: The `const` names that may be options (IRIS-FORMAT.md §6.1); any other `const` line is plain GLSL.
CONFIGURABLE_CONSTS: frozenset[str] = _configurable_consts()

#: Comment written after a string `#define` whose value was changed. Iris writes its own marker text
#: there; ours names this tool instead, since no Iris prose goes into our output.
CHANGED_MARKER = "// enigma-pack: changed option"


# --------------------------------------------------------------------------------------------------
# Records


@dataclass(frozen=True, slots=True)
class BoolOption:
    """A boolean option: a `#define` that can be commented out, or a `const bool`.

    Attributes:
        name: The macro or const name.
        default: True when the defining line is not commented out (or the const says `true`).
        comment: The tooltip comment after `//`, or None when there is none (or it is empty).
        kind: ``"define"`` or ``"const"`` (of the first definition when merged).
        locations: Every defining line, in discovery order; the span covers the name.
    """

    name: str
    default: bool
    comment: str | None
    kind: str
    locations: tuple[Span, ...]


@dataclass(frozen=True, slots=True)
class StringOption:
    """An option with a value chosen from an allowed-values list (`#define` or int/float `const`).

    Attributes:
        name: The macro or const name.
        default: The value text as written on the defining line.
        allowed: The allowed values as Iris reads them: split on single spaces (so doubled spaces
            give empty entries), with the default appended when it is not listed.
        comment: The comment with the ``[...]`` list cut out, trimmed; None when that leaves nothing.
        kind: ``"define"`` or ``"const"`` (of the first definition when merged).
        locations: Every defining line, in discovery order; the span covers the name.
    """

    name: str
    default: str
    allowed: tuple[str, ...]
    comment: str | None
    kind: str
    locations: tuple[Span, ...]


@dataclass
class OptionSet:
    """Every option of a pack, after the reference filter and merging.

    Attributes:
        booleans: Boolean options by name.
        strings: String options by name (a separate namespace, as in Iris).
        references: Every ``#ifdef NAME`` / ``#ifndef NAME`` reference by name (options or not).
        ambiguous: Names dropped because their definitions disagree on the default, with every
            definition site; kept so a value given for such a name can be explained.
    """

    booleans: dict[str, BoolOption]
    strings: dict[str, StringOption]
    references: dict[str, tuple[Span, ...]]
    ambiguous: dict[str, tuple[Span, ...]] = field(default_factory=dict)

    def get(self, name: str) -> BoolOption | StringOption | None:
        """The option called ``name`` (booleans first), or None."""
        return self.booleans.get(name) or self.strings.get(name)

    def names(self) -> list[str]:
        """Every option name, booleans first, in discovery order."""
        return list(dict.fromkeys([*self.booleans, *self.strings]))


@dataclass(frozen=True, slots=True)
class Profile:
    """One ``profile.NAME`` of ``shaders.properties``, inheritance already flattened.

    Attributes:
        name: The part of the key after ``profile.``.
        values: Option name -> value (``"true"``/``"false"`` for booleans); only known options.
        disabled_programs: Programs switched off by ``!program.<name>``, inherited ones first.
        span: The key of the entry.
        inherits: The profiles named by ``profile.OTHER`` tokens that exist, in token order.
    """

    name: str
    values: dict[str, str]
    disabled_programs: tuple[str, ...]
    span: Span
    inherits: tuple[str, ...]


@dataclass
class Selection:
    """The option values a build uses.

    Attributes:
        values: Every option name -> effective value (``"true"``/``"false"`` for booleans).
        profile: The profile in effect: the one asked for, else the one the values match (as Iris
            shows it), else None.
        disabled_programs: Programs that profile switches off.
        changed: The values that differ from the defaults.
    """

    values: dict[str, str]
    profile: str | None
    disabled_programs: tuple[str, ...]
    changed: dict[str, str]


# --------------------------------------------------------------------------------------------------
# The line scanner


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


def _span(path: str, line: int, start: int, end: int) -> Span:
    return Span(path, line, start + 1, line, end + 1)


def _did_you_mean(name: str, candidates: Iterable[str]) -> str | None:
    near = difflib.get_close_matches(name, sorted(set(candidates)), n=1, cutoff=0.6)
    return near[0] if near else None


# --------------------------------------------------------------------------------------------------
# Discovery


def discover_options(files: Mapping[str, Sequence[str]], diags: Diagnostics) -> OptionSet:
    """Find every option of a pack in its raw (un-preprocessed) sources.

    Args:
        files: Pack-relative path -> raw lines, for every file of the include graph.
        diags: Receives near-miss notes, ambiguity warnings and unreferenced-toggle notes.

    Returns:
        The merged options; a name whose definitions disagree on the default is left out.
    """
    candidates: list[tuple[_LineOption, Span]] = []
    references: dict[str, list[Span]] = {}
    near: dict[str, list[tuple[Span, str]]] = {}
    for path, lines in files.items():
        for index, raw in enumerate(lines):
            text, _ = _strip_terminator(raw)
            scan = _scan_line(text)
            lineno = index + 1
            if scan.option is not None:
                candidates.append((scan.option, _span(path, lineno, scan.option.start, scan.option.end)))
            if scan.reference is not None:
                name, start, end = scan.reference
                references.setdefault(name, []).append(_span(path, lineno, start, end))
            for name, start, end, how in scan.near_references:
                near.setdefault(name, []).append((_span(path, lineno, start, end), how))
            if scan.problem is not None:
                p = scan.problem
                diags.emit(p.code, _span(path, lineno, p.start, p.end), p.message, help=p.help)

    bool_groups: dict[str, list[tuple[_LineOption, Span]]] = {}
    string_groups: dict[str, list[tuple[_LineOption, Span]]] = {}
    unreferenced: dict[str, tuple[_LineOption, Span]] = {}
    for opt, span in candidates:
        if opt.is_bool:
            if opt.name in references:
                bool_groups.setdefault(opt.name, []).append((opt, span))
            else:
                unreferenced.setdefault(opt.name, (opt, span))
        else:
            string_groups.setdefault(opt.name, []).append((opt, span))

    for name, (opt, span) in unreferenced.items():
        # Only lines that look like user-facing toggles (commented out, or with a tooltip) are worth
        # a note; internal flags tested with `#if defined` are normal GLSL.
        if name in near and (opt.commented or opt.comment is not None):
            site, how = near[name][0]
            diags.emit(
                "EP226",
                span,
                f"`{name}` is no option: the pack never tests it with a bare "
                f"`#ifdef {name}` or `#ifndef {name}`",
                help=f"Add a line `#ifdef {name}` with nothing after the name where it is tested",
                notes=(f"`{site}` tests it with {how}, which does not count",),
            )

    ambiguous: dict[str, tuple[Span, ...]] = {}
    booleans: dict[str, BoolOption] = {}
    for name, group in bool_groups.items():
        merged = _merge(name, group, diags, ambiguous)
        if merged is not None:
            first, comment, locations = merged
            booleans[name] = BoolOption(name, first.default == "true", comment, first.kind, locations)
    strings: dict[str, StringOption] = {}
    for name, group in string_groups.items():
        merged = _merge(name, group, diags, ambiguous)
        if merged is not None:
            first, comment, locations = merged
            strings[name] = StringOption(name, first.default, first.allowed, comment, first.kind, locations)
    return OptionSet(
        booleans=booleans,
        strings=strings,
        references={k: tuple(v) for k, v in references.items()},
        ambiguous=ambiguous,
    )


def _merge(
    name: str,
    group: list[tuple[_LineOption, Span]],
    diags: Diagnostics,
    ambiguous: dict[str, tuple[Span, ...]],
) -> tuple[_LineOption, str | None, tuple[Span, ...]] | None:
    first = group[0][0]
    locations = tuple(dict.fromkeys(span for _, span in group))
    if any(opt.default != first.default for opt, _ in group):
        # Iris drops the name on the first conflict but re-adds it if a third definition follows.
        # We deliberately keep it dropped: a pack author expects a conflict to stay a conflict, and
        # whether the option exists must not depend on the order files happen to be scanned in.
        ambiguous[name] = locations
        notes = tuple(f"`{span}` defaults to `{opt.default}`" for opt, span in group)
        diags.emit(
            "EP220",
            group[0][1],
            f"Option `{name}` has different defaults in different places, so it is no option",
            help=f"Give `{name}` the same default everywhere, or rename one of them",
            notes=notes,
        )
        return None
    comment = next((opt.comment for opt, _ in group if opt.comment is not None), None)
    return first, comment, locations


# --------------------------------------------------------------------------------------------------
# Application


def _bool_value(text: str | None) -> bool | None:
    if text is None:
        return None
    text = text.strip()
    if text in ("true", "1"):
        return True
    if text in ("false", "0"):
        return False
    return None


def _edit_const(line: str, old: str, new: str) -> str:
    # Only the part from the first `=` on is searched, and only its first match is replaced: this
    # is how Iris edits, so `= 128; // [64 128]` changes the value and not the list.
    equals = line.find("=")
    if equals < 0:
        return line
    return line[:equals] + line[equals:].replace(old, new, 1)


def _uncomment(line: str) -> str:
    # Mirrors Iris: a leading Java-whitespace char makes it trim both ends first; then the `//`
    # and any extra slashes go, and the rest (a space after `//` included) is kept verbatim.
    if line and _is_java_whitespace(line[0]):
        line = _java_trim(line)
    if line.startswith("//"):
        line = line[2:].lstrip("/")
    return line


def apply_options(
    path: str, lines: Sequence[str], options: OptionSet, values: Mapping[str, str]
) -> list[str]:
    """Edit one file's option lines to hold the selected values.

    Args:
        path: The file's pack-relative path. Edits depend only on each line's text (as in Iris),
            so a file outside the scanned set is edited the same way.
        lines: The raw lines; a trailing newline on a line is kept.
        options: The pack's options (ambiguous and unreferenced names keep their own defaults).
        values: Option values, e.g. :attr:`Selection.values` or :attr:`Selection.changed`;
            booleans as ``true``/``false`` (``1``/``0`` also read).

    Returns:
        The edited lines, exactly as many as given.
    """
    del path
    out: list[str] = []
    for raw in lines:
        text, terminator = _strip_terminator(raw)
        scan = _scan_line(text)
        opt = scan.option
        if opt is not None:
            text = _edit_line(text, opt, options, values)
        out.append(text + terminator)
    return out


def _edit_line(text: str, opt: _LineOption, options: OptionSet, values: Mapping[str, str]) -> str:
    if opt.is_bool:
        line_default = opt.default == "true"
        chosen = _bool_value(values.get(opt.name)) if opt.name in options.booleans else None
        effective = line_default if chosen is None else chosen
        if opt.kind == "const":
            if effective == line_default:
                return text
            return _edit_const(text, opt.default, "true" if effective else "false")
        # Evaluated for every boolean `#define` line, changed or not, exactly as Iris does: a line
        # that stays off gains another `//`, which is harmless and keeps output identical to Iris's.
        if _java_trim(text).startswith("//") and effective:
            return _uncomment(text)
        if not effective:
            return "//" + text
        return text
    option = options.strings.get(opt.name)
    value = values.get(opt.name)
    if option is None or value is None or value == option.default:
        return text
    if opt.kind == "define":
        # Indentation and the original comment are lost, as in Iris.
        return f"#define {opt.name} {value} {CHANGED_MARKER}"
    return _edit_const(text, opt.default, value)


# --------------------------------------------------------------------------------------------------
# Profiles


@dataclass(frozen=True, slots=True)
class _Token:
    text: str
    span: Span


def _tokens(entry: PropEntry) -> list[_Token]:
    vs = entry.value_span
    single_line = vs.end_line is None or vs.end_line == vs.line
    out = []
    for m in re.finditer(r"\S+", entry.value):
        if single_line:
            span = Span(vs.path, vs.line, vs.column + m.start(), vs.line, vs.column + m.end())
        else:
            span = vs
        out.append(_Token(m.group(), span))
    return out


_MAX_PROFILE_DEPTH = 256


def parse_profiles(
    entries: Sequence[PropEntry], options: OptionSet, diags: Diagnostics
) -> dict[str, Profile]:
    """Read the ``profile.*`` entries of the original ``shaders.properties``.

    Tokens are split on runs of whitespace: ``!program.<prog>`` disables a program, ``profile.OTHER``
    inherits, ``!OPT`` sets false, ``OPT=val`` / ``OPT:val`` set a value, a bare ``OPT`` sets a
    boolean true. Inherited values come first and the profile's own tokens override them, later
    tokens overriding earlier ones.

    Args:
        entries: Every entry of the un-preprocessed file (other keys are ignored).
        options: The pack's options, to check names and values.
        diags: Receives unknown names, bad values and inheritance errors.

    Returns:
        Profiles by name, in first-occurrence order of their keys.
    """
    raw: dict[str, PropEntry] = {}
    for entry in entries:
        if not entry.key.startswith("profile."):
            continue
        name = entry.key[len("profile.") :]
        if not name:
            diags.emit(
                "EP237", entry.key_span, "Profile key `profile.` has no name", help="Write `profile.NAME=...`"
            )
            continue
        # Java properties: a repeated key keeps its first position and takes the last value, which
        # is exactly what re-assigning a dict key does.
        raw[name] = entry

    done: dict[str, Profile] = {}
    stack: list[str] = []

    def flatten(name: str) -> Profile:
        if name in done:
            return done[name]
        entry = raw[name]
        stack.append(name)
        values: dict[str, str] = {}
        disabled: list[str] = []
        inherits: list[str] = []
        own_values: dict[str, str] = {}
        own_disabled: list[str] = []
        for tok in _tokens(entry):
            t = tok.text
            if t.startswith("!program."):
                program = t[len("!program.") :]
                if program:
                    own_disabled.append(program)
            elif t.startswith("profile."):
                parent = t[len("profile.") :]
                if parent not in raw:
                    near = _did_you_mean(parent, raw)
                    diags.emit(
                        "EP234",
                        tok.span,
                        f"Profile `{name}` inherits unknown profile `{parent}`",
                        help=(
                            f"Did you mean `{near}`?" if near else f"Define it with a `profile.{parent}=` line"
                        ),
                    )
                elif parent in stack:
                    cycle = " -> ".join(f"`{p}`" for p in [*stack[stack.index(parent) :], parent])
                    diags.emit(
                        "EP232",
                        tok.span,
                        f"Profile inheritance cycle {cycle}",
                        help=f"Remove `profile.{parent}` from `profile.{name}`",
                    )
                elif len(stack) >= _MAX_PROFILE_DEPTH:
                    # Recursion would otherwise overflow Python's stack on a hostile chain.
                    diags.emit(
                        "EP232",
                        tok.span,
                        f"Profile `{name}` nests inheritance deeper than {_MAX_PROFILE_DEPTH} levels",
                        help="Flatten the profile chain",
                    )
                else:
                    inherited = flatten(parent)
                    inherits.append(parent)
                    values.update(inherited.values)
                    disabled.extend(inherited.disabled_programs)
            elif t.startswith("!"):
                _profile_value(t[1:], "false", tok.span, name, options, own_values, diags, negated=True)
            elif "=" in t or ":" in t:
                cut = t.find("=") if "=" in t else t.find(":")
                _profile_value(t[:cut], t[cut + 1 :], tok.span, name, options, own_values, diags)
            else:
                _profile_value(t, "true", tok.span, name, options, own_values, diags, bare=True)
        values.update(own_values)
        disabled.extend(own_disabled)
        stack.pop()
        profile = Profile(
            name=name,
            values=values,
            disabled_programs=tuple(dict.fromkeys(disabled)),
            span=entry.key_span,
            inherits=tuple(inherits),
        )
        done[name] = profile
        return profile

    for name in raw:
        flatten(name)
    return {name: done[name] for name in raw}


def _profile_value(
    opt_name: str,
    value: str,
    span: Span,
    profile: str,
    options: OptionSet,
    out: dict[str, str],
    diags: Diagnostics,
    *,
    negated: bool = False,
    bare: bool = False,
) -> None:
    if opt_name in options.booleans:
        if negated or bare:
            out[opt_name] = value
            return
        normalised = _normalise_bool(opt_name, value, span, diags)
        if normalised is None:
            diags.emit(
                "EP235",
                span,
                f"Profile `{profile}` gives boolean option `{opt_name}` the value `{value}`",
                help="Write `true` or `false`",
            )
            return
        out[opt_name] = normalised
        return
    option = options.strings.get(opt_name)
    if option is not None:
        if negated or bare:
            written = f"!{opt_name}" if negated else opt_name
            diags.emit(
                "EP236",
                span,
                f"`{written}` in profile `{profile}` names `{opt_name}`, which is not a boolean option",
                help=f"Write `{opt_name}=VALUE`",
            )
            return
        _check_allowed(option, value, span, diags)
        out[opt_name] = value
        return
    near = _did_you_mean(opt_name, options.names())
    notes = ()
    if opt_name in options.ambiguous:
        notes = (f"`{opt_name}` is defined with different defaults, so it is no option",)
    diags.emit(
        "EP233",
        span,
        f"Profile `{profile}` sets unknown option `{opt_name}`",
        help=f"Did you mean `{near}`?" if near else None,
        notes=notes,
    )


def _normalise_bool(name: str, value: str, span: Span | None, diags: Diagnostics) -> str | None:
    if value in ("true", "false"):
        return value
    if value in ("1", "0"):
        word = "true" if value == "1" else "false"
        diags.emit(
            "EP227",
            span,
            f"Boolean option `{name}` is given `{value}`; Iris only reads `true` or `false`",
            help=f"Write `{word}`",
        )
        return word
    return None


def _check_allowed(option: StringOption, value: str, span: Span | None, diags: Diagnostics) -> None:
    if value in option.allowed:
        return
    shown = ", ".join(f"`{v}`" for v in option.allowed if v)
    diags.emit(
        "EP229",
        span,
        f"Value `{value}` of option `{option.name}` is not in its allowed list",
        help=f"Use one of {shown}" if shown else None,
        notes=(f"`{option.name}` is declared at `{option.locations[0]}`",) if option.locations else (),
    )


# --------------------------------------------------------------------------------------------------
# Selection


def _defaults(options: OptionSet) -> dict[str, str]:
    values = {name: ("true" if o.default else "false") for name, o in options.booleans.items()}
    for name, o in options.strings.items():
        # Booleans and strings are separate namespaces; where a name is both, the boolean wins here
        # as it does in `OptionSet.get`.
        values.setdefault(name, o.default)
    return values


def _matching_profile(
    options: OptionSet, profiles: Mapping[str, Profile], values: Mapping[str, str]
) -> str | None:
    # Iris shows as "current" the first profile whose every known value holds, trying profiles with
    # more constraints first (stable, so ties keep file order).
    ranked = sorted(profiles.values(), key=lambda p: -len(p.values))
    for p in ranked:
        if all(values.get(k) == v for k, v in p.values.items() if options.get(k) is not None):
            return p.name
    return None


def resolve_selection(
    options: OptionSet,
    profiles: Mapping[str, Profile],
    *,
    profile: str | None,
    overrides: Mapping[str, str],
    diags: Diagnostics,
    override_span: Span | None = None,
) -> Selection:
    """Combine defaults, a profile and explicit values into the values a build uses.

    Precedence: defaults < profile < overrides (``-D NAME=VALUE``, ``shaderbundle.yml`` values).

    Args:
        options: The pack's options.
        profiles: The pack's profiles (:func:`parse_profiles`).
        profile: The profile asked for, or None. Without one, the profile the values match is
            reported (and its ``!program.*`` entries apply), as Iris does.
        overrides: Explicit values by option name.
        diags: Receives unknown names and bad values.
        override_span: Where the overrides come from, for their diagnostics (None for the CLI).

    Returns:
        The selection; a bad value is reported and the option keeps its lower-precedence value.
    """
    defaults = _defaults(options)
    values = dict(defaults)
    chosen: Profile | None = None
    if profile is not None:
        chosen = profiles.get(profile)
        if chosen is None:
            known = list(profiles)
            near = _did_you_mean(profile, known)
            diags.emit(
                "EP231",
                override_span,
                f"Unknown profile `{profile}`",
                help=f"Did you mean `{near}`?" if near else None,
                notes=(
                    ("known profiles: " + ", ".join(f"`{p}`" for p in known),)
                    if known
                    else ("the pack defines no profiles",)
                ),
            )
        else:
            for name, value in chosen.values.items():
                if name in values:
                    values[name] = value

    for name, raw_value in overrides.items():
        value = raw_value.strip()
        if name in options.booleans:
            normalised = _normalise_bool(name, value, override_span, diags)
            if normalised is None:
                diags.emit(
                    "EP228",
                    override_span,
                    f"Boolean option `{name}` cannot be `{value}`",
                    help="Use `true` or `false`",
                )
                continue
            values[name] = normalised
        elif name in options.strings:
            _check_allowed(options.strings[name], value, override_span, diags)
            values[name] = value
        else:
            near = _did_you_mean(name, options.names())
            notes: tuple[str, ...] = ()
            if name in options.ambiguous:
                sites = ", ".join(f"`{s}`" for s in options.ambiguous[name])
                notes = (f"`{name}` is defined with different defaults ({sites}), so it is no option",)
            diags.emit(
                "EP230",
                override_span,
                f"Unknown option `{name}`",
                help=f"Did you mean `{near}`?" if near else None,
                notes=notes,
            )

    if chosen is None and profile is None:
        matched = _matching_profile(options, profiles, values)
        chosen = profiles.get(matched) if matched is not None else None
    changed = {k: v for k, v in values.items() if v != defaults[k]}
    return Selection(
        values=values,
        profile=chosen.name if chosen is not None else None,
        disabled_programs=chosen.disabled_programs if chosen is not None else (),
        changed=changed,
    )


def macro_defines(options: OptionSet, selection: Selection) -> dict[str, str]:
    """The macros for preprocessing properties files (IRIS-FORMAT.md §1.1 step 6).

    Every true boolean option is defined as ``1``; every string option as its value.

    Examples:
        >>> opts = OptionSet({"A": BoolOption("A", True, None, "define", ())}, {}, {})
        >>> macro_defines(opts, Selection({"A": "true"}, None, (), {}))
        {'A': '1'}
    """
    out: dict[str, str] = {}
    for name, opt in options.booleans.items():
        value = _bool_value(selection.values.get(name))
        if opt.default if value is None else value:
            out[name] = "1"
    for name, opt in options.strings.items():
        if name not in options.booleans:
            out[name] = selection.values.get(name, opt.default)
    return out
