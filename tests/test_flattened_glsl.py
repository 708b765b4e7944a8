"""Flattened programs are valid GLSL for a real driver (Mesa llvmpipe): every program of every shipped
and fixture pack compiles and links, and preprocessing quirks that a driver rejects are smoothed."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from helpers import no_gl

from enigma_pack.build import build_pack

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent

pytestmark = pytest.mark.gl


@pytest.fixture(scope="module")
def gl():
    moderngl = pytest.importorskip("moderngl")
    try:
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:  # pragma: no cover - depends on the machine
        no_gl(f"no EGL context: {exc}")
    yield ctx
    ctx.release()


def _link(ctx, out: Path, program: dict):
    src = {s: (out / v["path"]).read_text() for s, v in program["stages"].items()}
    if "compute" in src:
        return ctx.compute_shader(src["compute"])
    return ctx.program(vertex_shader=src["vertex"], fragment_shader=src["fragment"], geometry_shader=src.get("geometry"))


PACKS = [REPO / "packs" / p.name for p in (REPO / "packs").iterdir() if (p / "shaders").is_dir()]
PACKS += sorted(p for p in (TESTS / "packs").iterdir() if p.is_dir())


@pytest.mark.parametrize("pack", PACKS, ids=lambda p: p.name)
def test_every_program_links(gl, pack, tmp_path):
    out = tmp_path / "out"
    result = build_pack(pack, out)
    assert result.ok
    m = json.loads((out / "manifest.json").read_text())
    for key, program in m["programs"].items():
        try:
            _link(gl, out, program).release()
        except Exception as exc:
            raise AssertionError(f"{pack.name}/{key}: {exc}") from None


def test_macro_redefinition_gets_undef(gl, make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/composite.fsh": (
                "#version 330 core\n#define STRENGTH 1.0\n#define SAME 2\n#ifndef OFF\n#define STRENGTH 0.0\n"
                "#define SAME 2\n#endif\nout vec4 c;\nvoid main() { c = vec4(STRENGTH * float(SAME)); }\n"
            )
        }
    )
    out = tmp_path / "out"
    assert build_pack(pack, out).ok
    text = (out / "programs" / "composite.fsh").read_text()
    assert text.count("#undef STRENGTH") == 1 and "#undef SAME" not in text
    assert text.index("#undef STRENGTH") < text.index("#define STRENGTH 0.0")
    m = json.loads((out / "manifest.json").read_text())
    _link(gl, out, m["programs"]["composite"]).release()
