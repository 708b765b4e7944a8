"""Stability at the extremes, function by function: every pure library function of EnigmaDefault
and of the engine pack evaluated on the GPU at the extremes of its inputs (tests/precision.py)
gives no NaN, and those with a float64 reference stay within float32's error of it."""

from __future__ import annotations

from pathlib import Path

import pytest

from precision import REFERENCES, sweep

REPO = Path(__file__).resolve().parent.parent
DEFAULT = REPO / "packs" / "EnigmaDefault"
ENGINE = REPO / "packs" / "engine"
# Worst relative error allowed against float64 (float32 arithmetic and the driver's pow/exp).
RELATIVE = 2e-4


def _frame(manifest_options: dict | None = None) -> dict:
    from enigma_runtime.scene import load_scene
    from enigma_runtime.uniforms import FrameState, frame_uniforms

    return frame_uniforms(load_scene("extreme_far"), {"settings": {}, "shadow": {}}, (1920, 1080), FrameState()).values


def _libs(root: Path, folder: str) -> list[str]:
    return sorted(f"{folder}/{p.name}" for p in (root / "shaders" / folder).glob("*.glsl"))


@pytest.fixture(scope="module")
def default_rows(gl, tmp_path_factory):
    libs = _libs(DEFAULT, "lib")
    includes = ["/include/settings.glsl", "/include/core.glsl"] + [f"/{lib}" for lib in libs]
    return sweep(gl, tmp_path_factory.mktemp("precision"), DEFAULT, libs, includes, _frame())


@pytest.mark.gl
def test_every_enigma_default_function_is_swept(default_rows):
    names = {r.function.name for r in default_rows}
    assert len(default_rows) >= 60, len(default_rows)
    for name in ("specularGGX", "henyeyGreenstein", "lottesCurve", "waterWaveGradient", "patternWorldPosition",
                 "distortShadowClip", "atmosphereColor", "rainbowColor", "bloomEncode"):
        assert name in names


@pytest.mark.gl
def test_no_enigma_default_function_gives_nan_at_its_extremes(default_rows):
    bad = [f"{r.function.signature} ({r.function.file}): {r.nan} NaN of {r.samples}" for r in default_rows if r.nan]
    assert not bad, "\n".join(bad)


@pytest.mark.gl
def test_referenced_functions_match_float64(default_rows):
    checked = [r for r in default_rows if r.worst_relative is not None]
    assert len(checked) >= 10
    bad = [f"{r.function.signature}: {r.worst_relative:.2e} at {r.worst_input}" for r in checked
           if r.worst_relative > RELATIVE]
    assert not bad, "\n".join(bad)
    # Integer arithmetic is exact, at the world border too.
    wrap = next(r for r in checked if r.function.name == "wrapWorld")
    assert wrap.worst_relative == 0.0


@pytest.mark.gl
def test_no_engine_function_gives_nan_at_its_extremes(gl, tmp_path):
    libs = _libs(ENGINE, "include")
    rows = sweep(gl, tmp_path, ENGINE, libs, [f"/{lib}" for lib in libs], _frame())
    assert len(rows) >= 10
    bad = [f"{r.function.signature} ({r.function.file}): {r.nan} NaN of {r.samples}" for r in rows if r.nan]
    assert not bad, "\n".join(bad)
    checked = {r.function.name: r.worst_relative for r in rows if r.worst_relative is not None}
    assert {"enigmaLinearizeDepth", "enigmaDelinearizeDepth", "enigmaSafeNormalize"} <= set(checked)
    assert max(checked.values()) <= RELATIVE, checked


def test_references_name_real_functions():
    from precision import library_functions

    fns = library_functions(sorted((DEFAULT / "shaders" / "lib").glob("*.glsl")), DEFAULT / "shaders")
    fns += library_functions(sorted((ENGINE / "shaders" / "include").glob("*.glsl")), ENGINE / "shaders")
    known = {(f.name, f.params[0][0] if f.params else "") for f in fns}
    assert set(REFERENCES) <= known, set(REFERENCES) - known
