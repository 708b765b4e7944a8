"""Compute-shader mipmaps: every level of the four filters against a float64 numpy reference, on llvmpipe."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load

TESTS = Path(__file__).resolve().parent
PACKS = TESTS / "runtime_packs"

# Tolerances per texel and channel, against the reference computed from the level above as the
# GPU stored it: one step of 8-bit storage; for half floats 1e-3, relative above 1 (one f16 step
# is 2^-10 of the value).
TOLERANCE = {"RGBA8": 1.0 / 255.0, "RGBA16F": 1e-3}


# -- the reference ---------------------------------------------------------------------------------


def _decode(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((np.maximum(c, 0.04045) + 0.055) / 1.055) ** 2.4)


def _encode(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, np.float64)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.maximum(c, 0.0031308) ** (1.0 / 2.4) - 0.055)


def reference_level(src: np.ndarray, filter: str) -> np.ndarray:
    """The next level of ``src`` (``(H, W, 4)``, row 0 = GL row 0) under ``filter``, in float64."""
    h, w = src.shape[:2]
    dh, dw = max(1, h // 2), max(1, w // 2)
    ys = np.minimum(2 * np.arange(dh)[:, None] + np.array([0, 1]), h - 1)  # (dh, 2)
    xs = np.minimum(2 * np.arange(dw)[:, None] + np.array([0, 1]), w - 1)  # (dw, 2)
    quad = src.astype(np.float64)[ys[:, None, :, None], xs[None, :, None, :]]  # (dh, dw, 2, 2, 4)
    quad = quad.reshape(dh, dw, 4, 4)
    if filter in ("srgb", "alpha_srgb"):
        quad = np.concatenate([_decode(quad[..., :3]), quad[..., 3:]], axis=-1)
    out = quad.mean(axis=2)
    if filter in ("alpha", "alpha_srgb"):
        alpha = quad[..., 3:]
        weight = alpha.sum(axis=2)
        weighted = (quad[..., :3] * alpha).sum(axis=2) / np.where(weight > 0, weight, 1.0)
        out[..., :3] = np.where(weight > 0, weighted, out[..., :3])
    if filter in ("srgb", "alpha_srgb"):
        out[..., :3] = _encode(out[..., :3])
    return out


def _within(got: np.ndarray, want: np.ndarray, fmt: str) -> np.ndarray:
    tol = TOLERANCE[fmt]
    if fmt == "RGBA8":
        want = np.clip(want, 0.0, 1.0)
        return np.abs(got - want) <= tol + 1e-9
    return np.abs(got - want) <= tol * np.maximum(1.0, np.abs(want))


# -- pure helpers ----------------------------------------------------------------------------------

MIP_SIZES = [
    ("odd-37x20", (37, 20), [(37, 20), (18, 10), (9, 5), (4, 2), (2, 1), (1, 1)]),
    ("one-row", (5, 1), [(5, 1), (2, 1), (1, 1)]),
    ("single", (1, 1), [(1, 1)]),
    ("tall", (1, 4), [(1, 4), (1, 2), (1, 1)]),
]


@pytest.mark.parametrize("size, expected", [c[1:] for c in MIP_SIZES], ids=[c[0] for c in MIP_SIZES])
def test_mip_sizes_follow_gl(size, expected):
    from enigma_runtime.mipmaps import mip_sizes

    assert mip_sizes(size) == expected


IMAGE_FORMATS = [
    ("rgba8", "RGBA8", "rgba8", "float"),
    ("rgba16f", "RGBA16F", "rgba16f", "float"),
    ("rgba32f", "RGBA32F", "rgba32f", "float"),
    ("r32f", "R32F", "r32f", "float"),
    ("rg16f", "RG16F", "rg16f", "float"),
    ("r11g11b10", "R11F_G11F_B10F", "r11f_g11f_b10f", "float"),
    ("rgb10a2", "RGB10_A2", "rgb10_a2", "float"),
    ("rgba16-unorm", "RGBA16", "rgba16", "float"),
    ("rg8-snorm-none", "RG8_SNORM", None, None),  # llvmpipe's snorm image stores are wrong
    ("rgba16-snorm-none", "RGBA16_SNORM", None, None),
    ("r32ui", "R32UI", "r32ui", "uint"),
    ("rgba8i", "RGBA8I", "rgba8i", "int"),
    ("rgb8-none", "RGB8", None, None),
    ("rgb16f-none", "RGB16F", None, None),
    ("rgb5a1-none", "RGB5_A1", None, None),
    ("rgb9e5-none", "RGB9_E5", None, None),
    ("depth-none", "DEPTH_COMPONENT24", None, None),
]


@pytest.mark.parametrize("name, qualifier, kind", [c[1:] for c in IMAGE_FORMATS], ids=[c[0] for c in IMAGE_FORMATS])
def test_image_format_table(name, qualifier, kind):
    from enigma_runtime.mipmaps import image_format

    fmt = image_format(name)
    if qualifier is None:
        assert fmt is None
    else:
        assert (fmt.qualifier, fmt.kind) == (qualifier, kind)


def test_unknown_filter_is_refused_by_the_source_builder():
    from enigma_runtime.mipmaps import ImageFormat, mipmap_source

    with pytest.raises(ValueError):
        mipmap_source("gaussian", ImageFormat("rgba8", "float"))
    with pytest.raises(ValueError):
        mipmap_source("box", ImageFormat("r32ui", "uint"))


# -- GL ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def generator(gl):
    from enigma_runtime.mipmaps import MipmapGenerator

    gen = MipmapGenerator(gl)
    yield gen
    gen.release()


STORE_FORMATS = [c for c in IMAGE_FORMATS if c[2] is not None]


@pytest.mark.gl
@pytest.mark.parametrize("name, qualifier, kind", [c[1:] for c in STORE_FORMATS], ids=[c[0] for c in STORE_FORMATS])
def test_image_stores_reach_every_image_format(gl, name, qualifier, kind):
    """The GL enum each format binds with is one the driver accepts for that texture."""
    from enigma_runtime.capture import read_texture
    from enigma_runtime.formats import layout_for
    from enigma_runtime.mipmaps import image_format

    layout = layout_for(name)
    fmt = image_format(layout)
    prefix = {"float": "", "int": "i", "uint": "u"}[kind]
    value = "vec4(0.25, 0.5, 0.75, 1.0)" if kind == "float" else f"{prefix}vec4(1, 2, 3, 4)"
    program = gl.compute_shader(
        "#version 430 core\nlayout(local_size_x = 4, local_size_y = 2) in;\n"
        f"layout({fmt.qualifier}) uniform writeonly {fmt.image_type} target;\n"
        f"void main() {{ imageStore(target, ivec2(gl_GlobalInvocationID.xy), {value}); }}\n")
    tex = gl.texture((4, 2), layout.components, dtype=layout.dtype, internal_format=layout.internal_format)
    tex.bind_to_image(0, read=False, write=True, format=fmt.gl_enum)
    program["target"].value = 0
    program.run(1, 1, 1)
    gl.memory_barrier()
    assert gl.error == "GL_NO_ERROR"
    got = read_texture(tex)[0, 0]
    want = [0.25, 0.5, 0.75, 1.0] if kind == "float" else [1, 2, 3, 4]
    assert np.allclose(got, want[: len(got)], atol=1.5 / 255), got
    tex.release()
    program.release()


def _upload(gl, data: np.ndarray, fmt: str):
    """A texture of ``fmt`` holding ``data`` (``(H, W, 4)`` floats, row 0 = GL row 0)."""
    from enigma_runtime.formats import layout_for

    layout = layout_for(fmt)
    h, w = data.shape[:2]
    tex = gl.texture((w, h), 4, dtype=layout.dtype)
    if fmt == "RGBA8":
        tex.write(np.round(np.clip(data, 0, 1) * 255.0).astype(np.uint8).tobytes())
    else:
        tex.write(data.astype(np.float16).tobytes())
    return tex, layout


def _levels(tex, fmt: str) -> list[np.ndarray]:
    from enigma_runtime.capture import read_level
    from enigma_runtime.mipmaps import mip_sizes

    out = []
    for level, (w, h) in enumerate(mip_sizes(tex.size)):
        raw = read_level(tex.ctx, tex, level)
        if fmt == "RGBA8":
            out.append(np.frombuffer(raw, np.uint8).reshape(h, w, 4).astype(np.float64) / 255.0)
        else:
            out.append(np.frombuffer(raw, np.float16).reshape(h, w, 4).astype(np.float64))
    return out


def _check_chain(levels: list[np.ndarray], filter: str, fmt: str) -> None:
    for i in range(len(levels) - 1):
        want = reference_level(levels[i], filter)
        got = levels[i + 1]
        assert got.shape == want.shape
        assert np.isfinite(got).all(), f"level {i + 1} holds non-finite values"
        ok = _within(got, want, fmt)
        if not ok.all():
            y, x, c = np.argwhere(~ok)[0]
            raise AssertionError(f"{filter}/{fmt} level {i + 1} texel ({x}, {y}) channel {c}: "
                                 f"got {got[y, x, c]!r}, want {want[y, x, c]!r}")


FILTERS = ["box", "alpha", "srgb", "alpha_srgb"]
SIZES = [("37x20", (37, 20)), ("64x36", (64, 36)), ("1x9", (1, 9))]


@pytest.mark.gl
@pytest.mark.parametrize("fmt", ["RGBA8", "RGBA16F"])
@pytest.mark.parametrize("size", [s[1] for s in SIZES], ids=[s[0] for s in SIZES])
@pytest.mark.parametrize("filter", FILTERS)
def test_every_level_matches_the_reference(gl, generator, filter, size, fmt):
    rng = np.random.default_rng(sum(size) * 7 + FILTERS.index(filter))
    data = rng.random((size[1], size[0], 4))
    data[:, ::5, 3] = 0.0  # fully transparent columns exercise the alpha weighting
    tex, layout = _upload(gl, data, fmt)
    assert generator.generate(tex, layout, filter) is True
    levels = _levels(tex, fmt)
    assert len(levels) == int(np.floor(np.log2(max(size)))) + 1
    _check_chain(levels, filter, fmt)
    tex.release()


def _blocks(values: list[list[float]], reps: tuple[int, int]) -> np.ndarray:
    """A 2x2 block of RGBA texels repeated ``reps`` times (rows, columns)."""
    block = np.asarray(values, np.float64).reshape(2, 2, 4)
    return np.tile(block, (reps[0], reps[1], 1))


RED, GREEN, BLUE, GREY = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.5, 0.5, 0.5)

# (id, format, data, filter, expected level-1 texel or None for "reference only")
EXTREMES = [
    ("all-transparent-plain-mean", "RGBA8",
     _blocks([[*RED, 0.0], [*GREEN, 0.0], [*BLUE, 0.0], [*GREY, 0.0]], (5, 9)), "alpha",
     [(1.0 + 0.5) / 4, (1.0 + 0.5) / 4, (1.0 + 0.5) / 4, 0.0]),
    ("all-transparent-srgb", "RGBA8",
     _blocks([[*RED, 0.0], [*GREEN, 0.0], [*BLUE, 0.0], [*GREY, 0.0]], (5, 9)), "alpha_srgb", None),
    ("one-faint-texel-wins", "RGBA16F",
     _blocks([[*RED, 1e-6], [*GREEN, 0.0], [*BLUE, 0.0], [*GREY, 0.0]], (5, 9)), "alpha",
     [1.0, 0.0, 0.0, 0.25e-6]),
    ("faint-alpha-weights", "RGBA16F",
     _blocks([[*RED, 1e-6], [*GREEN, 3e-6], [*BLUE, 0.0], [*GREY, 0.0]], (5, 9)), "alpha_srgb", None),
    ("exact-zero-one-box", "RGBA8",
     _blocks([[0, 0, 0, 0], [1, 1, 1, 1], [1, 1, 1, 1], [0, 0, 0, 0]], (6, 10)), "box", [0.5, 0.5, 0.5, 0.5]),
    ("exact-zero-one-srgb", "RGBA8",
     _blocks([[0, 0, 0, 0], [1, 1, 1, 1], [1, 1, 1, 1], [0, 0, 0, 0]], (6, 10)), "srgb",
     [188 / 255, 188 / 255, 188 / 255, 0.5]),
    ("solid-one-stays-one", "RGBA8", np.ones((20, 37, 4)), "alpha_srgb", [1.0, 1.0, 1.0, 1.0]),
    ("solid-zero-stays-zero", "RGBA8", np.zeros((20, 37, 4)), "alpha_srgb", [0.0, 0.0, 0.0, 0.0]),
    ("hdr-max-box", "RGBA16F", np.full((20, 37, 4), 65504.0), "box", [65504.0] * 4),
    ("hdr-max-alpha", "RGBA16F", np.full((20, 37, 4), 65504.0), "alpha", [65504.0] * 4),
    ("hdr-max-srgb", "RGBA16F", np.full((20, 37, 4), 65504.0), "srgb", [65504.0] * 4),
    ("hdr-max-alpha-srgb", "RGBA16F", np.full((20, 37, 4), 65504.0), "alpha_srgb", [65504.0] * 4),
    ("hdr-mixed-negative", "RGBA16F",
     _blocks([[65504.0, -2.0, 0.0, 1.0], [0.0, 65504.0, -1.0, 0.5], [1e-6, 0.0, 65504.0, 0.0],
              [-65504.0, 1.0, 0.5, 1.0]], (5, 9)), "alpha_srgb", None),
]


@pytest.mark.gl
@pytest.mark.parametrize("fmt, data, filter, expected", [c[1:] for c in EXTREMES], ids=[c[0] for c in EXTREMES])
def test_extreme_inputs(gl, generator, fmt, data, filter, expected):
    tex, layout = _upload(gl, data, fmt)
    generator.generate(tex, layout, filter)
    levels = _levels(tex, fmt)
    for level in levels:
        assert np.isfinite(level).all()
    _check_chain(levels, filter, fmt)
    if expected is not None:
        got = levels[1][0, 0]
        want = np.asarray(expected, np.float64)
        tol = 1.0 / 255 if fmt == "RGBA8" else 1e-3 * np.maximum(1.0, np.abs(want))
        assert np.all(np.abs(got - want) <= tol + 1e-12), (got, want)
    tex.release()


@pytest.mark.gl
def test_regeneration_follows_new_contents_and_resets_filters(gl, generator):
    import moderngl

    data = np.zeros((20, 37, 4))
    tex, layout = _upload(gl, data, "RGBA16F")
    generator.generate(tex, layout, "box")
    assert tex.filter == (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    tex.write(np.full((20, 37, 4), 0.75, np.float16).tobytes())
    generator.generate(tex, layout, "box")
    top = _levels(tex, "RGBA16F")[-1]
    assert np.allclose(top, 0.75)
    generator.reset_filters()
    assert tex.filter == (moderngl.LINEAR, moderngl.LINEAR)
    tex.release()


@pytest.mark.gl
def test_rgb_formats_fall_back_to_the_driver(gl, generator):
    from enigma_runtime.formats import layout_for

    layout = layout_for("RGB8")
    tex = gl.texture((8, 4), 3, np.full((4, 8, 3), 200, np.uint8).tobytes())
    assert generator.generate(tex, layout, "srgb") is False
    assert ("RGB8", "srgb") in generator.fallbacks
    assert np.frombuffer(tex.read(level=3), np.uint8).tolist() == [200, 200, 200]
    tex.release()


# -- through the pipeline ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def mip_pack(tmp_path_factory):
    out = tmp_path_factory.mktemp("mip_build") / "mip_filters"
    result = build_pack(PACKS / "mip_filters", out)
    assert result.ok, [d.concise() for d in result.errors]
    return load(out), out


@pytest.mark.gl
def test_pipeline_generates_each_targets_filter(gl, mip_pack):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    manifest, root = mip_pack
    filters = {n: manifest["targets"][n]["mipmap_filter"] for n in ("colortex1", "colortex2", "colortex3", "colortex4")}
    assert filters == {"colortex1": "box", "colortex2": "alpha", "colortex3": "srgb", "colortex4": "alpha_srgb"}
    composite1 = next(p for p in manifest["passes"] if p["id"] == "composite1")
    size = (37, 21)
    pipe = Pipeline.from_manifest(manifest, root, gl, size)
    image = pipe.render(load_scene(None), meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
    tops = []
    for name, filter in filters.items():
        fmt = manifest["targets"][name]["format"]
        tex = pipe.targets.texture(name, composite1["reads"].get(name, "main"))
        levels = _levels(tex, fmt)
        assert levels[0].shape[:2] == (size[1], size[0])
        # The pattern has transparent columns and exact 0/1 rows: the filters really differ.
        assert (levels[0][..., 3] == 0).any() and (levels[0] == 1).any()
        _check_chain(levels, filter, fmt)
        # The filters disagree on this pattern, so a target generated with another filter fails.
        for other in FILTERS:
            if other != filter:
                assert not _within(levels[1], reference_level(levels[0], other), fmt).all(), (name, other)
        tops.append(levels[-1][0, 0])
    # composite1 drew each target's top level into a fifth of the screen (RGBA8 output).
    for band, top in enumerate(tops):
        x = int((band + 0.5) * size[0] / 5)
        assert np.abs(image[size[1] // 2, x, :3] / 255.0 - np.clip(top[:3], 0, 1)).max() <= 1.5 / 255
    # colortex5 is RGB8, which images cannot store: the driver's box filter instead.
    assert any(fmt == "RGB8" for fmt, _f in pipe.mipmaps.fallbacks)
    pipe.release()
