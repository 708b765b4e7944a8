"""Turn a program's sampler and image uniforms into bound texture and image units for one pass.

Every sampler a program declares gets its own texture unit: Mesa (and the GL specification) refuse
a draw where two samplers of different types share a unit, and unbound units default to 0. A sampler
reads, in order of preference:

* the pass's custom texture of that name (``texture.<stage>.<name>``), unless it overrides a colour
  buffer that an earlier pass of the frame already wrote (Iris drops the override then);
* the render target it names, after Iris's aliases (``gcolor`` -> ``colortex0``, ``shadow`` ->
  ``shadowtex0`` or ``shadowtex1``, ...), on the side the pass reads;
* the block atlas, the lightmap and flat normal/specular maps;
* a 1 x 1 dummy of the sampler's type (2D, 3D, shadow, integer, unsigned).

Images get their own units, in declaration order: custom images (3D ones bound layered, so every
slice is reachable), then ``colorimgN``/``shadowcolorimgN`` as their targets with an explicit format.
"""

from __future__ import annotations

from enigma_pack.core.vocabulary import BUFFER_ALIASES, image_target

from .context import LayeredImageBind
from .mipmaps import image_format
from .programs import CompiledProgram
from .resources import Resources
from .targets import RenderTargets

__all__ = ["Binder", "history_targets", "read_side", "target_for", "written_before"]

# GL sampler-type enums that need a non-2D dummy texture.
_SAMPLER_3D = {0x8B5F, 0x8DCB, 0x8DD3}
_SAMPLER_SHADOW = {0x8B61, 0x8B62, 0x8B64, 0x8DC3, 0x8DC4, 0x8DC5}
_SAMPLER_INT = {0x8DC9, 0x8DCA, 0x8DCB, 0x8DCC, 0x8DCE, 0x8DCF}
_SAMPLER_UINT = {0x8DD1, 0x8DD2, 0x8DD3, 0x8DD4, 0x8DD6, 0x8DD7}


def read_side(name: str, spec: dict, latest: dict[str, str]) -> str:
    """The side of target ``name`` pass ``spec`` reads: its ``reads`` entry, else the side written last."""
    reads = spec.get("reads") or {}
    return reads.get(name) or latest.get(name, "main")


def target_for(name: str, spec: dict, program: CompiledProgram) -> str | None:
    """The target a sampler name reads, after Iris's aliases."""
    fullscreen = spec.get("kind") in ("fullscreen", "compute")
    if name in BUFFER_ALIASES:
        return f"colortex{BUFFER_ALIASES[name]}"
    if name == "gdepthtex":
        return "depthtex0"
    if name == "shadow":
        return "shadowtex1" if "watershadow" in program.writer.samplers else "shadowtex0"
    if name == "watershadow":
        return "shadowtex0"
    if name == "shadowcolor":
        return "shadowcolor0"
    if name in ("texture", "gtexture", "tex") and fullscreen:
        return "colortex0"
    return name


def written_before(passes: list[dict]) -> list[set[str]]:
    """Per pass, the targets the passes before it write."""
    out: list[set[str]] = []
    written: set[str] = set()
    for spec in passes:
        out.append(set(written))
        for a in spec.get("attachments") or []:
            written.add(a.get("target", ""))
    return out


def history_targets(passes: list[dict], targets: dict[str, dict]) -> list[str]:
    """Colour targets a frame reads before it writes them and never clears: state carried over from
    the previous frame (auto-exposure, temporal anti-aliasing, accumulation), sorted.

    Examples:
        >>> passes = [{"samples": ["colortex4"], "attachments": [{"target": "colortex4"}]},
        ...           {"samples": ["colortex4", "colortex0"], "attachments": []}]
        >>> history_targets(passes, {"colortex4": {"clear": False}, "colortex0": {"clear": True}})
        ['colortex4']
    """
    seen = written_before(passes)
    found = {name for index, spec in enumerate(passes) for name in spec.get("samples") or ()
             if name.startswith("colortex") and (targets.get(name) or {}).get("clear") is False
             and name not in seen[index]}
    return sorted(found)


class Binder:
    """Binds the samplers and images of a pass's program (one unit each).

    Attributes:
        written_before: :func:`written_before` of the pipeline's passes.
    """

    def __init__(self, targets: RenderTargets, resources: Resources, passes: list[dict]) -> None:
        self.targets = targets
        self.resources = resources
        self.written_before = written_before(passes)
        self._layered: LayeredImageBind | None = None  # made when a 3D image is first bound

    def sampler_texture(self, index: int, name: str, gl_type: int, spec: dict, program: CompiledProgram,
                        latest: dict[str, str]):
        """The texture sampler ``name`` (of GL type ``gl_type``) reads in pass ``index``."""
        res = self.resources
        stage = spec.get("texture_stage", "")
        if name in (spec.get("textures") or ()):
            ct = res.custom_texture(name, stage)
            wants_3d = gl_type in _SAMPLER_3D
            if ct is not None and (ct.dims == 3) == wants_3d:
                # Iris drops a colortex override once the buffer has been written earlier in the frame.
                target = target_for(name, spec, program) or name
                if not (ct.is_colortex and target in self.written_before[index]):
                    return ct.texture
        target = target_for(name, spec, program)
        if target is not None and self.targets.has(target):
            return self.targets.texture(target, read_side(target, spec, latest))
        if name in ("gtexture", "texture", "tex") and res.atlas is not None:
            return res.atlas
        if name in ("lightmap", "normals", "specular"):
            return res.aux_texture(name)
        if gl_type in _SAMPLER_3D:
            return res.aux_texture("dummy3d")
        if gl_type in _SAMPLER_SHADOW:
            return res.aux_texture("dummy_shadow")
        if gl_type in _SAMPLER_INT:
            return res.aux_texture("dummy_int")
        if gl_type in _SAMPLER_UINT:
            return res.aux_texture("dummy_uint")
        return res.aux_texture("dummy2d")

    def bind(self, index: int, cp: CompiledProgram, spec: dict, latest: dict[str, str]) -> None:
        """Bind every sampler and image of ``cp`` for pass ``index`` and set their unit uniforms."""
        unit = 0
        images = self.resources.custom_images()
        by_sampler = self.resources.image_samplers
        for name, member in cp.writer.samplers.items():
            tex = by_sampler.get(name) or self.sampler_texture(index, name, member.gl_type, spec, cp, latest)
            tex.use(location=unit)
            cp.writer.set_unit(name, unit)
            unit += 1
        image_unit = 0
        for name in cp.writer.images:
            target = image_target(name)
            if name in images:
                tex, layout, _rec = images[name]
                fmt = image_format(layout)
                if len(getattr(tex, "size", ())) == 3 and fmt is not None:
                    # Every slice of a 3D image must be reachable: bind it layered.
                    if self._layered is None:
                        self._layered = LayeredImageBind()
                    if self._layered.available:
                        self._layered.bind(image_unit, tex.glo, fmt.gl_enum)
                    else:
                        tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum)
                else:
                    tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum if fmt else 0)
                cp.writer.set_unit(name, image_unit)
                image_unit += 1
                continue
            if target is None or not self.targets.has(target):
                continue
            tex = self.targets.texture(target, read_side(target, spec, latest))
            # An explicit format: moderngl's default names RGB16F for an R11F_G11F_B10F texture,
            # an invalid image format that drops every store.
            fmt = image_format(self.targets.specs[target].layout)
            tex.bind_to_image(image_unit, read=True, write=True, format=fmt.gl_enum if fmt else 0)
            cp.writer.set_unit(name, image_unit)
            image_unit += 1
