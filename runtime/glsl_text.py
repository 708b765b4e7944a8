"""Scans of GLSL text that the compute lowering and the clear planner share: comments and
preprocessor lines blanked (offsets kept), balanced calls split into arguments, and which sampler
uniforms an implicit-level-of-detail lookup can reach — through function parameters, followed
to what every call site passes.

Everything here works on the flattened text as compiled (the pack's ``#if`` blocks still in it)
and is conservative: what a scan does not recognise counts as "may be anything".
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from enigma_pack.core.glsl.comments import code_view

__all__ = ["IMPLICIT_LOD", "closing_paren", "code_view", "declared_sampler", "implicit_lod_on",
           "split_args", "split_directives", "squash"]

# Sampling with an implicit level of detail: a fragment shader derives it from neighbouring pixels,
# a compute shader always reads level 0. Equal unless the sampled texture has mip levels.
IMPLICIT_LOD = ("texture", "textureOffset", "textureProj", "textureProjOffset", "texture1D", "texture2D",
                 "texture3D", "textureCube", "texture2DProj", "shadow2D", "shadow2DProj")

_NOT_NEWLINE = re.compile(r"[^\n]")
# Where `str.splitlines` breaks besides LF; a text without them takes the regular-expression path.
_OTHER_BREAKS = re.compile("[\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029]")
_DIRECTIVE_LINE = re.compile(r"^[^\S\n]*#[^\n]*", re.M)


def split_directives(code: str) -> tuple[str, str]:
    """(code with preprocessor lines blanked, the preprocessor lines joined), offsets kept in the first."""
    if _OTHER_BREAKS.search(code) is None:
        directives = [m.group() + "\n" if m.end() < len(code) else m.group() for m in _DIRECTIVE_LINE.finditer(code)]
        return _DIRECTIVE_LINE.sub(lambda m: " " * len(m.group()), code), "".join(directives)
    body: list[str] = []
    directives = []
    for line in code.splitlines(keepends=True):
        if line.lstrip().startswith("#"):
            directives.append(line)
            body.append(_NOT_NEWLINE.sub(" ", line))
        else:
            body.append(line)
    return "".join(body), "".join(directives)


def squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


def implicit_lod_on(code: str, mipmapped: set[str], inputs=(), lods=None,
                     edits: list | None = None) -> str | None:
    """Why an implicit-LOD sampling call may read a texture with mip levels, or None when none can.

    A sampler passed into a function is followed through the functions' call sites
    (:func:`_sampler_arguments`): ``texture(atlas, uv)`` inside ``vec3 f(sampler2D atlas, …)`` is
    safe when no call passes a mipmapped sampler as ``atlas``. ``texture(S, uv)`` on a mipmapped
    ``S`` whose level of detail the fragment version would derive from a pass-through screen
    coordinate ``uv`` alone (``lods[S]``, known from the texture's and the pass's sizes) becomes
    ``textureLod(S, uv, lod)``: the screen coordinate changes by exactly one texel of the pass per
    pixel, so the fragment version's derivatives are known. Those rewrites go to ``edits``.
    """
    pattern = re.compile(r"\b(" + "|".join(IMPLICIT_LOD) + r")\s*\(")
    lods = lods or {}
    functions = None
    for m in pattern.finditer(code):
        arg = re.match(r"\s*([A-Za-z_]\w*)\s*[,)]", code[m.end():])
        if arg is None:
            return f"calls `{m.group(1)}` on an expression while `{min(mipmapped)}` has mip levels"
        name = arg.group(1)
        if declared_sampler(code, name):
            if name not in mipmapped:
                continue
            rewrite = _explicit_lod(code, m, name, inputs, lods.get(name))
            if rewrite is None:
                return f"samples mipmapped `{name}` with an implicit level of detail"
            if edits is not None:
                edits.extend(rewrite)
            continue
        if functions is None:
            functions = _sampler_arguments(code)
        owner = next((f for f in functions.values() if f.start <= m.start() < f.end), None)
        actual = owner.resolved.get(name) if owner is not None else None
        if actual is None:
            # A macro, or a parameter some call fills with an expression: it may be any sampler.
            return f"calls `{m.group(1)}` on `{name}` while `{min(mipmapped)}` has mip levels"
        hit = sorted(actual & mipmapped)
        if hit:
            return f"samples mipmapped `{hit[0]}` (as `{name}` in `{owner.name}`) with an implicit level of detail"
    return None


def _explicit_lod(code: str, call, sampler: str, inputs, lod: float | None) -> list | None:
    """Edits turning ``texture(sampler, uv)`` at ``call`` into ``textureLod(sampler, uv, lod)``,
    or None unless it is that two-argument call on a pass-through ``vec2`` input."""
    if call.group(1) != "texture" or lod is None or not math.isfinite(lod):
        return None
    close = closing_paren(code, call.end() - 1)
    if close is None:
        return None
    args = split_args(code[call.end():close])
    if len(args) != 2 or args[0].strip() != sampler:
        return None
    uv = squash(args[1])
    names = {name for type_name, name in inputs if type_name == "vec2"}
    if uv not in names and not any(uv in (f"{n}.xy", f"{n}.st") for n in names):
        return None
    literal = repr(float(lod))
    return [(call.start(1), call.end(1), "textureLod"), (close, close, f", {literal}")]


def closing_paren(code: str, open_at: int) -> int | None:
    depth = 0
    for i in range(open_at, len(code)):
        c = code[i]
        if c == "(":
            depth += 1
        elif c == ")":
            depth -= 1
            if depth == 0:
                return i
    return None


def split_args(text: str) -> list[str]:
    args, depth, start = [], 0, 0
    for i, c in enumerate(text):
        if c in "([":
            depth += 1
        elif c in ")]":
            depth -= 1
        elif c == "," and depth == 0:
            args.append(text[start:i])
            start = i + 1
    args.append(text[start:])
    return args


@dataclass(slots=True)
class _Function:
    """A function definition with sampler parameters: its name, body range, parameters and what
    each may be bound to (``resolved``: param -> sampler uniforms; absent when unknowable)."""

    name: str
    start: int
    end: int
    params: list[str | None]  # per position, the sampler parameter's name (None: not a sampler)
    resolved: dict[str, set[str]] = field(default_factory=dict)


_FUNCTION_HEAD = re.compile(r"\b([A-Za-z_]\w*)\s+([A-Za-z_]\w*)\s*\(([^()]*)\)\s*\{")
_SAMPLER_PARAM = re.compile(r"^(?:(?:in|const|highp|mediump|lowp)\s+)*[iu]?sampler\w*\s+([A-Za-z_]\w*)$")


def _sampler_arguments(code: str) -> dict[str, _Function]:
    """Functions with sampler parameters, each parameter resolved to the sampler uniforms its call
    sites pass (through other functions' parameters, to a fixed point). A function name defined
    twice (overloads), or a call passing anything but a plain name, leaves the parameter unknown."""
    body, _ = split_directives(code)
    found: dict[str, _Function] = {}
    twice: set[str] = set()
    for m in _FUNCTION_HEAD.finditer(body):
        name = m.group(2)
        if name in ("if", "for", "while", "switch", "main"):
            continue
        open_brace = m.end() - 1
        depth, i = 0, open_brace
        while i < len(body):
            if body[i] == "{":
                depth += 1
            elif body[i] == "}":
                depth -= 1
                if depth == 0:
                    break
            i += 1
        params = []
        for raw in m.group(3).split(","):
            pm = _SAMPLER_PARAM.match(" ".join(raw.split()))
            params.append(pm.group(1) if pm else None)
        if name in found:
            twice.add(name)
        found[name] = _Function(name, m.start(), i + 1, params)
    sampled = {n: f for n, f in found.items() if any(f.params) and n not in twice}
    calls: dict[tuple[str, str], list[tuple[str, _Function | None]]] = {}
    unknown: set[tuple[str, str]] = {(n, p) for n in twice if n in found for p in found[n].params if p}
    for name, fn in sampled.items():
        for m in re.finditer(rf"\b{re.escape(name)}\s*\(", body):
            if m.start() == body.find(name, fn.start):
                continue  # the definition itself
            close = closing_paren(body, m.end() - 1)
            args = split_args(body[m.end():close]) if close is not None else []
            caller = next((f for f in found.values() if f.start <= m.start() < f.end), None)
            for index, param in enumerate(fn.params):
                if param is None:
                    continue
                arg = args[index].strip() if index < len(args) else ""
                if not re.fullmatch(r"[A-Za-z_]\w*", arg):
                    unknown.add((name, param))
                    continue
                calls.setdefault((name, param), []).append((arg, caller))
    for name, fn in sampled.items():
        for param in fn.params:
            if param is not None and (name, param) not in unknown:
                fn.resolved[param] = set()
    changed = True
    while changed:
        changed = False
        for (name, param), sites in calls.items():
            fn = sampled[name]
            if param not in fn.resolved:
                continue
            for arg, caller in sites:
                if declared_sampler(code, arg):
                    add = {arg}
                elif caller is not None and arg in caller.params:
                    add = caller.resolved.get(arg) if caller.name in sampled else None
                else:
                    add = None
                if add is None:
                    del fn.resolved[param]
                    changed = True
                    break
                if not add <= fn.resolved[param]:
                    fn.resolved[param] |= add
                    changed = True
    return found


def declared_sampler(code: str, name: str) -> bool:
    return re.search(rf"\buniform\s+(?:\w+\s+)*[iu]?sampler\w*\s+{re.escape(name)}\s*;", code) is not None
