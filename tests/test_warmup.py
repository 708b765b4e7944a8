"""Packs that carry state across frames (auto-exposure, accumulation) show their steady state: the render
service warms them up until the image settles, and spends nothing on packs without such state."""

from __future__ import annotations

import numpy as np
import pytest

from enigma_runtime.binding import history_targets

pytestmark = pytest.mark.gl

VS = "#version 120\nvarying vec2 uv;\nvoid main() { gl_Position = ftransform(); uv = gl_MultiTexCoord0.xy; }\n"
# Each frame moves colortex5 half-way to 1.0: after n frames it holds 1 - 0.5^n.
ACCUMULATE = ("#version 120\nuniform sampler2D colortex5;\nvarying vec2 uv;\nconst bool colortex5Clear = false;\n"
              "void main() {\n"
              "    float previous = texture2D(colortex5, uv).r;\n/* DRAWBUFFERS:05 */\n"
              "    float now = mix(previous, 1.0, 0.5);\n"
              "    gl_FragData[0] = vec4(now, now, now, 1.0);\n    gl_FragData[1] = vec4(now, 0.0, 0.0, 1.0);\n}\n")
STATIC = ("#version 120\nvarying vec2 uv;\nvoid main() {\n/* DRAWBUFFERS:0 */\n"
          "    gl_FragData[0] = vec4(0.5, 0.5, 0.5, 1.0);\n}\n")


def test_history_targets_are_read_before_written_and_never_cleared():
    passes = [{"samples": ["colortex5", "colortex2"], "attachments": [{"target": "colortex5"}]},
              {"samples": ["colortex6"], "attachments": []}]
    targets = {"colortex5": {"clear": False}, "colortex2": {"clear": True}, "colortex6": {"clear": False}}
    assert history_targets(passes, targets) == ["colortex5", "colortex6"]
    # Written earlier in the same frame: no history.
    passes.insert(0, {"samples": [], "attachments": [{"target": "colortex6"}]})
    assert history_targets(passes, targets) == ["colortex5"]


def _pack(make_pack, fs: str):
    return make_pack({"shaders/composite.vsh": VS, "shaders/composite.fsh": fs})


def test_an_accumulating_pack_is_warmed_up_until_it_settles(make_pack, gl):
    from enigma_pack.app.render import DebugOptions, render_pack

    pack = _pack(make_pack, ACCUMULATE)
    first = render_pack(pack, None, size=(16, 9), debug=DebugOptions(warmup=0))
    assert first.ok and first.warmup_frames == 0
    assert np.all(np.abs(first.image[..., 0].astype(int) - 128) <= 1)  # 1 - 0.5 after one frame
    settled = render_pack(pack, None, size=(16, 9))
    assert settled.ok and 2 <= settled.warmup_frames < 48
    # Settled: another frame would move the mean by at most WARMUP_SETTLED (0.25 of 255).
    n = settled.warmup_frames + 1
    assert abs(int(settled.image[0, 0, 0]) - round(255 * (1 - 0.5 ** n))) <= 1
    assert settled.image[0, 0, 0] >= 254


def test_a_pack_without_history_costs_no_extra_frame(make_pack, gl):
    from enigma_pack.app.render import render_pack

    result = render_pack(_pack(make_pack, STATIC), None, size=(16, 9))
    assert result.ok and result.warmup_frames == 0
    assert np.all(np.abs(result.image[..., 0].astype(int) - 128) <= 1)


def test_the_default_pack_has_no_history(gl):
    """EnigmaDefault renders its steady state on the first frame, so its preview costs one frame."""
    from enigma_pack.app.render import render_pack

    result = render_pack(__import__("enigma_pack.app.options", fromlist=["default_pack"]).default_pack(),
                         None, size=(32, 18))
    assert result.ok and result.warmup_frames == 0


# Auto-exposure as packs write it: each frame moves colortex5 toward 1.0 by exp(-1.25 · frameTime),
# i.e. by time, not by frame (about 2 % a frame at 60 frames a second).
EXPOSURE = ("#version 120\nuniform sampler2D colortex5;\nuniform float frameTime;\nvarying vec2 uv;\n"
            "const bool colortex5Clear = false;\n"
            "void main() {\n"
            "    float previous = texture2D(colortex5, uv).r;\n/* DRAWBUFFERS:05 */\n"
            "    float now = mix(1.0, previous, exp(-1.25 * frameTime));\n"
            "    gl_FragData[0] = vec4(now, now, now, 1.0);\n    gl_FragData[1] = vec4(now, 0.0, 0.0, 1.0);\n}\n")
# frameTime and frameTimeCounter as the frame saw them, in two targets of 32-bit floats.
CLOCK = ("#version 120\nuniform float frameTime;\nuniform float frameTimeCounter;\nvarying vec2 uv;\n"
         "/*\nconst int colortex1Format = R32F;\nconst int colortex2Format = R32F;\n*/\n"
         "void main() {\n/* DRAWBUFFERS:012 */\n"
         "    gl_FragData[0] = vec4(0.5);\n"
         "    gl_FragData[1] = vec4(frameTime);\n    gl_FragData[2] = vec4(frameTimeCounter);\n}\n")


def test_a_pack_smoothing_over_time_settles_in_long_warm_up_frames(make_pack, gl, tmp_path):
    """Warm-up frames last WARMUP_FRAME_TIME of game time: an exposure that adapts by time reaches
    its target, where as many frames of 1/60 s leave it far from it (an exposure like this one
    made a public pack's preview 0.55 FLIP from what a player sees)."""
    from enigma_pack.app.render import WARMUP_MAX, DebugOptions, load_scene, render_pack, warm_up
    from enigma_pack.build import build_pack
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_pack.core.manifest import load
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.uniforms import FRAME_TIME

    pack = _pack(make_pack, EXPOSURE)
    settled = render_pack(pack, None, size=(16, 9))
    assert settled.ok and 2 <= settled.warmup_frames < WARMUP_MAX
    assert settled.image[0, 0, 0] >= 250
    # At least two long frames, each 15 game frames; at most all of them long.
    assert 2 * 0.25 <= settled.warmup_seconds <= settled.warmup_frames * 0.25 + 1e-9
    fixed = render_pack(pack, None, size=(16, 9), debug=DebugOptions(warmup=settled.warmup_frames))
    assert fixed.ok and fixed.image[0, 0, 0] >= 250  # `--warmup N` warms up as the automatic one does
    # The same number of frames at the game's rate: 1 - exp(-1.25 n / 60) after n frames.
    assert build_pack(pack, tmp_path / "out").ok
    pipe = Pipeline.from_manifest(load(tmp_path / "out"), tmp_path / "out", gl, (16, 9))
    scene = load_scene(None, Diagnostics())
    warm_up(pipe, scene, settled.warmup_frames, frame_time=FRAME_TIME, finish=False)
    slow = pipe.render(scene)
    pipe.release()
    n = settled.warmup_frames + 1
    assert abs(int(slow[0, 0, 0]) - 255 * (1 - np.exp(-1.25 * n / 60))) <= 2
    assert slow[0, 0, 0] < 200


@pytest.mark.parametrize("finish", [True, False], ids=["then-game-rate", "long-only"])
def test_warm_up_frames_advance_the_clock_and_the_shown_frame_is_an_ordinary_one(make_pack, gl, tmp_path, finish):
    """frameTime is WARMUP_FRAME_TIME in the long warm-up frames and 1/60 s after them and in the
    frame shown; frameTimeCounter is the scene's plus the game time of every frame before."""
    from enigma_pack.app.render import WARMUP_FRAME_TIME, load_scene, warm_up
    from enigma_pack.core.diagnostics import Diagnostics
    from enigma_runtime.uniforms import FRAME_TIME

    from enigma_pack.build import build_pack
    from enigma_pack.core.manifest import load
    from enigma_runtime.pipeline import Pipeline

    assert build_pack(_pack(make_pack, CLOCK), tmp_path / "out").ok
    pipe = Pipeline.from_manifest(load(tmp_path / "out"), tmp_path / "out", gl, (16, 9))
    sides = {a["target"]: a.get("side", "main") for spec in pipe.passes for a in spec.get("attachments", [])}

    def seen(name: str) -> float:
        return float(pipe.read_target(name, sides[name])[0, 0, 0])

    scene = load_scene(None, Diagnostics())
    frames = warm_up(pipe, scene, 6, finish=finish)
    long = 4 if finish else 6
    assert frames == 6
    assert pipe.state.elapsed == pytest.approx(long * WARMUP_FRAME_TIME + (6 - long) * FRAME_TIME)
    pipe.render(scene)
    assert seen("colortex1") == pytest.approx(FRAME_TIME, rel=1e-6)
    counter = seen("colortex2")
    assert counter == pytest.approx(scene.frame_time + long * WARMUP_FRAME_TIME + (6 - long) * FRAME_TIME, rel=1e-6)
    pipe.render(scene, frame_time=0.5)
    assert seen("colortex1") == pytest.approx(0.5)
    assert seen("colortex2") == pytest.approx(counter + FRAME_TIME, rel=1e-6)
    pipe.release()
