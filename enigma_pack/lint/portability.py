"""Turn the active lines of a GLSL 1.x stage into portability diagnostics for NVIDIA-only constructs.

NVIDIA's compiler accepts in any ``#version`` 1.10/1.20 program what later versions or extensions
introduced: `GL_EXT_gpu_shader4`'s functions (``texelFetch2D``, ``textureSize2D``, ``texture2DArray``,
the ``…Offset`` forms), integer ``%`` and bit operators, ``flat``/``noperspective`` qualifiers,
``unsigned int``, and ``texture2DLod`` in fragment shaders. Packs written on NVIDIA use them freely,
and Iris on NVIDIA runs them; Mesa and AMD reject each one unless the program enables the extension
(or declares ``#version 130``). enigma-pack renders such packs anyway (the compat rewrite maps them onto
GLSL 3.30 core, :mod:`enigma_pack.core.glsl.compat`), so these rules are the *portable* verdict, not the
*renders here* one: each construct is its own diagnostic at its own file:line:col — a driver stops at
the first error, an author needs them all — naming the drivers that reject it and the fix.

Codes: EP316 (an EXT_gpu_shader4 function or type without the extension), EP317 (integer operators),
EP318 (interpolation qualifiers), EP319 (explicit-LOD lookups in a fragment shader). One diagnostic per
construct and line.
"""

from __future__ import annotations

import re
from typing import Sequence

from ..core.diagnostics import Diagnostics, Severity, Span
from ..core.glsl.compat import LEGACY_FUNCTIONS, LEGACY_SHADOW_FUNCTIONS
from ..core.glsl.unused import mask_source
from ..parse.ast import SourceLine
from ..resolve.plan.facts import fs_memo

__all__ = ["PORTABILITY_CODES", "PORTABILITY_MODES", "check_portability", "rule_portability"]

PORTABILITY_CODES = ("EP316", "EP317", "EP318", "EP319")

_LOD = re.compile(r"^(?:texture|shadow)\w*Lod(?:ARB)?$")
# What EXT_gpu_shader4 adds to the texture functions: integer fetches, sizes, arrays, offsets, cube
# and rectangle shadows (the 1.10 names are everywhere already).
_GPU_SHADER4 = re.compile(r"^(?:texelFetch\w*|textureSize\w+|\w*Array\w*|\w+Offset|shadowCube\w*)$")
_FUNCTION_NAMES = frozenset(LEGACY_FUNCTIONS) | frozenset(LEGACY_SHADOW_FUNCTIONS)
_CALL = re.compile(r"\b([A-Za-z_]\w*)\s*\(")
_UNSIGNED = re.compile(r"\bunsigned\s+int\b")
_QUALIFIER = re.compile(r"\b(flat|noperspective)\b")
# Logical operators first so that `&&` is never read as two `&`.
_OPERATOR = re.compile(r"&&|\|\||\^\^|<<=?|>>=?|[%&|^]=?|~")
_EXTENSION = re.compile(r"^[ \t]*#[ \t]*extension[ \t]+(\w+)[ \t]*:[ \t]*(\w+)", re.M)

_REJECTED_BY = "NVIDIA accepts it; Mesa and AMD reject it"


def _enabled(text: str) -> set[str]:
    return {m.group(1) for m in _EXTENSION.finditer(text) if m.group(2) in ("enable", "require", "warn")}


def check_portability(
    lines: Sequence[SourceLine],
    expanded: Sequence[str],
    stage: str,
    diags: Diagnostics,
    *,
    version: int | None,
    profile: str | None,
    text: str,
    severity: Severity | None = None,
) -> None:
    """Report the NVIDIA-only constructs of one stage (nothing for GLSL 1.30+ or ES).

    Args:
        lines: The stage's active lines, with their pack path and line.
        expanded: The same lines with macros expanded; constructs are found in these.
        stage: ``vertex``, ``fragment`` …; EP319 applies to fragment shaders only.
        diags: Collector.
        version: The stage's ``#version`` number.
        profile: Its profile word (``compatibility``, ``es``) or None.
        text: The flattened stage, whose ``#extension`` lines say what the program enables.
        severity: Overrides the codes' severity (``lint --portability error``).
    """
    if version is None or version >= 130 or (profile or "").lower() == "es":
        return
    enabled = _enabled(text)
    gpu_shader4 = "GL_EXT_gpu_shader4" in enabled
    texture_lod = gpu_shader4 or "GL_ARB_shader_texture_lod" in enabled
    masked = mask_source(list(expanded)).lines
    reported: set[tuple[str, str, int]] = set()

    def emit(code: str, row: int, col: int, word: str, message: str, help: str) -> None:
        src = lines[row]
        key = (code, src.path, src.line)
        if key in reported or src.path.startswith(("engine:", "<")):
            return
        reported.add(key)
        # Columns are those of the macro-expanded line; where the raw line differs, point at the
        # word in the raw line if it is there (else the start of the line).
        raw_col = src.text.find(word)
        column = (raw_col if raw_col >= 0 else col) + 1 if src.text != expanded[row] else col + 1
        diags.emit(code, Span(src.path, src.line, column, src.line, column + len(word)), message, help=help,
                   notes=[f"`#version {version}` {stage} shader; {_REJECTED_BY}"], severity=severity)

    for row, line in enumerate(masked):
        if not line.strip():
            continue
        if not gpu_shader4:
            for m in _CALL.finditer(line):
                name = m.group(1)
                if name in _FUNCTION_NAMES and _GPU_SHADER4.match(name):
                    emit("EP316", row, m.start(1), name,
                         f"`{name}` is a `GL_EXT_gpu_shader4` function, which this GLSL {version} program does not enable",
                         f"Add `#extension GL_EXT_gpu_shader4 : enable` after `#version`, or use `#version 130` "
                         f"and `{LEGACY_FUNCTIONS.get(name) or LEGACY_SHADOW_FUNCTIONS.get(name)}`")
            m = _UNSIGNED.search(line)
            if m:
                emit("EP316", row, m.start(), "unsigned int",
                     f"`unsigned int` is `GL_EXT_gpu_shader4` syntax, which this GLSL {version} program does not enable",
                     "Add `#extension GL_EXT_gpu_shader4 : enable`, or use `#version 130` and `uint`")
            for m in _OPERATOR.finditer(line):
                op = m.group()
                if op in ("&&", "||", "^^"):
                    continue
                emit("EP317", row, m.start(), op,
                     f"Integer operator `{op}` needs GLSL 1.30 or `GL_EXT_gpu_shader4`; this program is GLSL {version}",
                     "Add `#extension GL_EXT_gpu_shader4 : enable`, or use `#version 130`")
                break
            m = _QUALIFIER.search(line)
            if m:
                emit("EP318", row, m.start(), m.group(1),
                     f"`{m.group(1)}` needs GLSL 1.30 or `GL_EXT_gpu_shader4`; this program is GLSL {version}",
                     "Add `#extension GL_EXT_gpu_shader4 : enable`, or use `#version 130` with `in`/`out`")
        if stage == "fragment" and not texture_lod:
            for m in _CALL.finditer(line):
                name = m.group(1)
                if name in _FUNCTION_NAMES and _LOD.match(name):
                    emit("EP319", row, m.start(1), name,
                         f"`{name}` in a fragment shader needs `GL_ARB_shader_texture_lod` in GLSL {version}",
                         "Add `#extension GL_ARB_shader_texture_lod : enable` after `#version`, or use "
                         f"`#version 130` and `{LEGACY_FUNCTIONS.get(name) or LEGACY_SHADOW_FUNCTIONS.get(name)}`")


#: ``lint --portability``: what the portability codes cost — nothing, a warning (default), an error.
PORTABILITY_MODES = ("off", "warn", "error")


def rule_portability(resolved, diags: Diagnostics, mode: str = "warn") -> None:
    """:func:`check_portability` over every stage of every program of a resolved pack."""
    if mode == "off":
        return
    severity = Severity.ERROR if mode == "error" else None
    for _key, pb in sorted(resolved.programs.items()):
        for stage, fs in sorted(pb.stages.items()):
            fs_memo(fs, f"lint.portability.{mode}.{stage}", diags,
                    lambda d, fs=fs, stage=stage: check_portability(
                        fs.lines, fs.expanded, stage, d, version=fs.version, profile=fs.profile, text=fs.text,
                        severity=severity))
