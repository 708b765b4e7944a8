"""A GPU probe of EnigmaDefault's GLSL libraries: one compute program, built through the real
compiler against the pack's `lib/` and `include/`, that evaluates the function a mode picks on one
vec4 of inputs per invocation and writes one vec4 of outputs (storage buffers 0 and 1)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load
from enigma_pack.resolve.resolver import Selection

PACK = Path(__file__).resolve().parent.parent / "packs" / "EnigmaDefault"


class LibraryProbe:
    """The compiled probe, its mode table and the option values it was built with."""

    def __init__(self, ctx, text: str, values: dict[str, str], modes: dict[str, int], dtype=np.float64):
        from enigma_pack.core.glsl.prepare import prepare_text

        self.ctx = ctx
        self.program = ctx.compute_shader(prepare_text(text))
        self.values = values
        self.modes = modes
        self.dtype = dtype

    def number(self, name: str) -> float:
        return float(self.values[name])

    def set(self, **uniforms) -> None:
        """Set uniforms the functions read, from arrays (matrices given row-major, as numpy writes them)."""
        for name, value in uniforms.items():
            if name in self.program:
                arr = np.asarray(value, dtype=np.float32)
                self.program[name].write(arr.T.tobytes() if arr.ndim == 2 else arr.tobytes())

    def run(self, mode: str, inputs, uniforms: dict | None = None) -> np.ndarray:
        """Evaluate ``mode`` over ``inputs`` (N x 4, or N scalars put in every lane); N x 4 outputs.

        ``uniforms`` sets scalar or vector uniforms for this run (``sunPosition``, ``rainStrength``, …).
        """
        data = np.asarray(inputs, dtype=np.float32)
        if data.ndim == 1:
            data = np.stack([data, data, data, data], axis=1)
        data = np.ascontiguousarray(data.reshape(-1, 4))
        n = len(data)
        src = self.ctx.buffer(data.tobytes())
        dst = self.ctx.buffer(reserve=max(n, 1) * 16)
        try:
            src.bind_to_storage_buffer(0)
            dst.bind_to_storage_buffer(1)
            for name, value in (uniforms or {}).items():
                if name in self.program:
                    self.program[name] = value
            self.program["probeMode"] = self.modes[mode]
            self.program["probeCount"] = n
            self.program.run((n + 63) // 64)
            self.ctx.memory_barrier()
            return np.frombuffer(dst.read(), dtype=np.float32).reshape(n, 4).astype(self.dtype)
        finally:
            src.release()
            dst.release()


def build_probe(ctx, root: Path, text: str, modes: dict[str, int], defines: dict | None = None,
                dtype=np.float64) -> LibraryProbe:
    """Build ``text`` as `program/composite.csh` of a pack holding EnigmaDefault's libraries (in
    ``root``) with option ``defines``, and compile the flattened result."""
    shaders = root / "shaders"
    for sub in ("lib", "include"):
        shutil.copytree(PACK / "shaders" / sub, shaders / sub)
    shutil.copy(PACK / "shaders" / "bundle.json", shaders / "bundle.json")
    (shaders / "program").mkdir()
    (shaders / "program" / "composite.csh").write_text(text, encoding="utf-8")
    out = root / "out"
    result = build_pack(root, out, Selection(defines=dict(defines or {}), use_selection_file=False))
    assert result.ok, [d.concise() for d in result.errors]
    manifest = load(out)
    record = manifest["programs"]["composite_compute"]["stages"]["compute"]
    return LibraryProbe(ctx, (out / record["path"]).read_text(encoding="utf-8"), manifest["options"]["values"],
                        modes, dtype)
