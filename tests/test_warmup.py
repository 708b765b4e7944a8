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
