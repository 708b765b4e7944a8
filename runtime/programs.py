"""Turn the manifest's program records (stage texts under ``programs/``) into compiled GL programs.

:func:`compile_program` prepares every stage with the one GLSL preparation lint compiles too
(:func:`enigma_pack.core.glsl.prepare.prepare_stage`: unused functions removed as Iris does,
compatibility-profile stages rewritten for the core context, every line kept) and compiles it on the
pipeline's context: a ``compute`` stage as a compute shader (its work-group size parsed from the
text), otherwise vertex + fragment (+ geometry and tessellation) as one program whose fragment
outputs ``outColorN`` are bound to draw buffer ``N``. A compute stage is prepared with the context's
``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` (:func:`shared_memory_limit`): ``shared`` arrays over it move to
storage buffers, which :class:`CompiledProgram` records (``shared``) for the compute runner to bind.

A failing compile or link raises :class:`ProgramError`, which carries the driver log and turns it
into coded diagnostics at the pack file and line each error came from. :class:`PipelineError` (a
manifest the runtime cannot execute) and :class:`RenderError` (the driver rejected a pass) are the
other errors the pipeline raises.
"""

from __future__ import annotations

import ctypes
import functools
import re
from dataclasses import dataclass
from pathlib import Path

import moderngl

from enigma_pack.core.diagnostics import Diagnostic, Diagnostics, Span
from enigma_pack.core.driverlog import DriverInfo, log_diagnostics, parse_log
from enigma_pack.core.glsl.prepare import prepare_stage
from enigma_pack.core.glsl.shared import SharedSpill

from .context import proc_address_loader
from .uniforms import UniformWriter

__all__ = [
    "CompiledProgram",
    "PipelineError",
    "ProgramError",
    "RenderError",
    "compile_program",
    "driver_info",
    "gl_integer",
    "read_stage",
    "shared_memory_limit",
]

_STAGE_ARGS = {
    "vertex": "vertex_shader",
    "fragment": "fragment_shader",
    "geometry": "geometry_shader",
    "tess_control": "tess_control_shader",
    "tess_eval": "tess_evaluation_shader",
}
_MGL_STAGE = {
    "vertex_shader": "vertex",
    "fragment_shader": "fragment",
    "geometry_shader": "geometry",
    "tess_control_shader": "tess_control",
    "tess_evaluation_shader": "tess_eval",
    "compute_shader": "compute",
}


class PipelineError(RuntimeError):
    """A manifest the runtime cannot execute. ``diagnostics()`` turns it into coded diagnostics."""

    code = "EP440"

    def diagnostics(self) -> list[Diagnostic]:
        diags = Diagnostics()
        diags.emit(self.code, None, str(self))
        return diags.sorted()


class RenderError(PipelineError):
    """The driver rejected a pass while rendering (an incomplete framebuffer, a bad dispatch)."""

    code = "EP440"


class ProgramError(PipelineError):
    """A program of the manifest failed to compile or link on this driver.

    Attributes:
        program: Manifest program key.
        stage: ``vertex``/``fragment``/... of the failing stage, or None for a link failure.
        log: The driver's log, verbatim.
        stages: The manifest's stage records (``source_map`` and ``entry`` per stage).
        texts: The stage texts as compiled, numbered as the driver counts lines
            (:meth:`~enigma_pack.core.glsl.prepare.PreparedStage.numbered`), for column fixes.
        driver: ``vendor``, ``renderer``, ``version``, ``glsl`` of the context (log dialect).
        more: The other programs of the same manifest that failed (raised once, for all).
    """

    code = "EP431"

    def __init__(self, program: str, stage: str | None, log: str, stages: dict | None = None,
                 texts: dict | None = None, driver: dict | None = None) -> None:
        what = f"{stage} shader of `{program}` failed to compile" if stage else f"`{program}` failed to link"
        first = next((ln.strip() for ln in log.splitlines() if ln.strip()), "")
        super().__init__(f"{what}: {first}" if first else what)
        self.program = program
        self.stage = stage
        self.log = log
        self.stages = stages or {}
        self.texts = texts or {}
        self.driver = driver or {}
        self.more: list[ProgramError] = []

    def diagnostics(self) -> list[Diagnostic]:
        """One diagnostic per driver error line, at the pack file and line it came from."""
        record = self.stages.get(self.stage or "", {}) if self.stage else {}
        entry = record.get("entry") or next((r.get("entry") for r in self.stages.values() if r.get("entry")), None)
        fallback = Span(entry, 1, 1) if entry else None
        code = "EP431" if self.stage else "EP432"
        d = self.driver
        family = DriverInfo(d.get("vendor", ""), d.get("renderer", ""), d.get("version", ""), d.get("glsl", "")).family
        entries = parse_log(self.log, family if family != "other" else None)
        subject = f"{self.stage} shader of `{self.program}`" if self.stage else f"Linking `{self.program}`"
        found = log_diagnostics(
            entries, subject=subject, error_code=code, source_map=record.get("source_map"),
            text=self.texts.get(self.stage or "", ""), family=family, fallback=fallback,
            renderer=d.get("renderer") or "driver",
            help_for=lambda e: _COMPAT_HELP if "compatibility profile" in e.message else None)
        if found:
            return sorted(found, key=Diagnostic.sort_key)
        # Errors without a position (link limits such as "Too much shared memory used") still say
        # what went wrong: use them as the message rather than the bare "Linker failed".
        bare = [e.message for e in entries if e.severity == "error"]
        diags = Diagnostics()
        diags.emit(code, fallback, f"{subject}: {'; '.join(bare)}" if bare else str(self),
                   notes=[f"driver: `{ln.strip()}`" for ln in self.log.splitlines() if ln.strip()][:8])
        return diags.sorted()


_COMPAT_HELP = ("The runtime rewrites compatibility-profile GLSL for its core context, and this construct is one "
                "the rewrite does not map; write it the core-profile way (`#version 330 core` or newer)")


def _split_moderngl_error(message: str) -> tuple[str | None, str]:
    """(stage, log) from moderngl's "GLSL Compiler failed\\n\\nfragment_shader\\n=====\\n<log>"."""
    lines = message.splitlines()
    for i, line in enumerate(lines):
        stage = _MGL_STAGE.get(line.strip())
        if stage and i + 1 < len(lines) and set(lines[i + 1].strip()) == {"="}:
            return stage, "\n".join(lines[i + 2:]).strip()
    return None, message.strip()


_LOCAL_SIZE = re.compile(r"layout\s*\(([^)]*local_size_[xyz][^)]*)\)\s*in\s*;")


def _local_size(text: str) -> tuple[int, int, int]:
    size = [1, 1, 1]
    for m in _LOCAL_SIZE.finditer(text):
        for axis, value in re.findall(r"local_size_([xyz])\s*=\s*(\d+)", m.group(1)):
            size["xyz".index(axis)] = max(1, int(value))
    return size[0], size[1], size[2]


_OUT_COLOR = re.compile(r"\bout\s+(?:(?:highp|mediump|lowp)\s+)?\w+\s+(outColor(\d+))\s*;")


@dataclass
class CompiledProgram:
    """One compiled manifest program and the state the pipeline keeps for it.

    ``shared`` is set for a compute program whose ``shared`` arrays were moved to storage buffers
    (one per :attr:`~enigma_pack.core.glsl.shared.SharedSpill.arrays` entry, a slice per work group).
    """

    key: str
    program: object
    writer: UniformWriter
    compute: bool = False
    patches: bool = False
    local_size: tuple[int, int, int] = (1, 1, 1)
    shared: SharedSpill | None = None


_GL_MAX_COMPUTE_SHARED_MEMORY_SIZE = 0x8262


@functools.lru_cache(maxsize=1)
def _get_integerv():
    loader = proc_address_loader()
    address = loader("glGetIntegerv") if loader is not None else None
    if not address:
        return None
    return ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.POINTER(ctypes.c_int))(address)


def gl_integer(ctx, name: str, enum: int) -> int | None:
    """A GL integer limit of ``ctx``: from ``ctx.info`` when moderngl lists it, else ``glGetIntegerv``
    on the current context (moderngl keeps its context current); None when unknown."""
    value = ctx.info.get(name)
    if isinstance(value, int) and value > 0:
        return value
    get = _get_integerv()
    if get is None:
        return None
    out = ctypes.c_int(0)
    get(enum, ctypes.byref(out))
    return out.value if out.value > 0 else None


def shared_memory_limit(ctx) -> int | None:
    """``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` of ``ctx`` (moderngl does not list it), or None."""
    return gl_integer(ctx, "GL_MAX_COMPUTE_SHARED_MEMORY_SIZE", _GL_MAX_COMPUTE_SHARED_MEMORY_SIZE)


def driver_info(ctx) -> dict:
    """``vendor``, ``renderer``, ``version`` and ``glsl`` of a context (the dialect of its logs)."""
    info = ctx.info
    return {"vendor": info.get("GL_VENDOR", ""), "renderer": info.get("GL_RENDERER", ""),
            "version": info.get("GL_VERSION", ""), "glsl": info.get("GL_SHADING_LANGUAGE_VERSION", "")}


def read_stage(root: Path, record: dict) -> str:
    """The text of one stage record (``path`` relative to the manifest's folder ``root``).

    Raises:
        PipelineError: The file cannot be read.
    """
    path = root / str(record.get("path", ""))
    try:
        return path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PipelineError(f"Program text `{record.get('path')}` of the manifest cannot be read: {exc}") from None


def compile_program(ctx, root: Path, key: str, record: dict) -> tuple[CompiledProgram, list[str]]:
    """Compile the manifest program ``key`` on ``ctx``.

    Returns:
        The compiled program, and the stages rewritten from the compatibility profile.

    Raises:
        ProgramError: A stage fails to compile, the program fails to link, or it has neither a
            compute stage nor a vertex and a fragment stage.
        PipelineError: A stage text cannot be read.
    """
    stages = record.get("stages") or {}
    # The one source preparation lint compiles too (unused functions removed as Iris does,
    # compatibility-profile stages rewritten for the core context, shared arrays over this driver's
    # limit moved to storage buffers), every line kept.
    limit = shared_memory_limit(ctx) if "compute" in stages else None
    prepared = {stage: prepare_stage(read_stage(root, rec), stage, shared_limit=limit)
                for stage, rec in stages.items()}
    texts = {stage: p.text for stage, p in prepared.items()}
    numbered = {stage: p.numbered() for stage, p in prepared.items()}
    rewritten = [stage for stage, p in prepared.items() if p.rewritten]
    try:
        if "compute" in texts:
            program = ctx.compute_shader(texts["compute"])
            spill = prepared["compute"].shared
            return CompiledProgram(key, program, UniformWriter(program), compute=True,
                                   local_size=_local_size(texts["compute"]),
                                   shared=spill if spill is not None and spill.arrays else None), rewritten
        if "vertex" not in texts or "fragment" not in texts:
            raise ProgramError(key, None, "the manifest gives no vertex and fragment stage", stages, texts)
        outputs = {m.group(1): int(m.group(2)) for m in _OUT_COLOR.finditer(texts["fragment"])}
        kwargs = {_STAGE_ARGS[s]: t for s, t in texts.items() if s in _STAGE_ARGS}
        program = ctx.program(fragment_outputs=outputs or None, **kwargs)
    except moderngl.Error as exc:
        stage, log = _split_moderngl_error(str(exc))
        raise ProgramError(key, stage, log, stages, numbered, driver_info(ctx)) from None
    except KeyError as exc:
        # moderngl's include expansion found an active `#include` the flattener left behind.
        raise ProgramError(key, None, f"moderngl: {exc.args[0] if exc.args else exc}", stages, texts,
                           driver_info(ctx)) from None
    patches = "tess_control" in texts or "tess_eval" in texts
    return CompiledProgram(key, program, UniformWriter(program), patches=patches), rewritten
