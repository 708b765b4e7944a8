"""The uniform-declaration scan finds exactly what the word-bounded regex finds (it only skips the
boundary test in the regex for speed), on many generated texts."""

from __future__ import annotations

import random
import re

from enigma_pack.resolve import glsl_scan

BOUNDED = re.compile(r"\b" + glsl_scan._UNIFORM_RE.pattern)
PIECES = ["uniform", "xuniform", "_uniform", "uniform_", "9uniform", " ", "\n", "\t", "sampler2D", "image3D",
          "usampler2D", "highp", "layout(binding = 0)", "layout(uniform sampler2D z)", "a", "b2", ",", ";",
          "é", "(", ")", "uniformuniform", "// c", "/* d */"]


def test_uniform_matches_equal_the_bounded_regex():
    rng = random.Random(7)
    for _ in range(3000):
        text = "".join(rng.choice(PIECES) for _ in range(rng.randint(0, 24)))
        assert [m.span() for m in glsl_scan._uniforms(text)] == [m.span() for m in BOUNDED.finditer(text)], text
