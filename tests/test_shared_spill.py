"""Compute programs over the driver's shared-memory limit: the `shared` arrays that do not fit move to a
per-work-group slice of a storage buffer (:mod:`enigma_pack.core.glsl.shared`), the runtime binds it,
the result is the same numbers, and lint says so (EP406)."""

from __future__ import annotations

import re

import numpy as np
import pytest

from enigma_pack.core.glsl.prepare import prepare_stage
from enigma_pack.core.glsl.shared import GL_MINIMUM_SHARED, shared_variables, spill_shared, type_size

WG = "gl_WorkGroupID.x + gl_NumWorkGroups.x * (gl_WorkGroupID.y + gl_NumWorkGroups.y * gl_WorkGroupID.z)"

# Two arrays, 36 KiB together: 24 KiB of floats and 12 KiB of vec4s.
TWO_ARRAYS = """#version 430 core
layout(local_size_x = 64) in;
layout(std430, binding = 0) buffer Out { float result[]; };
// shared float big[6144]; (a comment stays as it is)
shared float big[6144];
shared vec4 small[768];
#define LOAD(k) big[(k) + 1] * 2.0 \\
    + small[k].x
void main() {
    uint i = gl_LocalInvocationIndex;
    big[i] = float(i); small[i] = vec4(i);
    barrier();
    memoryBarrierShared();
    result[i] = LOAD(i) + big[i + 1u] - small[i].y + float(big.length());
}
"""


def _code(text: str) -> str:
    """``text`` without comments (to look for accesses left behind)."""
    return re.sub(r"//[^\n]*", "", text)


# -- pure ----------------------------------------------------------------------------------------


def test_the_larger_array_moves_and_every_access_is_rewritten():
    out, spill = spill_shared(TWO_ARRAYS, 32768)
    assert out.count("\n") == TWO_ARRAYS.count("\n")
    assert spill is not None and spill.declared == 6144 * 4 + 768 * 16 == 36864
    assert [(a.name, a.binding, a.slice_bytes, a.line) for a in spill.arrays] == [("big", 15, 24576, 5)]
    assert spill.kept == 768 * 16 <= 32768
    lines = out.split("\n")
    assert lines[3] == "// shared float big[6144]; (a comment stays as it is)"
    assert lines[4] == ("layout(std430, binding = 15) coherent buffer EnigmaShared_big "
                        "{ float enigma_shared_big[][6144]; };")
    assert lines[5] == "shared vec4 small[768];"
    # Every use of `big` (the macro body included), and only those, reads the work group's slice.
    assert not re.search(r"(?<![\w.])big\b", _code(out).replace("EnigmaShared_big", ""))
    assert _code(out).count(f"enigma_shared_big[{WG}]") == TWO_ARRAYS.count("big[") - 2 + 1  # + `big.length()`
    assert lines[6] == f"#define LOAD(k) enigma_shared_big[{WG}][(k) + 1] * 2.0 \\"
    assert f"enigma_shared_big[{WG}].length()" in lines[13]
    assert "small[i].y" in lines[13]
    # barrier() and memoryBarrierShared() order the buffer too.
    assert lines[11] == "    { memoryBarrierBuffer(); barrier(); }"
    assert lines[12] == "    { memoryBarrierShared(); memoryBarrierBuffer(); }"


def test_nothing_changes_when_it_fits_or_no_limit_is_known():
    for limit in (49152, None, 0):
        out, spill = spill_shared(TWO_ARRAYS, limit)
        assert out == TWO_ARRAYS and spill is None
    assert prepare_stage(TWO_ARRAYS, "compute", shared_limit=None) == prepare_stage(TWO_ARRAYS, "compute")
    assert prepare_stage(TWO_ARRAYS, "compute", shared_limit=49152).shared is None
    # Only compute stages are transformed.
    assert prepare_stage(TWO_ARRAYS, "fragment", shared_limit=32768).shared is None


def test_prepare_stage_spills_last_and_keeps_flattened_line_numbers():
    # A compatibility-profile stage: the compat rewrite adds lines after #version and a `#line`;
    # the record still names the flattened file's lines.
    src = TWO_ARRAYS.replace("#version 430 core", "#version 430 compatibility\n#extension GL_ARB_foo : enable")
    plain = prepare_stage(src, "compute")
    spilled = prepare_stage(src, "compute", shared_limit=32768)
    assert plain.rewritten and spilled.rewritten and plain.shared is None
    assert spilled.shared is not None and spilled.shared.arrays[0].line == 6
    assert src.split("\n")[5] == "shared float big[6144];"
    assert spilled.text.count("\n") == plain.text.count("\n")
    assert spilled.numbered().split("\n")[5].startswith("layout(std430, binding = 15)")


def test_several_names_in_one_declaration_and_two_dimensional_arrays():
    src = ("#version 450\nlayout(local_size_x = 256) in;\nshared vec3 tile[256][9], edge[4];\nshared uint count;\n"
           "float f(vec3 row[9]) { return row[0].x; }\n"
           "void main() { tile[0][1] = vec3(1); edge[0] = tile[1][2]; count = 1u; float x = f(tile[3]); }\n")
    assert [(v.name, v.dims, v.size) for v in shared_variables(src)] == [
        ("tile", (256, 9), 36864), ("edge", (4,), 64), ("count", (), 4)]
    out, spill = spill_shared(src, 32768)
    assert [a.name for a in spill.arrays] == ["tile"]
    lines = out.split("\n")
    assert lines[2] == ("shared vec3 edge[4]; layout(std430, binding = 15) coherent buffer EnigmaShared_tile "
                        "{ vec3 enigma_shared_tile[][256][9]; };")
    assert f"enigma_shared_tile[{WG}][0][1] = vec3(1)" in lines[5]
    assert f"edge[0] = enigma_shared_tile[{WG}][1][2]" in lines[5]
    # A row of the 2-D array passed whole keeps its type (vec3[9]).
    assert f"f(enigma_shared_tile[{WG}][3])" in lines[5]


def test_bindings_avoid_the_ones_the_stage_uses():
    src = ("#version 430\n#define LAST 15\nlayout(local_size_x = 1) in;\n"
           "layout(std430, binding = LAST) buffer A { float a[]; };\nlayout(binding = 14) uniform sampler2D s;\n"
           "shared float one[8192], two[9000];\nvoid main() { one[0] = two[0] + a[0]; }\n")
    out, spill = spill_shared(src, 16384)
    # 68768 bytes: both move, the larger first, to the highest free bindings.
    assert [(a.name, a.binding) for a in spill.arrays] == [("two", 13), ("one", 12)]
    assert "binding = 12) coherent buffer EnigmaShared_one" in out and "binding = 13" in out


def test_sizes_from_constants_and_macros():
    src = ("#version 430\n#define TILE 16\nconst int PAD = 2;\nlayout(local_size_x = 1) in;\n"
           "shared vec4 cache[(TILE + PAD) * (TILE + PAD)][8];\nvoid main() { cache[0][0] = vec4(0); }\n")
    assert shared_variables(src)[0].dims == (324, 8)
    assert type_size("vec4", (324, 8)) == 41472
    out, spill = spill_shared(src, 32768)
    assert spill.arrays[0].slice_bytes == 41472
    assert "vec4 enigma_shared_cache[][324][8];" in out


HEAD = "#version 430\nlayout(local_size_x = 1) in;\n"
CANNOT = [
    ("scalars alone", HEAD + "shared float a[16];\nshared vec4 s; shared float x;\nvoid main() {}\n", 16,
     "its scalars alone exceed the limit"),
    ("unknown size", HEAD + "shared float a[SIZE];\nshared float b[16384];\nvoid main() {}\n", 32768,
     "could not be sized"),
    ("shadowed by a local", HEAD + "shared float a[16384];\nfloat g() { float a = 1.0; return a; }\n", 32768,
     "shares its name with a local"),
    ("old version", "#version 330\n#extension GL_ARB_compute_shader : require\nshared float a[16384];\n", 32768,
     "need `#version 430`"),
]


@pytest.mark.parametrize("src, limit, reason", [c[1:] for c in CANNOT], ids=[c[0] for c in CANNOT])
def test_nothing_moves_when_it_cannot(src, limit, reason):
    out, spill = spill_shared(src, limit)
    assert out == src
    assert spill is not None and not spill.arrays and reason in spill.reason


def test_uniform_block_layout_shared_is_not_a_declaration():
    src = ("#version 430\nlayout(shared) uniform U { float u; };\nlayout(local_size_x = 1) in;\n"
           "shared float a[9000];\nvoid main() { a[0] = u; }\n")
    out, spill = spill_shared(src, 32768)
    assert [a.name for a in spill.arrays] == ["a"] and "layout(shared) uniform U" in out


# -- GL ------------------------------------------------------------------------------------------

# Work groups of 256 load 9 vec3 a invocation into 36 KiB of shared memory, then each invocation
# sums its neighbours' values and the group reduces them in a loop with a barrier per step (as
# Photon's sky SH does). Values are small integers, so float sums are exact.
REDUCE = """#version 430 core
layout(local_size_x = 256) in;
layout(std430, binding = 0) readonly buffer In { float values[]; };
layout(std430, binding = 1) writeonly buffer Out { vec4 neighbours[]; };
layout(std430, binding = 2) writeonly buffer Sums { vec4 sums[]; };
shared vec3 tile[256][9];
shared uint hits[64];
#define STEP(S) if (i < (S)) { for (uint k = 0u; k < 9u; ++k) tile[i][k] += tile[i + (S)][k]; } barrier();
void main() {
    uint i = gl_LocalInvocationIndex;
    uint g = gl_WorkGroupID.x + gl_NumWorkGroups.x * gl_WorkGroupID.y;
    float v = values[g * 256u + i];
    for (uint k = 0u; k < 9u; ++k) tile[i][k] = vec3(v * float(k + 1u), v, float(g));
    if (i < 64u) hits[i] = 0u;
    barrier();
    vec3 left = vec3(0.0), right = vec3(0.0);
    for (uint k = 0u; k < 9u; ++k) {
        left += tile[(i + 255u) % 256u][k];
        right += tile[(i + 1u) % 256u][k];
    }
    atomicAdd(hits[i % 64u], 1u);
    neighbours[g * 256u + i] = vec4(left.x + right.x, left.y - right.y, right.z, 0.0);
    barrier();
    for (uint s = 128u; s > 0u; s /= 2u) {
        if (i < s) {
            for (uint k = 0u; k < 9u; ++k) tile[i][k] += tile[i + s][k];
        }
        barrier();
    }
    STEP(0u)
    if (i == 0u) sums[g] = vec4(tile[0][0].x, tile[0][8].x, tile[0][4].y, float(hits[5]));
}
"""
GROUPS = (8, 4, 1)


def _expected(values: np.ndarray, bands: int):
    """What REDUCE (with ``bands`` bands) writes, in integers."""
    n = GROUPS[0] * GROUPS[1]
    v = values.reshape(n, 256).astype(np.int64)
    left, right = np.roll(v, 1, axis=1), np.roll(v, -1, axis=1)
    neighbours = np.zeros((n, 256, 4), np.int64)
    neighbours[..., 0] = (left + right) * (bands * (bands + 1) // 2)
    neighbours[..., 1] = (left - right) * bands
    neighbours[..., 2] = np.arange(n)[:, None] * bands
    sums = np.stack([v.sum(1), v.sum(1) * bands, v.sum(1), np.full(n, 4)], axis=1)
    return neighbours.reshape(-1, 4), sums


def _run(gl, text: str, spill, values: np.ndarray):
    n = GROUPS[0] * GROUPS[1]
    program = gl.compute_shader(text)
    buffers = [gl.buffer(values.astype(np.float32).tobytes()), gl.buffer(reserve=n * 256 * 16),
               gl.buffer(reserve=n * 16)]
    for b, buf in enumerate(buffers):
        buf.bind_to_storage_buffer(binding=b)
    for array in spill.arrays if spill is not None else ():
        buf = gl.buffer(reserve=n * array.slice_bytes)
        buf.bind_to_storage_buffer(binding=array.binding)
        buffers.append(buf)
    program.run(*GROUPS)
    gl.memory_barrier()
    out = (np.frombuffer(buffers[1].read(), np.float32).reshape(-1, 4),
           np.frombuffer(buffers[2].read(), np.float32).reshape(-1, 4))
    for buf in buffers:
        buf.release()
    program.release()
    return out


@pytest.mark.gl
def test_spilled_shared_memory_computes_the_same_numbers(gl):
    import moderngl
    from enigma_runtime.programs import shared_memory_limit

    values = np.random.default_rng(7).integers(-50, 50, GROUPS[0] * GROUPS[1] * 256)
    limit = shared_memory_limit(gl)
    assert limit is not None and limit >= GL_MINIMUM_SHARED
    if limit < 36864 + 256:
        with pytest.raises(moderngl.Error, match="(?i)shared memory"):
            gl.compute_shader(REDUCE)  # the reason for all this: it does not link here as written
    text, spill = spill_shared(prepare_stage(REDUCE, "compute").text, GL_MINIMUM_SHARED)
    assert [(a.name, a.slice_bytes) for a in spill.arrays] == [("tile", 36864)]
    assert "shared uint hits[64];" in text
    neighbours, sums = _run(gl, text, spill, values)
    want_neighbours, want_sums = _expected(values, 9)
    assert np.array_equal(neighbours, want_neighbours)
    assert np.array_equal(sums, want_sums)
    # The same computation with a tile that fits shared memory (5 bands of the 9) runs unchanged
    # and agrees with the same formulas.
    small = REDUCE.replace("[256][9]", "[256][5]").replace("9u", "5u").replace("tile[0][8]", "tile[0][4]")
    assert spill_shared(small, GL_MINIMUM_SHARED) == (small, None)
    neighbours5, sums5 = _run(gl, small, None, values)
    want_neighbours5, want_sums5 = _expected(values, 5)
    assert np.array_equal(neighbours5, want_neighbours5) and np.array_equal(sums5, want_sums5)


# An Iris pack whose compute pass keeps 36 KiB in shared memory: every invocation stores its work
# group's index in its row, and after the barrier checks a neighbour's row: red 0.6 when every value
# is its own group's (a slice shared between groups, or a missing barrier, shows as other colours).
SHARED_CSH = """#version 430 core
layout(local_size_x = 8, local_size_y = 4) in;
const vec2 workGroupsRender = vec2(1.0, 1.0);
layout(rgba8) uniform image2D colorimg2;
shared vec4 rows[32][72];
shared float mark[8];
void main() {
    uint i = gl_LocalInvocationIndex;
    float group = float(gl_WorkGroupID.x + 100u * gl_WorkGroupID.y);
    for (int k = 0; k < 72; ++k) rows[i][k] = vec4(group, float(k), 0.0, 1.0);
    if (i < 8u) mark[i] = group;
    barrier();
    uint n = (i + 7u) % 32u;
    bool ok = true;
    for (int k = 0; k < 72; ++k) ok = ok && rows[n][k] == vec4(group, float(k), 0.0, 1.0);
    ok = ok && mark[n % 8u] == group && rows.length() == 32 && rows[n].length() == 72;
    imageStore(colorimg2, ivec2(gl_GlobalInvocationID.xy), ok ? vec4(0.6, 0.0, 0.0, 1.0) : vec4(0.2, 0.9, 0.0, 1.0));
}
"""
COMPOSITE_FSH = """#version 330 core
uniform sampler2D colortex2;
in vec2 texcoord;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 out0;
void main() {
    out0 = vec4(texture(colortex2, texcoord).rg, 0.0, 1.0);
}
"""
COMPOSITE_VSH = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    texcoord = vaUV0;
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
}
"""


@pytest.fixture
def shared_pack(make_pack):
    return make_pack({"shaders/composite_a.csh": SHARED_CSH, "shaders/composite.fsh": COMPOSITE_FSH,
                      "shaders/composite.vsh": COMPOSITE_VSH}, name="shared_pack")


@pytest.mark.gl
def test_an_iris_pack_over_the_limit_renders_and_lints(gl, shared_pack, scene, tmp_path):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.programs import shared_memory_limit

    from enigma_pack.app.render import render_pack
    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load
    from enigma_pack.lint.driver import Driver
    from enigma_pack.lint.run import LintOptions, lint_pack

    result = render_pack(shared_pack, None, size=(64, 36))
    assert result.failure is None, [d.concise() for d in result.error_diagnostics or result.diagnostics]
    image = result.image
    # Every texel, the odd 64x36 edge included (8 x 9 work groups of 8 x 4).
    assert (image[..., 0] == 153).all() and (image[..., 1] == 0).all()

    limit = shared_memory_limit(gl)
    built = build_pack(shared_pack, tmp_path / "build")
    assert built.ok
    pipe = Pipeline.from_manifest(load(tmp_path / "build"), tmp_path / "build", gl, (64, 36))
    try:
        spill = pipe.programs["composite_a"].shared
        if limit < 36864 + 32:
            assert spill is not None and [a.name for a in spill.arrays] == ["rows"]
        else:
            assert spill is None  # NVIDIA: it fits shared memory, nothing moves
        frame = pipe.render(scene, meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
        assert (frame[..., 0] == 153).all()
    finally:
        pipe.release()
    assert not pipe.resources._shared  # the storage buffers went with the pipeline

    linted = lint_pack(shared_pack, LintOptions(use_cache=False))
    assert not linted.errors, [d.concise() for d in linted.errors]
    ep406 = [d for d in linted.diagnostics if d.code == "EP406"]
    assert len(ep406) == 1 and ep406[0].severity.value == "warning"
    assert ep406[0].span.path == "shaders/composite_a.csh" and ep406[0].span.line == 5
    message = ep406[0].message
    assert "declares 36896 bytes of shared memory" in message and "NVIDIA 49152, the GL minimum 32768" in message
    with Driver(compat=True) as driver:
        assert driver.shared_limit == limit  # lint prepares with the limit the runtime prepares with
    if limit < 36896:
        assert f"this driver allows {limit}" in message
        assert message.endswith("enigma-pack moves array `rows` to a storage buffer to render it here")


def test_lint_without_a_driver_still_reports_the_portability_limit(shared_pack):
    from enigma_pack.lint.run import LintOptions, lint_pack

    linted = lint_pack(shared_pack, LintOptions(driver=False))
    [d] = [d for d in linted.diagnostics if d.code == "EP406"]
    assert (d.span.path, d.span.line) == ("shaders/composite_a.csh", 5)
    assert d.message == ("Compute program `composite_a` declares 36896 bytes of shared memory; NVIDIA 49152, "
                         "the GL minimum 32768; where a driver allows less, enigma-pack moves array `rows` to "
                         "a storage buffer")


def test_on_a_driver_with_more_shared_memory_nothing_moves_but_lint_warns(shared_pack):
    from enigma_pack.build import resolve
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.lint.run import _shared_memory_diagnostic

    resolved, _ = resolve(shared_pack)
    pb = resolved.programs["composite_a"]
    assert prepare_stage(pb.stages["compute"].text, "compute", shared_limit=49152).shared is None
    diags = Diagnostics()
    _shared_memory_diagnostic("composite_a", pb, 49152, True, diags)
    [d] = list(diags)
    assert "this driver allows 49152, NVIDIA 49152" in d.message and "where a driver allows less" in d.message
    # Within the GL minimum there is nothing to say.
    small = Diagnostics()
    _shared_memory_diagnostic("x", resolved.programs["composite"], 32768, True, small)
    assert not list(small)


def test_arrays_sized_by_the_work_group_and_array_of_array_types_are_spilled():
    """Spectrum: `shared vec3[9] coeffs[gl_WorkGroupSize.x * gl_WorkGroupSize.y * gl_WorkGroupSize.z];`."""
    from enigma_pack.core.glsl.shared import spill_shared

    src = ("#version 440\nlayout(local_size_x = 16, local_size_y = 16) in;\n"
           "shared vec3[9] coeffs[gl_WorkGroupSize.x * gl_WorkGroupSize.y * gl_WorkGroupSize.z];\n"
           "shared float small[16];\n"
           "void main() { coeffs[gl_LocalInvocationIndex][2] = vec3(1.0); barrier(); small[0] = coeffs[0][2].x; }\n")
    out, spill = spill_shared(src, 32768)
    assert spill is not None and [a.name for a in spill.arrays] == ["coeffs"]
    assert spill.arrays[0].slice_bytes == 256 * 9 * 16
    lines = out.split("\n")
    assert len(lines) == len(src.split("\n"))
    assert "enigma_shared_coeffs[][256][9]" in lines[2] and lines[3] == "shared float small[16];"
    assert "coeffs[" not in lines[4].replace("enigma_shared_coeffs[", "")
