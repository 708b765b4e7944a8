"""Every library function of a pack, evaluated on the GPU at its extreme inputs.

:func:`library_functions` reads the pure functions of GLSL library files (float, vecN and int
parameters and results, no ``out`` parameters, no samplers); :func:`sweep` compiles one compute
probe that calls each of them (through the real compiler, as :mod:`probe` does), feeds every
function inputs drawn from its parameters' domains — typical values and the extremes (0, the
smallest normal floats, 1 - 1e-7, ±65504 and far past it, world coordinates 30,000,000 blocks
out, directions on and just off the axes) — and reports per function how many outputs were NaN or
infinite and, where a float64 reference is known (:data:`REFERENCES`), the worst relative error.

Domains come from the parameter names, the way the libraries name them (``dir``/``normal`` unit
vectors, ``cos…``/``NdotL`` in -1..1, ``rough…``/``mask``/``rain`` in 0..1, ``dist``/``depth``
0..1e6, ``color``/``x`` HDR values up to 1e6, ``xz``/``world``/``pos`` up to ±3e7, ``index``/
``count`` small integers). ``tests/test_precision.py`` asserts the result; ``benchmarks/
bench_precision.py`` prints it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import moderngl
import numpy as np

from enigma_runtime.uniforms import UniformWriter
from probe import build_probe

__all__ = ["Function", "Row", "library_functions", "sweep"]

_TYPES = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4, "int": 1}
_HEAD = re.compile(r"^(float|vec2|vec3|vec4|int)\s+([A-Za-z_]\w*)\s*\(([^()]*)\)\s*\{", re.M)
_PARAM = re.compile(r"^(?:(?:in|const|highp|mediump|lowp)\s+)*(float|vec2|vec3|vec4|int)\s+([A-Za-z_]\w*)$")
SLOTS = 12  # floats of input per invocation


@dataclass(frozen=True, slots=True)
class Function:
    """A pure library function: its file, result type, name and ``(type, name)`` parameters."""

    file: str
    result: str
    name: str
    params: tuple[tuple[str, str], ...]

    @property
    def signature(self) -> str:
        return f"{self.result} {self.name}({', '.join(f'{t} {n}' for t, n in self.params)})"


@dataclass(slots=True)
class Row:
    """What one function gave at its extreme inputs."""

    function: Function
    samples: int
    nan: int = 0
    inf: int = 0
    worst_relative: float | None = None
    worst_input: list[float] = field(default_factory=list)


def library_functions(paths: list[Path], root: Path) -> list[Function]:
    """The pure functions of the GLSL files (see the module docstring), in file order."""
    out = []
    for path in paths:
        text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", path.read_text(encoding="utf-8"), flags=re.S)
        for m in _HEAD.finditer(text):
            params = []
            ok = True
            for raw in [p.strip() for p in m.group(3).split(",") if p.strip() and p.strip() != "void"]:
                pm = _PARAM.match(" ".join(raw.split()))
                if pm is None:
                    ok = False
                    break
                params.append((pm.group(1), pm.group(2)))
            if ok and sum(_TYPES[t] for t, _n in params) <= SLOTS:
                out.append(Function(path.relative_to(root).as_posix(), m.group(1), m.group(2), tuple(params)))
    return out


# -- domains -------------------------------------------------------------------------------------

_TINY = float(np.finfo(np.float32).tiny)


def _units(rng, n: int) -> np.ndarray:
    axes = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
            (1, 1e-6, 0), (0, -1e-6, 1), (1e-7, 1, 0), (0.6, 0.8, 0)]
    v = rng.normal(size=(max(0, n - len(axes)), 3))
    v = np.concatenate([np.asarray(axes, float), v])
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _domain(name: str, kind: str, rng, n: int) -> np.ndarray:
    """``n`` values (``(n, components)``) for a parameter called ``name`` of type ``kind``."""
    comps = _TYPES[kind]
    low = name.lower()
    if kind == "int":
        if re.search(r"count", low):
            pool = [1, 2, 3, 7, 16, 64, 256]
        elif re.search(r"index|^i$|tile|lod", low):
            pool = [0, 1, 2, 6, 7, 15, 63]
        elif re.search(r"id$|^id|entity", low):
            pool = [-1, 0, 10, 21, 30, 51, 59, 60, 1000]
        else:
            pool = [0, 1, -1, 7, 30000064, -30000064, 2**24 + 1, -(2**24) - 1]
        return rng.choice(pool, size=(n, 1)).astype(np.float64)
    if comps == 3 and re.search(r"dir|normal|^n$|^v$|^l$|^n[a-z]*$", low):
        return _units(rng, n)
    if comps == 3 and low.startswith("view") and "dir" not in low:
        # A view-space point in front of the camera: from the near plane out to far past the fog.
        xy = rng.choice([0.0, -0.5, 1.0, 64.5, -1e4, 3e7], size=(n, 2))
        z = rng.choice([-0.05, -0.0500001, -1.0, -256.0, -1e4, -1e6], size=(n, 1))
        return np.concatenate([xy, z], axis=1)
    if re.search(r"boost", low):
        pool = [1.0, 1.0000001, 1.5, 2.0, 100.0]
    elif re.search(r"^cos|ndotl|ndotv|^mu$|cosangle", low):
        pool = [-1.0, -0.5, -1e-7, 0.0, 1e-7, 0.3, 0.9999999, 1.0]
    elif re.search(r"rough|mask|level|strength|amount|rain|wet|dark|noise|fallback|^f0$|boost|^t$|^g$|share|fade|sky", low):
        pool = [0.0, _TINY, 1e-7, 0.25, 0.5, 0.9999999, 1.0]
    elif re.search(r"sharp", low):
        pool = [0.0, 1.0, 100.0, 1e4, 1e6]
    elif re.search(r"dist|depth|thick|stored|foot|height|far", low):
        pool = [0.0, _TINY, 1e-6, 0.05, 1.0, 16.0, 256.0, 1e4, 1e6]
    elif re.search(r"world|xz|pos|origin|^p$|player", low):
        pool = [0.0, -0.5, 0.5, 64.5, -257.25, 1e4 + 0.5, 3e7 + 64.5, -3e7 - 64.5]
    elif re.search(r"uv|coord", low):
        pool = [0.0, 1e-7, 0.5, 0.9999999, 1.0]
    elif re.search(r"pixel|frag|screen|size", low):
        pool = [0.0, 0.5, 1.0, 1919.5, 4095.5, 16384.0]
    elif re.search(r"clip|xy$|^xy", low):
        pool = [-1.0, -0.999, 0.0, 1e-7, 0.5, 1.0]
    elif re.search(r"color|colour|rgb|^c$|^x$|^e$|linear|background|light|hdr|value", low):
        pool = [0.0, _TINY, 1e-7, 0.18, 1.0, 12.0, 1e3, 65504.0, 1e6]
    elif re.search(r"time|^t[a-z]*$", low):
        pool = [0.0, 0.016, 600.0, 3599.9]
    else:
        pool = [-1e6, -1.0, -1e-7, 0.0, 1e-7, 0.5, 1.0, 1e6]
    return rng.choice(pool, size=(n, comps))


def inputs(fn: Function, rng, n: int) -> np.ndarray:
    """``(n, SLOTS)`` float64 inputs: each parameter from its domain, packed in order."""
    cols = [_domain(name, kind, rng, n) for kind, name in fn.params]
    data = np.concatenate(cols, axis=1) if cols else np.zeros((n, 0))
    return np.concatenate([data, np.zeros((n, SLOTS - data.shape[1]))], axis=1)


# -- the probe -----------------------------------------------------------------------------------

def _call(fn: Function) -> str:
    args, slot = [], 0
    for kind, _name in fn.params:
        c = _TYPES[kind]
        parts = [f"x[{slot + k}]" for k in range(c)]
        slot += c
        if kind == "int":
            args.append(f"int({parts[0]})")
        elif kind == "float":
            args.append(parts[0])
        else:
            args.append(f"{kind}({', '.join(parts)})")
    call = f"{fn.name}({', '.join(args)})"
    return {"float": f"vec4({call}, 0.0, 0.0, 0.0)", "int": f"vec4(float({call}), 0.0, 0.0, 0.0)",
            "vec2": f"vec4({call}, 0.0, 0.0)", "vec3": f"vec4({call}, 0.0)", "vec4": call}[fn.result]


def probe_text(includes: list[str], fns: list[Function], constants: list[str]) -> str:
    lines = ["#version 430", "layout(local_size_x = 64) in;"]
    # Every sampler the libraries may ask the core to declare (unbound: they read zero here).
    for name in ("DEPTHTEX0", "DEPTHTEX1", "DEPTHTEX2", "SHADOWTEX0", "SHADOWTEX1", "NOISETEX", "GTEXTURE",
                 "LIGHTMAP", "NORMALS", "SPECULAR", *(f"COLORTEX{i}" for i in range(16)),
                 *(f"SHADOWCOLOR{i}" for i in range(8))):
        lines.append(f"#define ENIGMA_USE_{name}")
    lines += [f'#include "{inc}"' for inc in includes]
    lines += ["layout(std430, binding = 0) readonly buffer Inputs { float inputs[]; };",
              "layout(std430, binding = 1) writeonly buffer Outputs { vec4 outputs[]; };",
              "uniform int probeMode;", "uniform int probeCount;", "void main() {",
              "    int i = int(gl_GlobalInvocationID.x);", "    if (i >= probeCount) { return; }",
              f"    float x[{SLOTS}];",
              f"    for (int k = 0; k < {SLOTS}; k++) {{ x[k] = inputs[i * {SLOTS} + k]; }}",
              "    vec4 y = vec4(0.0);"]
    # A switch, not an if-else chain: a hundred nested `else if`s lost the later branches on llvmpipe.
    lines.append("    switch (probeMode) {")
    for mode, fn in enumerate(fns):
        lines.append(f"    case {mode}: y = {_call(fn)}; break;")
    for k, name in enumerate(constants):
        lines.append(f"    case {len(fns) + k}: y = vec4(float({name})); break;")
    lines += ["    default: break;", "    }", "    outputs[i] = y;", "}", ""]
    return "\n".join(lines)


def _run(probe, mode: int, data: np.ndarray) -> np.ndarray:
    n = len(data)
    ctx = probe.ctx
    src = ctx.buffer(np.ascontiguousarray(data, np.float32).tobytes())
    dst = ctx.buffer(reserve=max(n, 1) * 16)
    try:
        src.bind_to_storage_buffer(0)
        dst.bind_to_storage_buffer(1)
        probe.program["probeMode"] = mode
        probe.program["probeCount"] = n
        probe.program.run((n + 63) // 64)
        ctx.memory_barrier()
        return np.frombuffer(dst.read(), dtype=np.float32).reshape(n, 4).astype(np.float64)
    finally:
        src.release()
        dst.release()


# -- float64 references ---------------------------------------------------------------------------
# name -> (output components, reference(x (n, SLOTS) float64 as passed), constants it needs).
# The inputs are rounded to float32 first, as the GPU sees them.

def _clamp(x, lo, hi):
    return np.minimum(np.maximum(x, lo), hi)


def _srgb_encode(v):
    v = _clamp(v, 0.0, 1.0)
    return np.where(v <= 0.0031308, v * 12.92, 1.055 * np.power(v, 1 / 2.4) - 0.055)


REFERENCES = {
    ("saturate", "float"): (1, lambda x, k: _clamp(x[:, 0], 0.0, 1.0), ()),
    ("pow2", "float"): (1, lambda x, k: x[:, 0] ** 2, ()),
    ("pow4", "float"): (1, lambda x, k: x[:, 0] ** 4, ()),
    ("pow5", "float"): (1, lambda x, k: x[:, 0] ** 5, ()),
    ("fresnelSchlick", "float"): (1, lambda x, k: x[:, 1] + (1 - x[:, 1]) * (1 - _clamp(x[:, 0], 0, 1)) ** 5, ()),
    ("henyeyGreenstein", "float"): (1, lambda x, k: (1 - x[:, 1] ** 2) / (4 * math.pi * np.maximum(
        1 + x[:, 1] ** 2 - 2 * x[:, 1] * x[:, 0], 1e-4) ** 1.5), ()),
    ("srgbEncode", "float"): (1, lambda x, k: _srgb_encode(x[:, 0]), ()),
    ("bloomEncode", "float"): (1, lambda x, k: _clamp(x[:, 0] / k["BLOOM_RANGE"], 0, 1) ** 0.25, ("BLOOM_RANGE",)),
    ("bloomDecode", "float"): (1, lambda x, k: x[:, 0] ** 4 * k["BLOOM_RANGE"], ("BLOOM_RANGE",)),
    ("softDepthCompare", "float"): (1, lambda x, k: _clamp((x[:, 0] - x[:, 1]) * x[:, 2] + 1, 0, 1), ()),
    ("waterTransmittance", "float"): (1, lambda x, k: np.exp(-k["WATER_EXTINCTION"] * np.maximum(x[:, 0], 0)),
                                      ("WATER_EXTINCTION",)),
    ("lottesCurve", "float"): (1, lambda x, k: np.minimum(
        _clamp(x[:, 0], 0, k["TONEMAP_INPUT_MAX"]) ** k["LOTTES_A"]
        / (_clamp(x[:, 0], 0, k["TONEMAP_INPUT_MAX"]) ** (k["LOTTES_A"] * k["LOTTES_D"]) * k["LOTTES_B"] + k["LOTTES_C"]), 1.0),
        ("TONEMAP_INPUT_MAX", "LOTTES_A", "LOTTES_B", "LOTTES_C", "LOTTES_D")),
    ("wrapWorld", "int"): (1, lambda x, k: np.sign(x[:, 0]) * (np.abs(x[:, 0]) % k["WORLD_WRAP"]), ("WORLD_WRAP",)),
    # The engine pack's core (near and far are the frame's uniforms).
    ("enigmaLinearizeDepth", "float"): (1, lambda x, k: 2 * k["near"] * k["far"] / np.maximum(
        k["far"] + k["near"] - (x[:, 0] * 2 - 1) * (k["far"] - k["near"]), k["EPSILON"]), ("near", "far", "EPSILON")),
    ("enigmaDelinearizeDepth", "float"): (1, lambda x, k: ((k["far"] + k["near"] - 2 * k["near"] * k["far"]
                                                            / np.maximum(x[:, 0], k["EPSILON"]))
                                                           / np.maximum(k["far"] - k["near"], k["EPSILON"])) * 0.5 + 0.5,
                                          ("near", "far", "EPSILON")),
    ("enigmaSafeNormalize", "vec3"): (3, lambda x, k: x[:, :3] / np.maximum(np.linalg.norm(x[:, :3], axis=1, keepdims=True),
                                                                           k["EPSILON"]), ("EPSILON",)),
    ("materialId", "float"): (1, lambda x, k: np.floor(x[:, 0] + 0.5), ()),
}


def _relative(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    # Relative error, with an absolute floor of 1e-3: near zero, float32's cancellation (1 - (1 - 1e-6))
    # is an absolute error of ~1e-8, not a relative one.
    scale = np.maximum(np.abs(want), 1e-3)
    return np.abs(got - want) / scale


_SENTINEL = 7.25
_CHUNK = 16


def _probes(ctx, tmp: Path, includes: list[str], fns: list[Function], constants: list[str]):
    """``[(probe, functions, constants)]`` covering ``fns``: probes of up to :data:`_CHUNK`
    functions, each checked with a sentinel case after the others (one llvmpipe build lost the
    switch cases after a call of a looping, texture-sampling function), split until it holds."""
    out = []
    todo = [(fns[i:i + _CHUNK], constants if i == 0 else []) for i in range(0, len(fns), _CHUNK)]
    count = 0
    while todo:
        chunk, consts = todo.pop(0)
        # A function defined only for some stages (under `#if`) is unknown to a compute shader:
        # drop what the driver says it cannot find and build again.
        for _attempt in range(3):
            text = probe_text(includes, chunk, [*consts, repr(_SENTINEL)])
            count += 1
            try:
                probe = build_probe(ctx, tmp / f"probe{count}", text, {}, dtype=np.float64)
                break
            except moderngl.Error as exc:
                missing = set(re.findall(r"no function with name '(\w+)'", str(exc)))
                if not missing:
                    raise
                chunk = [f for f in chunk if f.name not in missing]
        else:
            raise RuntimeError("the probe did not build")
        sentinel = _run(probe, len(chunk) + len(consts), np.zeros((1, SLOTS)))[0, 0]
        if sentinel == _SENTINEL or len(chunk) <= 1:
            out.append((probe, chunk, consts))
            continue
        probe.program.release()
        half = len(chunk) // 2
        todo[:0] = [(chunk[:half], consts), (chunk[half:], [])]
    return out


def sweep(ctx, tmp: Path, pack_root: Path, libs: list[str], includes: list[str], uniforms: dict | None = None,
          samples: int = 400, seed: int = 1) -> list[Row]:
    """Rows for every pure function of ``libs`` (files under ``pack_root/shaders``), evaluated through
    probes built from ``includes``; ``uniforms`` (a frame's values, ``frame_uniforms(...).values``)
    are written first: the functions read the frame."""
    shaders = pack_root / "shaders"
    fns = library_functions([shaders / lib for lib in libs], shaders)
    needed = sorted({c for f in fns for c in REFERENCES.get((f.name, f.params[0][0] if f.params else ""), (0, 0, ()))[2]})
    rng = np.random.default_rng(seed)
    rows = []
    consts: dict[str, float] = {}
    for probe, chunk, chunk_consts in _probes(ctx, tmp, includes, fns, needed):
        if uniforms:
            UniformWriter(probe.program).apply(uniforms)
        for k, name in enumerate(chunk_consts):
            consts[name] = float(_run(probe, len(chunk) + k, np.zeros((1, SLOTS)))[0, 0])
        for mode, fn in enumerate(chunk):
            rows.append(_evaluate(probe, mode, fn, rng, samples, consts))
        probe.program.release()
    return rows


def _evaluate(probe, mode: int, fn: Function, rng, samples: int, consts: dict) -> Row:
    data = inputs(fn, rng, samples).astype(np.float32).astype(np.float64)
    out = _run(probe, mode, data)
    comps = _TYPES[fn.result]
    got = out[:, :comps]
    row = Row(fn, samples, int(np.isnan(got).sum()), int(np.isinf(got).sum()))
    ref = REFERENCES.get((fn.name, fn.params[0][0] if fn.params else ""))
    if ref is not None:
        with np.errstate(all="ignore"):
            want = np.asarray(ref[1](data, consts), np.float64).reshape(samples, -1)[:, :comps]
            # Where float64 itself leaves float32's range, the GPU may say inf: not an error.
            finite = np.isfinite(want) & (np.abs(want) < 3.4e38) & np.isfinite(got)
            rel = np.where(finite, _relative(got, want), 0.0)
        worst = int(np.argmax(rel.max(axis=1)))
        row.worst_relative = float(rel.max())
        row.worst_input = [float(v) for v in data[worst, : sum(_TYPES[t] for t, _n in fn.params)]]
    return row
