"""A pack of settings alone (`shaders.properties`, no programs) renders through the engine pack, the fallback
chain's last layer, as Iris renders it with its built-in programs; a pack with nothing at all is still EP102."""

from __future__ import annotations

import numpy as np
import pytest

from enigma_pack.build import build_pack


def test_settings_only_pack_builds_with_every_pass_from_the_engine(make_pack, tmp_path):
    pack = make_pack({"shaders/shaders.properties": "sun=false\nclouds=off\n"})
    result = build_pack(pack, tmp_path / "out")
    assert result.ok, [d.concise() for d in result.errors]
    codes = [(d.code, d.severity.value, d.span.path if d.span else None) for d in result.diagnostics]
    assert ("EP108", "warning", "shaders/shaders.properties") in codes
    passes = result.manifest.data["passes"]
    assert passes and {p["resolution"]["layer"] for p in passes if "resolution" in p} == {"engine"}


def test_a_pack_with_no_programs_and_no_settings_is_still_an_error(make_pack, tmp_path):
    pack = make_pack({"shaders/lib/common.glsl": "// nothing\n"})
    result = build_pack(pack, tmp_path / "out")
    assert not result.ok and "EP102" in [d.code for d in result.errors]
    assert not (tmp_path / "out").exists()


@pytest.mark.gl
def test_settings_only_pack_renders_the_engine_pipeline(make_pack, gl):
    from enigma_pack.app.render import render_pack

    pack = make_pack({"shaders/shaders.properties": "sun=false\n"})
    result = render_pack(pack, None, size=(32, 18))
    assert result.ok and result.image is not None
    rgb = result.image[..., :3].astype(int)
    assert rgb.std() > 3.0  # the engine's sky and terrain, not a flat frame


def test_build_prints_errors_and_a_count_of_warnings_unless_asked(make_pack, tmp_path, runner):
    from enigma_pack.cli import main

    pack = make_pack({"shaders/shaders.properties": "sun=false\n"})
    quiet = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "a"), "--format", "concise"])
    assert quiet.exit_code == 0, quiet.output
    assert "EP108" not in quiet.stderr and "1 warning not shown" in quiet.stderr
    loud = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "b"), "--format", "concise", "--warnings"])
    assert loud.exit_code == 0 and "EP108" in loud.stderr and "not shown" not in loud.stderr
    machine = runner.invoke(main, ["build", str(pack), "-o", str(tmp_path / "c"), "--format", "json"])
    assert "EP108" in machine.stdout  # machine formats always carry every diagnostic


@pytest.mark.gl
def test_lint_agrees_a_settings_only_pack_renders(make_pack, gl):
    from enigma_pack.lint.run import LintOptions, lint_pack

    pack = make_pack({"shaders/shaders.properties": "sun=false\n"})
    linted = lint_pack(pack, LintOptions(use_cache=False))
    assert not linted.errors, [d.concise() for d in linted.errors]
    assert linted.programs > 0  # the engine's programs were compiled
