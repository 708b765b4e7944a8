"""The GL driver: compile + link through llvmpipe, keep warnings, map errors back to pack files."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from helpers import no_gl

from enigma_pack.core.driverlog import map_entry, source_column
from enigma_pack.core.glsl.prepare import prepare_text
from enigma_pack.lint import driver as driver_mod
from enigma_pack.lint.driver import Driver, DriverUnavailable

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def gl():
    try:
        d = Driver(compat=True)
    except DriverUnavailable as exc:
        no_gl(f"no GL driver: {exc}")
    yield d
    d.close()


# ---------------------------------------------------------------------------------------------------
# A pack whose error sits in a header included three levels deep

HEADERS = {
    "shaders/lib/a.glsl": '// a\n#include "b.glsl"\nvec3 shade(vec2 uv) { return helperB(uv); }\n',
    "shaders/lib/b.glsl": '// b\n\n#include "/lib/c.glsl"\nvec3 helperB(vec2 uv) { return helperC(uv); }\n',
    # line 4 holds the error; the column of `undefinedVar` is 21
    "shaders/lib/c.glsl": "// c\nvec3 helperC(vec2 uv) {\n    float k = 2.0;\n"
    "    return vec3(uv, undefinedVar * k);\n}\n",
}

PROGRAMS = {
    "120": {
        "shaders/composite.vsh": "#version 120\nvarying vec2 texcoord;\nvoid main() {\n"
        "    gl_Position = ftransform();\n    texcoord = gl_MultiTexCoord0.xy;\n}\n",
        "shaders/composite.fsh": '#version 120\n// mentions #include "nothing.glsl" in a comment\n'
        '#include "/lib/a.glsl"\nvarying vec2 texcoord;\nvoid main() {\n'
        "    gl_FragData[0] = vec4(shade(texcoord), 1.0);\n}\n",
    },
    "330 core": {
        "shaders/composite.vsh": "#version 330 core\nlayout(location = 0) in vec3 vaPosition;\n"
        "out vec2 texcoord;\n"
        "void main() {\n    gl_Position = vec4(vaPosition, 1.0);\n    texcoord = vaPosition.xy;\n}\n",
        "shaders/composite.fsh": '#version 330 core\n#include "/lib/a.glsl"\nin vec2 texcoord;\n'
        "/* RENDERTARGETS: 0 */\nlayout(location = 0) out vec4 out0;\nvoid main() {\n"
        "    out0 = vec4(shade(texcoord), 1.0);\n}\n",
    },
}


def _prepared(out: Path, stage: dict) -> str:
    return prepare_text((out / stage["path"]).read_text(encoding="utf-8"))


def _build(make_pack, tmp_path, version: str) -> tuple[dict, Path]:
    from enigma_pack.build import build_pack

    pack = make_pack({**HEADERS, **PROGRAMS[version]})
    out = tmp_path / "out"
    result = build_pack(pack, out)
    assert result.ok, [d.concise() for d in result.diagnostics]
    manifest = json.loads((out / "manifest.json").read_text(encoding="utf-8"))
    return manifest["programs"]["composite"]["stages"], out


@pytest.mark.gl
@pytest.mark.parametrize("version", sorted(PROGRAMS), ids=lambda v: v.replace(" ", "-"))
def test_error_in_deep_header_maps_back_to_the_header(gl, make_pack, tmp_path, version):
    stages, out = _build(make_pack, tmp_path, version)
    assert stages["fragment"]["glsl_version"] == int(version.split()[0])
    texts = {name: _prepared(out, st) for name, st in stages.items()}
    result = gl.compile_program(texts)

    assert not result.ok
    by_stage = {s.stage: s for s in result.stages}
    assert by_stage["vertex"].ok and not by_stage["fragment"].ok
    assert result.link_log == ""  # no link attempt after a failed compile
    first = by_stage["fragment"].entries[0]
    assert first.severity == "error" and "undefinedVar" in first.message
    assert map_entry(first, stages["fragment"]["source_map"]) == ("shaders/lib/c.glsl", 4)
    # `    return vec3(uv, undefinedVar * k);`: Mesa counts the re-spaced line; the source column is 21.
    assert source_column(first, texts["fragment"], gl.info.family) == 21
    # Every entry of the log maps into the pack, none into generated code.
    assert {map_entry(e, stages["fragment"]["source_map"])[0] for e in by_stage["fragment"].entries} == {
        "shaders/lib/c.glsl"
    }


@pytest.mark.gl
def test_fixed_program_compiles_and_links(gl, make_pack, tmp_path):
    from enigma_pack.build import build_pack

    fixed = dict(HEADERS)
    fixed["shaders/lib/c.glsl"] = fixed["shaders/lib/c.glsl"].replace("undefinedVar", "uv.x")
    pack = make_pack({**fixed, **PROGRAMS["330 core"]})
    assert build_pack(pack, tmp_path / "out").ok
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text(encoding="utf-8"))
    stages = manifest["programs"]["composite"]["stages"]
    texts = {name: _prepared(tmp_path / "out", st) for name, st in stages.items()}
    result = gl.compile_program(texts)
    assert result.ok, result
    assert [s.stage for s in result.stages] == ["vertex", "fragment"]


WARNS = textwrap.dedent(
    """\
    #version 330 core
    #extension GL_FOO_bar : warn
    out vec4 c;
    void main() {
        int i;
        c = vec4(i);
    }
    """
)


@pytest.mark.gl
def test_warnings_of_a_successful_compile_are_kept(gl):
    for attempt in range(2):  # the second compile of the same text must not lose its log to a cache
        result = gl.compile_program({"fragment": WARNS})
        assert result.ok, attempt
        (stage,) = result.stages
        got = [(e.severity, e.line) for e in stage.entries]
        assert got == [("warning", 2), ("warning", 6)], (attempt, stage.log)
        assert "GL_FOO_bar" in stage.entries[0].message and "`i'" in stage.entries[1].message


@pytest.mark.gl
@pytest.mark.parametrize(
    "body",
    [
        "    c = vec4(undefinedVar);",
        "\t c  =  vec4( undefinedVar);",
        "c = /* x */ vec4(1.0) + /* y */ vec4(undefinedVar);",
    ],
    ids=["indent", "tabs-and-runs", "comments"],
)
def test_source_column_matches_the_token_on_this_driver(gl, body):
    text = f"#version 330 core\nout vec4 c;\nvoid main() {{\n{body}\n}}\n"
    entry = gl.compile_program({"fragment": text}).stages[0].entries[0]
    assert entry.line == 4
    assert source_column(entry, text, gl.info.family) == body.index("undefinedVar") + 1


@pytest.mark.gl
def test_link_errors_and_warnings(gl):
    vs = (
        "#version 330 core\nout vec3 texcoord;\n"
        "void main() { texcoord = vec3(0.0); gl_Position = vec4(0.0); }\n"
    )
    fs = "#version 330 core\nin vec2 texcoord;\nout vec4 c;\nvoid main() { c = vec4(texcoord, 0.0, 1.0); }\n"
    bad = gl.compile_program({"fragment": fs, "vertex": vs})
    assert all(s.ok for s in bad.stages) and not bad.ok
    assert [(e.severity, e.line) for e in bad.link_entries] == [("error", None)]
    assert "texcoord" in bad.link_entries[0].message

    plain_vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"
    unwritten = gl.compile_program({"vertex": plain_vs, "fragment": fs})
    assert unwritten.ok
    assert unwritten.link_entries and {e.severity for e in unwritten.link_entries} == {"warning"}


@pytest.mark.gl
@pytest.mark.parametrize("isolated", [False, True], ids=["in-process", "child"])
def test_compile_only_skips_the_link_and_keeps_the_compile_logs(gl, isolated):
    # The link error of test_link_errors_and_warnings is not reached; compile logs are the same.
    vs = "#version 330 core\nout vec3 texcoord;\nvoid main() { texcoord = vec3(0.0); gl_Position = vec4(0.0); }\n"
    fs = "#version 330 core\nin vec2 texcoord;\nout vec4 c;\nvoid main() { c = vec4(texcoord, 0.0, 1.0); }\n"
    driver = Driver(compat=True, isolated=True) if isolated else gl
    try:
        linked = driver.submit({"vertex": vs, "fragment": fs}).result()
        only = driver.submit({"vertex": vs, "fragment": fs}, link=False).result()
        assert not linked.ok and linked.link_entries
        assert only.ok and only.link_log == "" and only.stages == linked.stages
        broken = driver.submit({"fragment": "#version 330 core\nvoid main() { nope(); }\n"}, link=False).result()
        assert not broken.ok and broken.stages[0].entries[0].line == 2
        warned = driver.submit({"fragment": WARNS}, link=False).result()
        assert warned.ok and warned.stages[0].entries
    finally:
        if isolated:
            driver.close()


@pytest.mark.gl
def test_compat_context_accepts_compatibility_and_legacy_programs(gl):
    assert gl.info.compat_profile, gl.info
    assert gl.info.family == "mesa"
    fs = "#version 330 compatibility\nvoid main() { gl_FragColor = vec4(1.0); }\n"
    result = gl.compile_program({"fragment": fs})
    assert result.ok, result.stages[0].log


@pytest.mark.gl
def test_geometry_and_compute_stages(gl):
    geom = (
        "#version 330 core\nlayout(triangles) in;\nlayout(triangle_strip, max_vertices = 3) out;\n"
        "void main() { gl_Position = gl_in[0].gl_Position; EmitVertex(); }\n"
    )
    vs = "#version 330 core\nvoid main() { gl_Position = vec4(0.0); }\n"
    fs = "#version 330 core\nout vec4 c;\nvoid main() { c = vec4(1.0); }\n"
    result = gl.compile_program({"fragment": fs, "geometry": geom, "vertex": vs})
    assert result.ok and [s.stage for s in result.stages] == ["vertex", "geometry", "fragment"]
    cs = "#version 430\nlayout(local_size_x = 8) in;\nvoid main() { nope(); }\n"
    comp = gl.compile_program({"compute": cs})
    assert not comp.ok and comp.stages[0].entries[0].line == 3


@pytest.mark.gl
def test_unknown_stage_is_a_programming_error(gl):
    with pytest.raises(ValueError, match="unknown shader stage"):
        gl.compile_program({"pixel": "void main() {}"})


@pytest.mark.gl
def test_child_process_driver_gives_the_same_results(gl):
    with Driver(compat=True, isolated=True) as child:
        assert child.isolated
        assert child.info == gl.info
        fs = "#version 120\nvoid main() {\n    gl_FragColor = vec4(missing);\n}\n"
        assert child.compile_program({"fragment": fs}) == gl.compile_program({"fragment": fs})
        assert child.compile_program({"fragment": WARNS}).stages[0].entries
    with pytest.raises(DriverUnavailable, match="closed"):
        child.compile_program({"fragment": WARNS})


@pytest.mark.gl
def test_falls_back_to_a_child_when_this_process_already_has_plain_gl():
    # A context made first without Mesa's overrides fixes the process's EGL display as core + cached;
    # the driver must notice and move to a child process. Run in a fresh interpreter to own the display.
    code = textwrap.dedent(
        """
        import json, moderngl
        from enigma_pack.lint.driver import Driver, DriverUnavailable
        try:
            plain = moderngl.create_standalone_context(backend="egl")
        except Exception:
            raise SystemExit(3)
        d = Driver(compat=True)
        fs = "#version 120\\nvoid main() { int i; gl_FragColor = vec4(float(i)); }\\n"
        r = d.compile_program({"fragment": fs})
        print(json.dumps({"isolated": d.isolated, "version": d.info.version, "log": r.stages[0].log}))
        d.close()
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=REPO)
    if proc.returncode == 3:
        no_gl("no EGL in a child process")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    assert data["isolated"] is True
    assert "Compatibility" in data["version"]
    assert "uninitialized" in data["log"]


# ---------------------------------------------------------------------------------------------------
# No driver


@pytest.mark.parametrize(
    "error, reason",
    [
        (OSError("libEGL.so.1: cannot open shared object file: No such file or directory"), "libEGL.so.1"),
        (ImportError("No module named 'moderngl'"), "moderngl cannot be imported"),
        (Exception("eglInitialize failed"), "cannot create an EGL context (eglInitialize failed)"),
    ],
    ids=["no-libegl", "no-moderngl", "egl-init"],
)
def test_driver_unavailable_when_the_context_factory_fails(monkeypatch, error, reason):
    def boom(compat):
        raise error

    monkeypatch.setattr(driver_mod, "_create_context", boom)
    with pytest.raises(DriverUnavailable) as info:
        Driver(compat=True)
    assert reason in str(info.value)
    assert "libegl1 libgl1-mesa-dri" in info.value.fix
    assert "--no-driver" in info.value.fix


def test_driver_unavailable_when_the_child_process_dies(monkeypatch):
    monkeypatch.setattr(sys, "executable", "/bin/false")
    with pytest.raises(DriverUnavailable, match="exited with status 1"):
        Driver(isolated=True)


def test_driver_unavailable_when_the_child_cannot_start(monkeypatch, tmp_path):
    monkeypatch.setattr(sys, "executable", str(tmp_path / "no-such-python"))
    with pytest.raises(DriverUnavailable, match="cannot start the driver process"):
        Driver(isolated=True)


def test_importing_the_driver_module_loads_no_gl():
    code = "import sys, enigma_pack.lint.driver, enigma_pack.core.driverlog; print('moderngl' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
