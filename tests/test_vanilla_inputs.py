"""What vanilla feeds a pack: the sky dome's vertex colours (sky, fog, the sunrise glow, stars), the sun
and moon colour, the fog uniforms over time and weather, and ``render --inputs`` (what the preview
does not model). The fixture packs are in ``tests/packs_vanilla/`` (Iris layout, ``#version 120``)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from enigma_runtime import sky
from enigma_runtime.scene import Scene, load_scene
from enigma_runtime.uniforms import FIXED_UNIFORMS, FrameState, celestial, frame_uniforms, sky_colors

from enigma_pack.cli import main

PACKS = Path(__file__).resolve().parent / "packs_vanilla"
SIZE = (64, 36)


def at(name: str, ticks: int | None = None, rain: float | None = None, yaw: float | None = None) -> Scene:
    scene = load_scene(name)
    if ticks is not None:
        scene = dataclasses.replace(scene, time_ticks=ticks)
    if rain is not None:
        scene = dataclasses.replace(scene, rain=rain)
    if yaw is not None:
        scene = dataclasses.replace(scene, camera=dataclasses.replace(scene.camera, yaw=yaw))
    return scene


def reference_dome(directions: np.ndarray, ticks: int, rain: float, far: float) -> np.ndarray:
    """The dome colour without the sunrise glow, from ``uniforms.sky_colors`` (the one definition)."""
    skyc, fog = (np.array(c) for c in sky_colors(ticks % 24000, rain))
    up = directions[:, 1] / np.linalg.norm(directions, axis=1)
    x = np.clip(sky.SKY_DISC_HEIGHT / (far * np.maximum(up, 1e-12)), 0.0, 1.0)
    fade = np.where(up > 0.0, x * x * (3.0 - 2.0 * x), 1.0)
    return skyc + (fog - skyc) * fade[:, None]


# ------------------------------------------------------------------------------------------------
# The dome's vertex colours against the Python reference
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("ticks", "rain"), [(6000, 0.0), (18000, 0.0), (6000, 0.7), (30000, 0.0)],
                         ids=["noon", "midnight", "rainy-noon", "noon-next-day"])
def test_dome_colours_are_the_sky_fading_into_the_fog_without_a_glow(ticks, rain):
    scene = at("default", ticks, rain)
    assert sky.sunrise_glow(celestial(ticks % 24000).sky_angle) is None
    v = sky_mesh_dome(scene)
    expected = reference_dome(v["vaPosition"].astype(np.float64), ticks, rain, scene.camera.far)
    np.testing.assert_allclose(v["vaColor"][:, :3], expected, atol=2e-6)
    assert np.all(v["vaColor"][:, 3] == 1.0)
    # Overhead the sky colour (fogged a little), at and below the horizon the fog colour.
    skyc, fog = sky_colors(ticks % 24000, rain)
    top = v["vaPosition"][:, 1] > 0.999 * np.abs(v["vaPosition"]).max()
    below = v["vaPosition"][:, 1] <= 0.0
    assert top.any() and below.any()
    x = sky.SKY_DISC_HEIGHT / scene.camera.far
    zenith = np.array(skyc) + (np.array(fog) - skyc) * x * x * (3 - 2 * x)
    np.testing.assert_allclose(v["vaColor"][top, :3], np.broadcast_to(zenith, (top.sum(), 3)), atol=2e-6)
    np.testing.assert_allclose(v["vaColor"][below, :3], np.broadcast_to(fog, (below.sum(), 3)), atol=2e-6)


def sky_mesh_dome(scene: Scene) -> np.ndarray:
    """The dome's vertices of the scene's sky mesh (the stars, when there are any, follow them)."""
    v = sky.sky_mesh(scene).vertices
    noon = len(sky.sky_mesh(at("default", 6000)).vertices)
    return v[:noon]


@pytest.mark.parametrize("ticks", [12300, 23500], ids=["sunset", "sunrise"])
def test_the_sunrise_glow_is_orange_on_the_suns_side_only(ticks):
    scene = at("default", ticks)
    glow = sky.sunrise_glow(celestial(ticks).sky_angle)
    assert glow is not None and glow[3] > 0.3
    east = np.array([[np.cos(np.radians(5.0)), np.sin(np.radians(5.0)), 0.0]])
    west = east * [[-1.0, 1.0, 1.0]]
    sun_side, other = (west, east) if ticks == 12300 else (east, west)
    colour = sky.sky_dome_colors(np.concatenate([sun_side, other]), ticks, 0.0, scene.camera.far)
    reference = reference_dome(np.concatenate([sun_side, other]), ticks, 0.0, scene.camera.far)
    np.testing.assert_allclose(colour[1, :3], reference[1], atol=1e-9)  # the far side: no glow
    assert colour[0, 0] > colour[0, 2] + 0.2
    assert colour[0, 0] - colour[0, 2] > reference[0, 0] - reference[0, 2] + 0.15
    # The glow composites over the dome towards its colour, never past it.
    assert np.all(np.minimum(reference[0], glow[:3]) - 1e-9 <= colour[0, :3])
    assert np.all(colour[0, :3] <= np.maximum(reference[0], glow[:3]) + 1e-9)


def test_the_glow_is_strongest_with_the_sun_on_the_horizon():
    assert sky.sunrise_glow(0.25)[3] == pytest.approx(1.0)
    assert sky.sunrise_glow(0.27)[3] < 1.0 and sky.sunrise_glow(0.23)[3] < 1.0
    assert sky.sunrise_glow(0.0) is None and sky.sunrise_glow(0.5) is None


def test_stars_come_out_at_night_added_onto_the_sky():
    day = sky.sky_mesh(at("default", 6000)).vertices
    night_scene = at("default", 18000)
    night = sky.sky_mesh(night_scene).vertices
    stars = night[len(day):]
    assert len(stars) // 4 >= 300
    assert sky.star_brightness(celestial(18000).sky_angle) == pytest.approx(0.5)
    behind = reference_dome(stars["vaPosition"].astype(np.float64), 18000, 0.0, night_scene.camera.far)
    np.testing.assert_allclose(stars["vaColor"][:, :3], np.minimum(behind + 0.5, 1.0), atol=2e-6)
    # Small quads on the dome's sphere, the same every time.
    r = np.linalg.norm(night["vaPosition"], axis=1)
    assert r.min() == pytest.approx(r.max(), rel=1e-5)
    quads = stars["vaPosition"].reshape(-1, 4, 3)
    assert np.linalg.norm(quads[:, 2] - quads[:, 0], axis=1).max() < 0.01 * r.max()
    np.testing.assert_array_equal(sky.sky_mesh(night_scene).vertices, night)
    # Rain hides them.
    assert len(sky.sky_mesh(at("default", 18000, rain=1.0)).vertices) == len(day)


def test_sun_and_moon_are_white_and_fade_out_in_rain():
    dry = sky.celestial_mesh(6000, 0.0, 256.0).vertices["vaColor"]
    wet = sky.celestial_mesh(6000, 0.0, 256.0, rain=0.75).vertices["vaColor"]
    np.testing.assert_allclose(dry, 1.0)
    np.testing.assert_allclose(wet[:, :3], 1.0)
    np.testing.assert_allclose(wet[:, 3], 0.25)


# ------------------------------------------------------------------------------------------------
# Fog and sky uniforms over time and weather
# ------------------------------------------------------------------------------------------------


@pytest.mark.parametrize(("ticks", "rain"), [(0, 0.0), (6000, 0.0), (12300, 0.0), (18000, 0.0), (6000, 1.0)])
def test_fog_and_sky_uniforms_follow_time_and_weather(ticks, rain):
    values = frame_uniforms(at("default", ticks, rain), {}, SIZE, FrameState()).values
    skyc, fog = sky_colors(ticks, rain)
    assert values["skyColor"] == pytest.approx(skyc) and values["fogColor"] == pytest.approx(fog)
    assert values["fogMode"] == 9729 and values["fogEnd"] == pytest.approx(256.0)
    dry = frame_uniforms(at("default", ticks, 0.0), {}, SIZE, FrameState()).values
    assert values["fogStart"] <= dry["fogStart"]


def test_fog_changes_between_day_and_night_and_closes_in_with_rain():
    noon = frame_uniforms(at("default", 6000), {}, SIZE, FrameState()).values
    night = frame_uniforms(at("default", 18000), {}, SIZE, FrameState()).values
    rain = frame_uniforms(at("default", 6000, 1.0), {}, SIZE, FrameState()).values
    assert max(night["fogColor"]) < 0.2 < min(noon["fogColor"])
    assert rain["fogStart"] < noon["fogStart"]
    assert max(rain["skyColor"]) - min(rain["skyColor"]) < max(noon["skyColor"]) - min(noon["skyColor"])


def test_powder_snow_fog_closes_in():
    values = frame_uniforms(at("default"), {}, SIZE, FrameState(), eye={"isEyeInWater": 3}).values
    assert values["fogEnd"] == pytest.approx(2.0) and values["fogStart"] == 0.0
    assert values["isEyeInWater"] == 3


def test_fixed_placeholders_are_still_written_unchanged():
    values = frame_uniforms(at("default"), {}, SIZE, FrameState()).values
    for name, value in FIXED_UNIFORMS.items():
        assert values[name] == value
    assert "skyColor" not in FIXED_UNIFORMS and "rainStrength" not in FIXED_UNIFORMS


# ------------------------------------------------------------------------------------------------
# Rendered: a pack that outputs gl_Color in gbuffers_skybasic
# ------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def skycolor(gl, tmp_path_factory):
    from enigma_runtime.pipeline import Pipeline

    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load

    out = tmp_path_factory.mktemp("skycolor")
    built = build_pack(PACKS / "skycolor", out)
    assert built.ok, [d.concise() for d in built.errors]
    pipe = Pipeline.from_manifest(load(out), out, gl, SIZE)
    yield pipe
    pipe.release()


def rgb(image: np.ndarray, rows: slice, cols: slice) -> np.ndarray:
    """Median colour of a block of pixels, 0..1 (a median, so a star does not sway it)."""
    return np.median(image[rows, cols, :3].reshape(-1, 3), axis=0) / 255.0


def test_a_gl_color_sky_is_blue_at_noon(skycolor):
    image = skycolor.render(at("default", 6000))
    r, g, b = rgb(image, slice(0, 4), slice(24, 40))
    assert b > r + 0.3 and b > g
    assert r < 0.7  # not white


def test_a_gl_color_sky_glows_orange_towards_the_sunset(skycolor):
    west = skycolor.render(at("sunset"))          # looking west, into the sunset
    east = skycolor.render(at("sunset", yaw=-90.0))  # the same moment, looking east
    band = (slice(12, 16), slice(24, 40))  # just above the horizon (pitch 4 puts it at row ~16)
    r, _, b = rgb(west, *band)
    assert r > b + 0.15
    er, _, eb = rgb(east, *band)
    assert r - b > (er - eb) + 0.15
    # Higher up on the sunset side, the glow gives way to the blue sky.
    hr, _, hb = rgb(west, slice(0, 3), slice(24, 40))
    assert hb > hr


# ------------------------------------------------------------------------------------------------
# render --inputs
# ------------------------------------------------------------------------------------------------


def test_render_inputs_lists_what_the_preview_does_not_model(gl, runner, tmp_path):
    r = runner.invoke(main, ["render", str(PACKS / "inputs"), "--size", "64x36", "--inputs",
                             "-o", str(tmp_path / "out.png")])
    assert r.exit_code == 0, r.output
    lines = r.output.splitlines()
    assert "inputs the preview does not model:" in lines
    start = lines.index("final")
    section = []
    for line in lines[start + 1:]:
        if not line.startswith("  "):
            break
        section.append(line.split())
    rows = {cols[2]: cols for cols in section}
    assert rows["dhDepthTex0"][:2] == ["sampler", "sampler2D"] and "dummy" in rows["dhDepthTex0"]
    assert rows["thunderStrength"][:2] == ["uniform", "float"] and "placeholder:" in rows["thunderStrength"]
    assert rows["heldItemId"][-1] == "-1"
    assert "never" in rows["inputsTestUnset"]
    assert rows["at_velocity"][0] == "attribute"
    for modelled in ("colortex0", "rainStrength", "viewWidth", "modelViewMatrix", "projectionMatrix"):
        assert modelled not in rows


def test_render_inputs_prints_nothing_for_a_fully_modelled_pack(gl, runner, tmp_path):
    r = runner.invoke(main, ["render", str(PACKS / "skycolor"), "--size", "32x18", "--inputs",
                             "-o", str(tmp_path / "out.png")])
    assert r.exit_code == 0, r.output
    assert "does not model" not in r.output
    assert len(r.output.splitlines()) == 1 and r.output.startswith("rendered")


def test_render_result_carries_inputs_only_when_asked(gl):
    from enigma_pack.app.render import DebugOptions, render_pack

    plain = render_pack(PACKS / "inputs", "default", size=(16, 9))
    asked = render_pack(PACKS / "inputs", "default", size=(16, 9), debug=DebugOptions(inputs=True))
    assert plain.ok and asked.ok and plain.inputs is None
    final = next(p for p in asked.inputs if p.program == "final")
    assert final.passes == ("final",)
    assert {u.name for u in final.inputs} == {"dhDepthTex0", "thunderStrength", "heldItemId", "inputsTestUnset",
                                              "at_velocity"}
    np.testing.assert_array_equal(plain.image, asked.image)


@pytest.mark.gl
@pytest.mark.parametrize("name", ["skycolor", "inputs"])
def test_lint_and_render_agree_on_the_vanilla_fixtures(gl, name):
    """What renders lints clean: no driver error on the prepared text the runtime compiled."""
    from enigma_pack.lint.run import LintOptions, lint_pack

    linted = lint_pack(PACKS / name, LintOptions(use_cache=False))
    assert not [d for d in linted.diagnostics if d.severity.value == "error"], \
        [d.concise() for d in linted.diagnostics]
    assert linted.programs > 0
