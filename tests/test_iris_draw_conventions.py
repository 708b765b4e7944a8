"""How Iris draws fullscreen passes and presents the frame, which real packs depend on.

* A fullscreen pass is a unit quad (positions = texture coordinates, ortho projection): packs rescale
  ``gl_Position`` to draw into part of the screen (Bliss renders volumetric light at half resolution
  that way), which must fill the rectangle they mean, not half of it.
* The window has no alpha: ``final`` writing alpha 0 (common) must still give an opaque image.
"""

from __future__ import annotations

import numpy as np
import pytest

from enigma_pack.build import build_pack
from enigma_pack.core.manifest import load

pytestmark = pytest.mark.gl

HALF_VS = ("#version 120\nvarying vec2 uv;\nvoid main() {\n    gl_Position = ftransform();\n"
           "    gl_Position.xy = (gl_Position.xy * 0.5 + 0.5) * 0.5 * 2.0 - 1.0;\n"
           "    uv = gl_MultiTexCoord0.xy;\n}\n")
CONST_FS = ("#version 120\nvarying vec2 uv;\nvoid main() {\n/* DRAWBUFFERS:0 */\n"
            "    gl_FragData[0] = vec4(1.0, 0.5, 0.0, 1.0);\n}\n")
FINAL_VS = "#version 120\nvarying vec2 uv;\nvoid main() { gl_Position = ftransform(); uv = gl_MultiTexCoord0.xy; }\n"
FINAL_FS = ("#version 120\nuniform sampler2D colortex0;\nvarying vec2 uv;\n"
            "void main() { gl_FragColor = vec4(texture2D(colortex0, uv).rgb, 0.0); }\n")


def _render(make_pack, tmp_path, gl, files: dict, size=(32, 18)):
    from enigma_runtime.pipeline import Pipeline
    from enigma_runtime.scene import load_scene

    pack = make_pack(files)
    out = tmp_path / "built"
    built = build_pack(pack, out)
    assert built.ok, [d.concise() for d in built.errors]
    pipe = Pipeline.from_manifest(load(out), out, gl, size)
    try:
        return pipe.render(load_scene(None), meshes={}, atlas=np.full((4, 4, 4), 255, np.uint8))
    finally:
        pipe.release()


def test_a_rescaled_fullscreen_pass_fills_the_whole_rectangle(make_pack, tmp_path, gl):
    image = _render(make_pack, tmp_path, gl, {
        "shaders/composite.vsh": HALF_VS, "shaders/composite.fsh": CONST_FS,
        "shaders/final.vsh": FINAL_VS, "shaders/final.fsh": FINAL_FS,
    })
    lit = (image[..., 0] > 200) & (np.abs(image[..., 1].astype(int) - 128) <= 1)
    h, w = lit.shape
    # The lower-left quarter (image rows run top to bottom), every pixel of it and nothing else.
    expected = np.zeros_like(lit)
    expected[h // 2:, : w // 2] = True
    assert np.array_equal(lit, expected), f"{lit.sum()} lit pixels, the quarter has {expected.sum()}"


def test_the_frame_is_opaque_whatever_alpha_final_writes(make_pack, gl):
    """The runtime returns what `final` wrote (alpha 0 here); the render service presents it opaque."""
    from enigma_pack.app.render import render_pack

    pack = make_pack({
        "shaders/composite.vsh": FINAL_VS, "shaders/composite.fsh": CONST_FS,
        "shaders/final.vsh": FINAL_VS, "shaders/final.fsh": FINAL_FS,
    })
    result = render_pack(pack, None, size=(32, 18))
    assert result.ok, [d.concise() for d in result.diagnostics]
    image = result.image
    assert np.all(image[..., 3] == 255)
    assert np.all(image[..., 0] == 255) and np.all(np.abs(image[..., 1].astype(int) - 128) <= 1)
