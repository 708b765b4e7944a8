"""Turn CPU meshes (:mod:`enigma_runtime.mesh`) into GPU vertex and index buffers.

A scene's meshes are uploaded once (:meth:`SceneMeshes.upload`) and kept until another scene is
rendered. Vertex fields that are not 32 bits wide are converted to 32-bit ones, the only kinds
moderngl's vertex formats name; :attr:`GpuMesh.fields` records the resulting layout, which
:mod:`enigma_runtime.state_cache` matches against the layouts programs declare.
:func:`fullscreen_vertices` is the quad (two triangles) a fullscreen pass draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .vertices import VERTEX_DTYPE

__all__ = ["FULLSCREEN_VERTEX_COUNT", "GpuMesh", "SceneMeshes", "fullscreen_vertices", "mesh_layout", "upload_mesh"]


@dataclass
class GpuMesh:
    """A scene mesh uploaded once: vertex and index buffers, layout, and the CPU regions."""

    mesh: object
    vbo: object
    ibo: object
    fields: list  # (name, offset, size_bytes, moderngl format)
    stride: int
    count: int

    def release(self) -> None:
        self.vbo.release()
        self.ibo.release()


def mesh_layout(dtype: np.dtype) -> tuple[np.dtype, list, int]:
    """The moderngl layout of a structured vertex dtype (non-32-bit fields converted)."""
    conv = []
    for name in dtype.names:
        base, shape = dtype.fields[name][0].base, dtype.fields[name][0].shape
        count = int(np.prod(shape)) if shape else 1
        kind = "i4" if base.kind == "i" else ("u4" if base.kind == "u" else "f4")
        conv.append((name, "<" + kind, count))
    conv_dtype = np.dtype(conv)
    fields = []
    for name, kind, count in conv:
        offset = conv_dtype.fields[name][1]
        fields.append((name, offset, 4 * count, f"{count}{kind[1]}"))
    return conv_dtype, fields, conv_dtype.itemsize


def upload_mesh(ctx, mesh) -> GpuMesh | None:
    """One mesh as GPU buffers; None for a mesh with nothing to draw."""
    vertices = getattr(mesh, "vertices", None)
    indices = getattr(mesh, "indices", None)
    if vertices is None or indices is None or len(vertices) == 0 or len(indices) == 0:
        return None
    dtype, fields, stride = mesh_layout(vertices.dtype)
    data = np.zeros(len(vertices), dtype)
    for name in dtype.names:
        data[name] = vertices[name]
    vbo = ctx.buffer(data.tobytes())
    ibo = ctx.buffer(np.ascontiguousarray(indices, dtype=np.uint32).tobytes())
    return GpuMesh(mesh, vbo, ibo, fields, stride, len(indices))


@dataclass
class SceneMeshes:
    """The meshes of the scene last rendered and their GPU buffers.

    Attributes:
        scene: The scene they were built for.
        meshes: Geometry name -> CPU mesh.
        gpu: Geometry name -> :class:`GpuMesh` (None for an empty mesh).
    """

    scene: object
    meshes: dict
    gpu: dict

    @classmethod
    def upload(cls, ctx, scene, meshes: dict) -> SceneMeshes:
        """Upload every mesh of ``meshes`` (built for ``scene``)."""
        return cls(scene, meshes, {name: upload_mesh(ctx, mesh) for name, mesh in meshes.items()})

    def release(self) -> None:
        for gm in self.gpu.values():
            if gm is not None:
                gm.release()


#: Vertices a fullscreen pass draws (two triangles of :func:`fullscreen_vertices`).
FULLSCREEN_VERTEX_COUNT = 6


def fullscreen_vertices() -> np.ndarray:
    """The quad a fullscreen pass draws, as two triangles: the unit square, positions = texture coordinates.

    A quad, as Iris draws, not one oversized triangle: packs rescale ``gl_Position`` in their
    vertex shaders to draw a fullscreen pass into part of the screen (half-resolution volumetric
    light: ``gl_Position.xy = (gl_Position.xy * 0.5 + 0.5) * 0.5 * 2.0 - 1.0``), and a rescaled
    triangle covers only half of the part they meant.
    """
    v = np.zeros(FULLSCREEN_VERTEX_COUNT, VERTEX_DTYPE)
    v["vaPosition"] = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0),
                       (0.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
    v["vaUV0"] = v["vaPosition"][:, :2]
    v["vaColor"] = 1.0
    v["vaNormal"] = (0.0, 0.0, 1.0)
    v["vaUV2"] = (0, 240)
    v["mc_Entity"] = (-1.0, 0.0, 0.0, 0.0)
    v["mc_midTexCoord"] = (0.5, 0.5)
    v["at_tangent"] = (1.0, 0.0, 0.0, 1.0)
    return v
