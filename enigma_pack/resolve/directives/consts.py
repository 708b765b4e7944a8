"""Find const directives in active GLSL and apply them to pack-wide or per-program settings.

``const int colortex0Format = RGBA16F;`` and friends are found by Iris's line scan
(:func:`scan_const_directives`), then dispatched by name (:mod:`.table`) to the pack-wide
:class:`DirectiveState` (:func:`apply_const_directives`) or a program's own settings
(:func:`program_directives`).
"""

from __future__ import annotations

import difflib
import functools
import math
import re
from dataclasses import dataclass, field
from typing import Sequence

from lark.exceptions import UnexpectedInput

from ...core.diagnostics import Diagnostics, Span
from ...core.formats import FORMATS, canonical_format, format_names
from ...parse.ast import SourceLine
from .table import (
    _KIND_EXAMPLES,
    _KIND_WORDS,
    _POSITIVE,
    _SETTINGS,
    _SETTINGS_BY_LOWER,
    _TARGET_COUNTS,
    _TARGET_NAME_RE,
    _VECTOR_SIZES,
    _Setting,
    _settings_by_length,
)
from .text import _JAVA_WS, _parser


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

    def __reduce__(self):
        # A constructor call, not the dataclass state protocol (faster build-cache loads).
        return (ConstDirective, (self.type, self.name, self.value, self.span))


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


@functools.lru_cache(maxsize=65536)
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
    """Find every const-directive candidate line, the way Iris scans.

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


@functools.lru_cache(maxsize=4096)
def _near_setting(name: str) -> str | None:
    """The const-directive setting ``name`` evidently means (case or a near-miss typo), or None."""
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
    return candidate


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
    candidate = _near_setting(name)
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
