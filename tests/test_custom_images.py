"""Iris custom images (`image.<name>`, feature CUSTOM_IMAGES): planned into the manifest with their
diagnostics, created by the runtime in 2D and 3D, written by a compute pass through the image
uniform, read by a later pass through the named sampler, and cleared per frame when asked."""

from __future__ import annotations

import json

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.resolve.resolver import Selection

VSH = """#version 330 core
in vec3 vaPosition;
in vec2 vaUV0;
out vec2 texcoord;
void main() {
    gl_Position = vec4(vaPosition.xy * 2.0 - 1.0, 0.0, 1.0);
    texcoord = vaUV0;
}
"""

# composite_a: a compute pass before composite, storing into both images.
CSH = """#version 430 core
layout(local_size_x = 8, local_size_y = 4) in;
const ivec3 workGroups = ivec3(1, 1, 1);
layout(rgba16f) uniform image2D ramp;
layout(r32ui) uniform uimage3D counts;
uniform int frameCounter;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    imageStore(ramp, p, vec4(float(p.x) / 8.0, float(p.y) / 4.0, 0.5, 1.0));
    if (p.x < 4) {
        // counts is not cleared: each frame adds one, so frame N reads N + 1.
        uint before = imageLoad(counts, ivec3(p.x, p.y, 2)).r;
        imageStore(counts, ivec3(p.x, p.y, 2), uvec4(before + 1u));
    }
}
"""

FSH = """#version 430 core
in vec2 texcoord;
uniform sampler2D rampSampler;
uniform usampler3D countSampler;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;
void main() {
    vec2 ramp = texelFetch(rampSampler, ivec2(min(texcoord * vec2(8.0, 4.0), vec2(7.0, 3.0))), 0).rg;
    uint n = texelFetch(countSampler, ivec3(1, 1, 2), 0).r;
    outColor = vec4(ramp, float(n) / 8.0, 1.0);
}
"""

PROPS = """iris.features.required = CUSTOM_IMAGES COMPUTE_SHADERS
image.ramp = rampSampler RGBA RGBA16F HALF_FLOAT true false 8 4
image.counts = countSampler RED_INTEGER R32UI UNSIGNED_INT false false 4 4 4
"""


@pytest.fixture
def pack(make_pack):
    return make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH, "shaders/composite_a.csh": CSH,
                      "shaders/shaders.properties": PROPS})


def _build(pack, out):
    r = build_pack(pack, out, Selection(use_selection_file=False))
    assert r.ok, [d.concise() for d in r.errors]
    return r, json.loads((out / "manifest.json").read_text())


def test_images_reach_the_manifest(pack, tmp_path):
    r, m = _build(pack, tmp_path / "m")
    assert not [d for d in r.diagnostics if d.code in ("EP248", "EP249")]
    images = {i["name"]: i for i in m["images"]}
    assert images["ramp"] == {**images["ramp"], "sampler": "rampSampler", "format": "RGBA16F", "clear": True,
                              "relative": False, "size": [8, 4]}
    assert images["counts"]["format"] == "R32UI" and images["counts"]["size"] == [4, 4, 4]
    assert images["counts"]["clear"] is False


def test_manifests_without_images_have_no_images_key(make_pack, tmp_path):
    _, m = _build(make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH.replace("430", "430")}), tmp_path / "m")
    assert "images" not in m


BAD = [
    ("too-few", "image.a = s RGBA RGBA8 UNSIGNED_BYTE true false", "takes"),
    ("format", "image.a = s RGBA RGBA17F HALF_FLOAT true false 4 4", "Unknown image format `RGBA17F`"),
    ("bool", "image.a = s RGBA RGBA8 UNSIGNED_BYTE yes false 4 4", "`yes`"),
    ("relative-size", "image.a = s RGBA RGBA8 UNSIGNED_BYTE true true 0.5", "two screen-size factors"),
    ("absolute-size", "image.a = s RGBA RGBA8 UNSIGNED_BYTE true false 4 4 4 4", "1 to 3 sizes"),
    ("zero-size", "image.a = s RGBA RGBA8 UNSIGNED_BYTE true false 0 4", "1 to 3 sizes"),
]


@pytest.mark.parametrize("line, fragment", [c[1:] for c in BAD], ids=[c[0] for c in BAD])
def test_malformed_images_are_reported_at_their_line(make_pack, tmp_path, line, fragment):
    p = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH,
                   "shaders/shaders.properties": f"# images\n{line}\n"})
    r = build_pack(p, tmp_path / "m", Selection(use_selection_file=False))
    found = [d for d in r.diagnostics if d.code == "EP249"]
    assert len(found) == 1 and fragment in found[0].message, [d.concise() for d in r.diagnostics]
    assert found[0].span.path == "shaders/shaders.properties" and found[0].span.line == 2


@pytest.mark.gl
def test_compute_writes_images_and_a_later_pass_samples_them(pack, tmp_path, gl):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    out = tmp_path / "m"
    _, manifest = _build(pack, out)
    pipe = Pipeline.from_manifest(manifest, out, gl, (16, 8))
    try:
        scene = load_scene(None)
        frames = [pipe.render(scene, meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8)) for _ in range(3)]
        counts = pipe.resources.custom_images()["counts"][0]
        assert counts.size == (4, 4, 4)
    finally:
        pipe.release()
    image = frames[0].astype(int)
    # The ramp (cleared each frame, rewritten by the compute pass): red follows x in eighths, green y.
    cols = image[0, :, 0]
    assert abs(cols[0] - 0) <= 1 and abs(cols[-1] - round(7 / 8 * 255)) <= 1 and np.all(np.diff(cols) >= 0)
    rows = image[:, 0, 1]
    assert set(np.unique(rows)) <= {0, 64, 128, 191}
    # The counter image is never cleared: frame 1 reads 1, frame 3 reads 3.
    assert [int(round(f[0, 0, 2] / 255 * 8)) for f in frames] == [1, 2, 3]


@pytest.mark.gl
def test_block_atlas_resource_texture_reads_the_runtime_atlas(make_pack, tmp_path, gl):
    """`texture.composite.name = minecraft:textures/atlas/blocks.png` binds the block atlas the
    terrain is textured from (packs read block textures through it)."""
    from enigma_runtime.atlas import block_atlas
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    fsh = """#version 330 core
in vec2 texcoord;
uniform sampler2D blocks;
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;
void main() {
    outColor = texelFetch(blocks, ivec2(gl_FragCoord.xy) * 8 + ivec2(3, 5), 0);
}
"""
    pack = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": fsh,
                      "shaders/shaders.properties": "texture.composite.blocks = minecraft:textures/atlas/blocks.png\n"})
    out = tmp_path / "m"
    r, manifest = _build(pack, out)
    assert not [d for d in r.diagnostics if d.code == "EP436"]
    assert manifest["textures"][0]["resource_kind"] == "atlas"
    pipe = Pipeline.from_manifest(manifest, out, gl, (16, 8))
    try:
        image = pipe.render(load_scene(None), meshes={})
        assert not [d for d in pipe.diagnostics.sorted() if d.code == "EP436"]
    finally:
        pipe.release()
    atlas = block_atlas()
    # Output row 0 is the top of the frame, gl_FragCoord.y = 7.5 there; atlas row 0 is v = 0.
    ys, xs = np.mgrid[0:8, 0:16]
    want = atlas[(7 - ys) * 8 + 5, xs * 8 + 3]
    np.testing.assert_array_equal(image[..., :3], want[..., :3])  # the screen's alpha is opaque


# -- shader storage buffers ----------------------------------------------------------------------

SSBO_CSH = """#version 430 core
layout(local_size_x = 4) in;
const ivec3 workGroups = ivec3(1, 1, 1);
layout(std430, binding = 2) buffer Counter { uint frames; uint lanes[4]; };
void main() {
    uint lane = gl_LocalInvocationID.x;
    lanes[lane] = lane * 10u;
    if (lane == 0u) {
        frames += 1u;  // never cleared: frame N sees N
    }
}
"""

SSBO_FSH = """#version 430 core
in vec2 texcoord;
layout(std430, binding = 2) buffer Counter { uint frames; uint lanes[4]; };
/* RENDERTARGETS: 0 */
layout(location = 0) out vec4 outColor;
void main() {
    outColor = vec4(float(frames) / 8.0, float(lanes[3]) / 255.0, 0.0, 1.0);
}
"""


def test_buffer_objects_reach_the_manifest_and_bad_ones_are_reported(make_pack, tmp_path):
    props = ("bufferObject.2 = 64\nbufferObject.3 = 16 true 0.5 0.5\nbufferObject.4 = 0\n"
             "bufferObject.5 = 64 data.bin\nbufferObject.6 = lots\nbufferObject.7 = 99999999999\n")
    p = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": FSH.replace("rampSampler", "a").replace("countSampler", "b"),
                   "shaders/shaders.properties": props})
    r = build_pack(p, tmp_path / "m", Selection(use_selection_file=False))
    m = json.loads((tmp_path / "m" / "manifest.json").read_text())
    got = {b["index"]: b for b in m["buffers"]}
    assert got[2]["size"] == 64 and not got[2]["relative"]
    assert got[3]["relative"] and got[3]["scale"] == [0.5, 0.5]
    assert 4 not in got and 5 in got and 6 not in got and 7 not in got  # size 0 declares none
    lines = sorted(d.span.line for d in r.diagnostics if d.code == "EP250")
    assert lines == [4, 5, 6]


@pytest.mark.gl
def test_storage_buffer_persists_across_frames_and_passes(make_pack, tmp_path, gl):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    p = make_pack({"shaders/composite.vsh": VSH, "shaders/composite.fsh": SSBO_FSH, "shaders/composite_a.csh": SSBO_CSH,
                   "shaders/shaders.properties": "iris.features.required = SSBO\nbufferObject.2 = 20\n"})
    out = tmp_path / "m"
    r, manifest = _build(p, out)
    assert not [d for d in r.diagnostics if d.code == "EP248"]
    pipe = Pipeline.from_manifest(manifest, out, gl, (8, 4))
    try:
        frames = [pipe.render(load_scene(None), meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8)) for _ in range(3)]
    finally:
        pipe.release()
    assert [int(round(f[0, 0, 0] / 255 * 8)) for f in frames] == [1, 2, 3]
    assert all(int(f[0, 0, 1]) == 30 for f in frames)
