"""Turn (program, vertex layout, target formats, render state) into cached per-draw GL state (a PSO cache).

The seed's renderer caches one pipeline state object per shader + vertex layout + render-target
formats + render state, created lazily the first time a draw needs it. OpenGL has no such object,
but the same cache pays here: a :class:`PipelineState` holds the decoded state of a manifest pass
(the ``enable_only`` flags, depth function, cull face, blend function and equation, the per-buffer
blends) so a pass applies it without re-reading the manifest, and it hands out the vertex arrays
that bind a mesh's buffers to the program through the named :class:`VertexLayout`.

Two passes with the same program and the same state share one entry; anything that changes GL
state (a blend factor of one attachment, the depth test, the cull face, an attachment's format, the
alpha-test reference) makes a new one. Vertex arrays are shared between entries of the same program
and layout: they depend on the buffers, not on the blend state.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Collection, Iterable

import moderngl

from .context import blend_factor
from .vertices import ATTRIBUTES, VERTEX_DTYPE, vertex_format

__all__ = [
    "ATTRIBUTE_ALIASES",
    "LAYOUT_NAMES",
    "LayoutRegistry",
    "PipelineState",
    "StateCache",
    "StateKey",
    "VertexLayout",
    "layout_for_geometry",
    "state_key",
]

#: Iris binds some attributes under a second name (entity formats read the block ID as iris_Entity).
ATTRIBUTE_ALIASES = {"iris_Entity": "mc_Entity"}

#: The named layouts and the manifest geometries drawn with each (``fullscreen`` draws no mesh).
LAYOUT_NAMES: dict[str, tuple[str, ...]] = {
    "fullscreen": (),
    "terrain": ("terrain_solid", "terrain_cutout", "terrain_translucent"),
    "sky": ("sky", "sky_textured"),
    "clouds": ("clouds",),
    "weather": ("weather",),
}

_GEOMETRY_LAYOUT = {g: name for name, geoms in LAYOUT_NAMES.items() for g in geoms}

_DEPTH_FUNCS = {"NEVER": "0", "LESS": "<", "EQUAL": "==", "LEQUAL": "<=", "GREATER": ">", "NOTEQUAL": "!=",
                "GEQUAL": ">=", "ALWAYS": "1"}


def layout_for_geometry(geometry: str | None) -> str:
    """The layout name a manifest geometry is drawn with (``None`` = the fullscreen triangle).

    Examples:
        >>> [layout_for_geometry(g) for g in ("terrain_cutout", "sky_textured", None)]
        ['terrain', 'sky', 'fullscreen']
    """
    if geometry is None:
        return "fullscreen"
    # An unknown geometry (a newer manifest) still gets the engine's full vertex record.
    return _GEOMETRY_LAYOUT.get(geometry, "terrain")


@dataclass(frozen=True, slots=True)
class VertexLayout:
    """One interleaved vertex record, as moderngl binds it.

    Attributes:
        name: Registry name (``terrain``, ``fullscreen``, ...).
        format: moderngl buffer format of the whole record (``"3f 4f 2f 2i ..."``).
        attributes: Attribute names in buffer order.
        fields: ``(attribute, byte offset, byte size, moderngl format)`` per attribute.
        stride: Bytes per vertex.
    """

    name: str
    format: str
    attributes: tuple[str, ...]
    fields: tuple[tuple[str, int, int, str], ...]
    stride: int

    @classmethod
    def from_fields(cls, name: str, fields: Iterable[tuple[str, int, int, str]],
                    stride: int) -> "VertexLayout":
        """A layout from ``(attribute, offset, size, format)`` fields (the pipeline's upload layout)."""
        fields = tuple((str(n), int(o), int(b), str(f)) for n, o, b, f in fields)
        layout = cls(name, "", tuple(f[0] for f in fields), fields, int(stride))
        return cls(name, layout.format_for(None), layout.attributes, fields, layout.stride)

    def format_for(self, used: Collection[str] | None) -> str:
        """The record's moderngl format with attributes outside ``used`` (None = all) as padding.

        Examples:
            >>> lay = VertexLayout.from_fields("t", [("a", 0, 12, "3f"), ("b", 12, 8, "2i")], 24)
            >>> lay.format, lay.format_for({"b"})
            ('3f 2i 4x', '12x 2i 4x')
        """
        parts: list[str] = []
        cursor = 0
        for name, offset, nbytes, fmt in self.fields:
            if offset > cursor:
                parts.append(f"{offset - cursor}x")
            parts.append(fmt if used is None or name in used else f"{nbytes}x")
            cursor = offset + nbytes
        if self.stride > cursor:
            parts.append(f"{self.stride - cursor}x")
        return " ".join(parts)

    def content(self, buffer, declared: Collection[str]) -> list[tuple]:
        """``ctx.vertex_array`` content binding ``buffer`` to the attributes a program declares.

        Attributes the program declares under their own name share one entry; each alias
        (:data:`ATTRIBUTE_ALIASES`) gets its own entry reading the bytes of its source field.
        """
        own = [name for name in self.attributes if name in declared]
        content: list[tuple] = []
        if own:
            content.append((buffer, self.format_for(own), *own))
        for alias, source in ATTRIBUTE_ALIASES.items():
            if alias in declared and source in self.attributes:
                content.append((buffer, self.format_for({source}), alias))
        return content


def _standard_layout(name: str) -> VertexLayout:
    fmt, names = vertex_format(None)
    fields = []
    for attr, np_fmt, gl in ATTRIBUTES:
        dtype_field = VERTEX_DTYPE.fields[attr]
        fields.append((attr, int(dtype_field[1]), int(dtype_field[0].itemsize), gl))
    return VertexLayout(name, fmt, tuple(names), tuple(fields), VERTEX_DTYPE.itemsize)


class LayoutRegistry:
    """Named vertex layouts, created on first request.

    The five engine layouts all use the :data:`enigma_runtime.mesh.VERTEX_DTYPE` record today (every
    scene mesh is built with it, and the fullscreen triangle too, so fullscreen programs may read
    any attribute); they are separate names because the layout is part of the cache key, so a
    layout that later changes shape gets its own states without touching the others.
    """

    def __init__(self) -> None:
        self._layouts: dict[str, VertexLayout] = {}

    def __contains__(self, name: str) -> bool:
        return name in self._layouts

    def names(self) -> list[str]:
        """Layouts created so far."""
        return sorted(self._layouts)

    def get(self, name: str) -> VertexLayout:
        """The layout ``name``; an engine name (:data:`LAYOUT_NAMES`) is created on first use.

        Raises:
            KeyError: ``name`` is neither an engine layout nor registered.
        """
        layout = self._layouts.get(name)
        if layout is None:
            if name not in LAYOUT_NAMES:
                raise KeyError(name)
            layout = self._layouts[name] = _standard_layout(name)
        return layout

    def register(self, layout: VertexLayout) -> VertexLayout:
        """Add (or replace) a layout under its name."""
        self._layouts[layout.name] = layout
        return layout

    def matching(self, name: str, fields: Iterable[tuple[str, int, int, str]], stride: int) -> VertexLayout:
        """The layout ``name`` when it has exactly ``fields``; else a registered variant that does.

        A caller may hand the pipeline meshes with its own vertex dtype; those get a layout of their
        own (``terrain~1``, ...) rather than being bound with the wrong offsets.
        """
        fields = tuple((str(n), int(o), int(b), str(f)) for n, o, b, f in fields)
        base = self.get(name)
        if base.fields == fields and base.stride == stride:
            return base
        n = 1
        while True:
            variant = self._layouts.get(f"{name}~{n}")
            if variant is None:
                return self.register(VertexLayout.from_fields(f"{name}~{n}", fields, stride))
            if variant.fields == fields and variant.stride == stride:
                return variant
            n += 1


def _freeze_blend(blend: Any):
    if isinstance(blend, dict):
        return tuple(str(blend.get(k, "")) for k in ("src", "dst", "src_alpha", "dst_alpha"))
    return "off"


@dataclass(frozen=True, slots=True)
class StateKey:
    """Everything that decides one cached state (hashable).

    Attributes:
        program: Manifest program key.
        layout: Vertex layout name.
        formats: Colour attachment formats in slot order.
        depth_format: Depth attachment format, or None without one.
        blends: Per colour attachment, ``"off"`` or ``(src, dst, src_alpha, dst_alpha)``.
        blend_op: ``ADD``, ``SUBTRACT``, ...
        depth_test: The effective depth function (``OFF`` without a depth attachment).
        depth_write: Depth writes (False without a depth attachment).
        cull: ``NONE``, ``BACK`` or ``FRONT``.
        alpha: ``(func, ref)`` of the pass's alpha test, or None.
    """

    program: str
    layout: str
    formats: tuple[str, ...]
    depth_format: str | None
    blends: tuple
    blend_op: str
    depth_test: str
    depth_write: bool
    cull: str
    alpha: tuple | None


def state_key(program: str, layout: str, spec: dict, formats: Iterable[str],
              depth_format: str | None = None) -> StateKey:
    """The cache key of a manifest pass drawing ``program`` with ``layout`` into ``formats``.

    Args:
        program: Manifest program key.
        layout: Vertex layout name.
        spec: The manifest pass (``attachments``, ``blend``, ``blend_op``, ``depth``, ``cull``,
            ``alpha_test``).
        formats: Format of each colour attachment, in slot order.
        depth_format: Format of the depth attachment; None when the pass draws without one.

    Examples:
        >>> spec = {"attachments": [{"slot": 0, "blend": "off"}], "depth": {"test": "LEQUAL", "write": True}}
        >>> k = state_key("p", "terrain", spec, ["RGBA8"], None)
        >>> k.blends, k.depth_test, k.depth_write
        (('off',), 'OFF', False)
    """
    formats = tuple(formats)
    attachments = sorted(spec.get("attachments") or [], key=lambda a: a.get("slot", 0))
    blends = tuple(_freeze_blend(a.get("blend", "off")) for a in attachments[: len(formats)])
    if not blends:
        blends = (_freeze_blend(spec.get("blend", "off")),)
    depth = spec.get("depth") or {}
    test = str(depth.get("test", "OFF")).upper()
    write = bool(depth.get("write", False))
    if depth_format is None:
        test, write = "OFF", False
    alpha = spec.get("alpha_test")
    alpha_key = None
    if isinstance(alpha, dict):
        alpha_key = (str(alpha.get("func", "")), float(alpha.get("ref", 0.0)))
    return StateKey(
        program=program,
        layout=layout,
        formats=formats,
        depth_format=depth_format,
        blends=blends,
        blend_op=str(spec.get("blend_op", "ADD")).upper(),
        depth_test=test,
        depth_write=write,
        cull=str(spec.get("cull", "NONE")).upper(),
        alpha=alpha_key,
    )


@dataclass(frozen=True, slots=True, eq=False)
class PipelineState:
    """One cache entry: the decoded GL state of a key, and access to its vertex arrays.

    Attributes:
        key: The key.
        program: The moderngl program.
        layout: The vertex layout.
        flags: ``ctx.enable_only`` flags.
        depth_func: moderngl depth function while the depth test is on, else None.
        cull_face: ``"back"``/``"front"`` while culling, else None.
        blend_func: The first attachment's GL blend factors, or None when it does not blend.
        blend_equation: moderngl blend equation while blending, else None.
        per_attachment: The manifest blends per attachment when they differ (set with
            ``glBlendFuncSeparatei``), else None.
    """

    key: StateKey
    program: Any
    layout: VertexLayout
    flags: int
    depth_func: str | None
    cull_face: str | None
    blend_func: tuple | None
    blend_equation: int | None
    per_attachment: tuple | None
    cache: "StateCache | None" = field(repr=False, default=None)

    def apply(self, ctx, indexed=None) -> bool:
        """Set this state on ``ctx``.

        Args:
            ctx: The moderngl context.
            indexed: :class:`enigma_runtime.context.IndexedGL` for per-buffer blends.

        Returns:
            False when the attachments blend differently but ``indexed`` is unavailable (every
            attachment then blends like the first), else True.
        """
        if self.depth_func is not None:
            ctx.depth_func = self.depth_func
        if self.cull_face is not None:
            ctx.cull_face = self.cull_face
        if self.blend_func is not None:
            ctx.blend_func = self.blend_func
            ctx.blend_equation = self.blend_equation
        ctx.enable_only(self.flags)
        if self.per_attachment is None:
            return True
        if indexed is None or not indexed.available:
            return False
        for i, blend in enumerate(self.per_attachment):
            indexed.set_blend(i, blend)
        return True

    def vertex_array(self, buffer, index_buffer=None, owner=None):
        """The vertex array binding ``buffer`` (and ``index_buffer``) to this state's program.

        Shared by every state of the same program and layout. ``owner`` (a scene mesh) marks arrays
        that :meth:`StateCache.release_owned` frees when the meshes change; None = kept for good.
        """
        return self.cache.vertex_array(self.key.program, self.program, self.layout, buffer, index_buffer,
                                       owner)


def _decode(key: StateKey, program, layout: VertexLayout, cache: "StateCache") -> PipelineState:
    flags = moderngl.NOTHING
    depth_func = cull_face = blend_func = blend_equation = None
    if key.depth_format is not None and (key.depth_test != "OFF" or key.depth_write):
        # GL writes depth only while the test is enabled: "no test" with writes is ALWAYS.
        flags |= moderngl.DEPTH_TEST
        depth_func = _DEPTH_FUNCS.get(key.depth_test, "1") if key.depth_test != "OFF" else "1"
    if key.cull in ("BACK", "FRONT"):
        flags |= moderngl.CULL_FACE
        cull_face = key.cull.lower()
    first = key.blends[0]
    if first != "off":
        flags |= moderngl.BLEND
        blend_func = tuple(blend_factor(f) for f in first)
        blend_equation = {"ADD": moderngl.FUNC_ADD, "SUBTRACT": moderngl.FUNC_SUBTRACT,
                          "REVERSE_SUBTRACT": moderngl.FUNC_REVERSE_SUBTRACT, "MIN": moderngl.MIN,
                          "MAX": moderngl.MAX}.get(key.blend_op, moderngl.FUNC_ADD)
    per_attachment = None
    if any(b != first for b in key.blends):
        per_attachment = tuple(
            "off" if b == "off" else dict(zip(("src", "dst", "src_alpha", "dst_alpha"), b))
            for b in key.blends
        )
    return PipelineState(key, program, layout, flags, depth_func, cull_face, blend_func, blend_equation,
                         per_attachment, cache)


class StateCache:
    """Lazily created :class:`PipelineState` entries and the vertex arrays they hand out.

    Attributes:
        layouts: The vertex layout registry.
        hits: Lookups answered from the cache.
        misses: Lookups that created an entry.
    """

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        self.layouts = LayoutRegistry()
        self.hits = 0
        self.misses = 0
        self._states: dict[StateKey, PipelineState] = {}
        # (program key, layout name, id(buffer), id(index buffer)) -> (owner, buffer, ibo, vao):
        # the buffers ride along so the ids in the key cannot be reused while the entry lives.
        self._arrays: dict[tuple, tuple] = {}
        self._attributes: dict[int, tuple[Any, frozenset[str]]] = {}

    def lookup(self, key: StateKey, program) -> PipelineState:
        """The entry of ``key``, created on a miss (``program``: the moderngl program of ``key.program``)."""
        state = self._states.get(key)
        if state is not None:
            self.hits += 1
            return state
        self.misses += 1
        state = _decode(key, program, self.layouts.get(key.layout), self)
        self._states[key] = state
        return state

    def state(self, program_key: str, program, layout: str, spec: dict, formats: Iterable[str],
              depth_format: str | None = None) -> PipelineState:
        """:func:`state_key` and :meth:`lookup` in one call."""
        return self.lookup(state_key(program_key, layout, spec, formats, depth_format), program)

    def entries(self) -> list[PipelineState]:
        """Every entry, in creation order."""
        return list(self._states.values())

    def stats(self) -> dict[str, int]:
        """``hits``, ``misses``, ``entries`` (states), ``vertex_arrays`` and ``layouts`` counts."""
        return {"hits": self.hits, "misses": self.misses, "entries": len(self._states),
                "vertex_arrays": len(self._arrays), "layouts": len(self.layouts.names())}

    def reset_stats(self) -> None:
        """Zero the hit and miss counters (the entries stay)."""
        self.hits = self.misses = 0

    def _declared(self, program) -> frozenset[str]:
        entry = self._attributes.get(id(program))
        if entry is None or entry[0] is not program:
            names = frozenset(n for n in program if type(program[n]).__name__ == "Attribute")
            entry = self._attributes[id(program)] = (program, names)
        return entry[1]

    def vertex_array(self, program_key: str, program, layout: VertexLayout, buffer, index_buffer=None,
                     owner=None):
        """The (shared) vertex array of a program, layout and buffers, created on first use."""
        key = (program_key, layout.name, id(buffer), id(index_buffer) if index_buffer is not None else None)
        entry = self._arrays.get(key)
        if entry is not None and entry[1] is buffer and entry[2] is index_buffer:
            return entry[3]
        content = layout.content(buffer, self._declared(program))
        if index_buffer is not None:
            vao = self.ctx.vertex_array(program, content, index_buffer=index_buffer, index_element_size=4)
        else:
            vao = self.ctx.vertex_array(program, content)
        self._arrays[key] = (owner, buffer, index_buffer, vao)
        return vao

    def release_owned(self) -> None:
        """Free the vertex arrays of scene meshes (call before their buffers are released)."""
        for key in [k for k, e in self._arrays.items() if e[0] is not None]:
            self._arrays.pop(key)[3].release()

    def release(self) -> None:
        """Free every vertex array and forget every entry."""
        for entry in self._arrays.values():
            entry[3].release()
        self._arrays.clear()
        self._states.clear()
        self._attributes.clear()
