"""A quick preview context (llvmpipe without LLVM's optimisation passes) renders the same pixels,
leaves no trace in the environment, and never overrides a user's ``GALLIVM_PERF``."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

from enigma_runtime.context import ContextError, create_context

try:
    create_context().release()
    HAVE_GL = True
except ContextError:
    HAVE_GL = False

pytestmark = pytest.mark.skipif(not HAVE_GL, reason="no EGL driver")

_PROBE = r"""
import os, sys
from enigma_runtime.context import create_context
ctx = create_context(quick=True)
print(repr(os.environ.get("GALLIVM_PERF")))
"""


@pytest.mark.parametrize("user", [None, "nopt,no_filter_hacks"])
def test_quick_context_leaves_the_environment_as_it_was(user):
    env = dict(os.environ)
    env.pop("GALLIVM_PERF", None)
    if user is not None:
        env["GALLIVM_PERF"] = user
    r = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == repr(user)


def test_a_quick_preview_renders_the_pixels_of_an_optimised_one(tmp_path):
    images = []
    for name, perf in (("quick", None), ("optimised", "")):
        env = dict(os.environ)
        env.pop("GALLIVM_PERF", None)
        if perf is not None:
            env["GALLIVM_PERF"] = perf  # set (even empty): the render keeps LLVM's passes
        out = tmp_path / f"{name}.png"
        r = subprocess.run([sys.executable, "-m", "enigma_pack", "render", "-o", str(out), "--size", "160x90"],
                           capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        images.append(np.asarray(Image.open(out).convert("RGBA"), dtype=np.int16))
    quick, optimised = images
    assert quick.shape == optimised.shape == (90, 160, 4)
    assert np.abs(quick - optimised).max() == 0
    assert quick[..., :3].std() > 1.0  # a real picture, not a constant


_PROBE_460 = r"""
import os
from enigma_runtime.context import create_context
ctx = create_context()
ctx.compute_shader("#version 460 core\nlayout(local_size_x = 1) in;\nvoid main() {}\n").release()
print(repr(os.environ.get("MESA_GLSL_VERSION_OVERRIDE")), repr(os.environ.get("MESA_GL_VERSION_OVERRIDE")))
"""


def test_a_runtime_context_compiles_glsl_460_as_lint_does_and_leaves_the_environment():
    # llvmpipe offers OpenGL 4.5; packs declare `#version 460`, which lint's driver accepts.
    env = dict(os.environ)
    env.pop("MESA_GLSL_VERSION_OVERRIDE", None)
    env.pop("MESA_GL_VERSION_OVERRIDE", None)
    r = subprocess.run([sys.executable, "-c", _PROBE_460], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip().splitlines()[-1] == "None None"
