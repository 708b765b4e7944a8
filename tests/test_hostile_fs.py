"""A hostile file system: FIFOs, devices, sockets, symlink loops, folders where files are expected,
files and packs past the ceilings (enigma_pack.core.limits). Each is a coded diagnostic at a path —
never a hang (a FIFO is never opened for reading), never a traceback, never a read outside the root.

Commands run in a child process with a time limit, so a regression that blocks on a FIFO fails the
test instead of hanging the suite.
"""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from enigma_pack.core.limits import LIMITS, limit, raise_hint
from enigma_pack.pack import DirSource, PackPathError, file_kind


def _cli(*args: str, env: dict | None = None, limit_s: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "enigma_pack", *args], capture_output=True, text=True,
                          timeout=limit_s, env={**os.environ, "NO_COLOR": "1", "COLUMNS": "200", **(env or {})})


def _diags(r: subprocess.CompletedProcess) -> list[dict]:
    return json.JSONDecoder().raw_decode(r.stdout.lstrip())[0]


def _pack(root: Path, includes: list[str]) -> Path:
    (root / "shaders" / "lib").mkdir(parents=True)
    lines = ["#version 330 core", *[f'#include "/lib/{name}"' for name in includes],
             "layout(location = 0) out vec4 c;", "void main() { c = vec4(1.0); }", ""]
    (root / "shaders" / "composite.fsh").write_text("\n".join(lines))
    return root


@pytest.fixture
def hostile(tmp_path) -> Path:
    """Every kind of entry that is not a regular file, each included by composite.fsh (line 2 on)."""
    names = ["fifo.glsl", "dir.glsl", "loop.glsl", "broken.glsl", "socket.glsl"]
    root = _pack(tmp_path / "pack", names)
    lib = root / "shaders" / "lib"
    os.mkfifo(lib / "fifo.glsl")
    (lib / "dir.glsl").mkdir()
    os.symlink("loop.glsl", lib / "loop.glsl")
    os.symlink("nowhere.glsl", lib / "broken.glsl")
    sock = socket.socket(socket.AF_UNIX)
    here = os.getcwd()
    os.chdir(lib)  # bound by a relative name: a unix socket address holds ~100 bytes
    try:
        sock.bind("socket.glsl")
    except OSError:
        pytest.skip("cannot bind a unix socket here")
    finally:
        os.chdir(here)
        sock.close()
    (root / "shaders" / "gbuffers_terrain.fsh").mkdir()  # a folder named like a program
    os.mkfifo(root / "shaders" / "shaders.properties")  # a FIFO where the properties file goes
    (root / "shaders" / "block.properties").mkdir()
    (root / "shaders" / "sub").mkdir()
    os.symlink("..", root / "shaders" / "sub" / "up")  # a folder loop: never walked
    return root


def test_file_kind_names_what_is_there(hostile):
    lib = hostile / "shaders" / "lib"
    assert file_kind(lib / "fifo.glsl") == "a FIFO"
    assert file_kind(lib / "dir.glsl") == "a folder"
    assert file_kind(lib / "loop.glsl") == "a symlink loop"
    assert file_kind(lib / "broken.glsl") == "a broken symlink"
    assert file_kind(lib / "socket.glsl") == "a socket"
    assert file_kind(hostile / "shaders" / "composite.fsh") is None


def test_the_reader_never_opens_a_fifo_and_refuses_every_kind(hostile):
    src = DirSource(hostile)
    files = src.files()
    assert files == ["shaders/composite.fsh"], files
    found = dict(src.special)
    assert found == {
        "shaders/block.properties": "a folder", "shaders/gbuffers_terrain.fsh": "a folder",
        "shaders/lib/broken.glsl": "a broken symlink", "shaders/lib/dir.glsl": "a folder",
        "shaders/lib/fifo.glsl": "a FIFO", "shaders/lib/loop.glsl": "a symlink loop",
        "shaders/lib/socket.glsl": "a socket", "shaders/shaders.properties": "a FIFO",
    }
    for name, reason in (("fifo.glsl", "not-a-file"), ("dir.glsl", "not-a-file"), ("loop.glsl", "not-a-file"),
                         ("broken.glsl", "missing"), ("socket.glsl", "not-a-file")):
        with pytest.raises(PackPathError) as info:
            src.read_bytes(f"shaders/lib/{name}")  # a FIFO opened for reading would block here
        assert info.value.reason == reason, (name, info.value)


def test_build_reports_each_entry_and_each_include_of_one(hostile, tmp_path):
    out = tmp_path / "out"
    r = _cli("build", str(hostile), "-o", str(out), "--warnings", "--format", "json")
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    diags = _diags(r)
    at = {(d["code"], d["span"]["path"].split("pack/", 1)[-1], d["span"]["line"]): d["message"] for d in diags}
    for line, (name, what) in enumerate((("fifo", "a FIFO"), ("dir", "a folder"), ("loop", "a symlink loop"),
                                          ("broken", "a broken symlink"), ("socket", "a socket")), start=2):
        key = ("EP201", "shaders/composite.fsh", line)
        assert key in at, (key, sorted(at))
        assert f"`/lib/{name}.glsl` is {what}, not a file" in at[key], at[key]
    for path, what in (("shaders/gbuffers_terrain.fsh", "a folder"), ("shaders/shaders.properties", "a FIFO"),
                       ("shaders/block.properties", "a folder"), ("shaders/lib/fifo.glsl", "a FIFO"),
                       ("shaders/lib/socket.glsl", "a socket")):
        assert f"`{path}` is {what}, not a regular file" in at.get(("EP110", path, 1), ""), (path, sorted(at))
    assert not out.exists()


def test_full_format_snippets_never_read_a_fifo(hostile, tmp_path):
    """The full format reads the line a span points at; EP110 points at the FIFO itself."""
    r = _cli("build", str(hostile), "-o", str(tmp_path / "out"), "--warnings", "--format", "full", limit_s=60)
    assert r.returncode == 1 and "EP110" in r.stderr and "Traceback" not in r.stderr


def test_a_device_node_is_refused_where_one_can_be_made(tmp_path):
    root = _pack(tmp_path / "pack", ["dev.glsl"])
    try:
        os.mknod(root / "shaders" / "lib" / "dev.glsl", 0o644 | 0o020000, os.makedev(1, 5))  # /dev/zero
    except (PermissionError, OSError):
        pytest.skip("cannot make a device node here (not root)")
    assert file_kind(root / "shaders" / "lib" / "dev.glsl") == "a device"
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise", limit_s=60)
    assert r.returncode == 1 and "EP201 Included file `/lib/dev.glsl` is a device, not a file" in r.stderr, r.stderr


def test_a_folder_loop_is_not_walked(tmp_path):
    root = _pack(tmp_path / "pack", [])
    os.symlink("../..", root / "shaders" / "lib" / "again")
    os.symlink("lib", root / "shaders" / "lib2")
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise", limit_s=60)
    assert r.returncode == 0, r.stderr


# -- ceilings ----------------------------------------------------------------------------------


def test_every_ceiling_has_a_default_an_override_and_a_hint(monkeypatch):
    for name, lim in LIMITS.items():
        default = limit(name)
        assert default > 0
        monkeypatch.setenv(lim.env, "3")
        assert limit(name) == 3 * lim.scale, name
        monkeypatch.setenv(lim.env, "not a number")
        assert limit(name) == default, name
        monkeypatch.setenv(lim.env, "-1")
        assert limit(name) == default, name
        monkeypatch.delenv(lim.env)
        assert lim.env in raise_hint(name)


def test_a_file_over_the_size_ceiling_is_ep104_with_the_way_to_raise_it(tmp_path):
    root = _pack(tmp_path / "pack", ["big.glsl"])
    with open(root / "shaders" / "lib" / "big.glsl", "wb") as fh:
        fh.truncate(65 * 1024 * 1024)  # sparse: 65 MiB that take no disk
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "full", limit_s=60)
    assert r.returncode == 1, r.stderr
    assert "EP104" in r.stderr and "too large (68157440 bytes)" in r.stderr, r.stderr
    assert "raise it with `ENIGMA_PACK_MAX_FILE_MB=N`" in r.stderr
    # Raised, the file is read (it is all NULs: the build then has its own opinion of it).
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise",
             env={"ENIGMA_PACK_MAX_FILE_MB": "80"}, limit_s=120)
    assert "EP104" not in r.stderr, r.stderr


def test_too_many_files_is_ep104_at_the_pack(tmp_path):
    root = _pack(tmp_path / "pack", [])
    for i in range(12):
        (root / "shaders" / "lib" / f"f{i}.glsl").write_text("// x\n")
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise", env={"ENIGMA_PACK_MAX_FILES": "10"})
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert "EP104 Pack" in r.stderr and "more than 10 files" in r.stderr, r.stderr
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise", env={"ENIGMA_PACK_MAX_FILES": "20"})
    assert r.returncode == 0, r.stderr


def test_bytes_read_from_a_pack_are_bounded(tmp_path):
    root = _pack(tmp_path / "pack", ["a.glsl", "b.glsl"])
    for name in ("a.glsl", "b.glsl"):
        (root / "shaders" / "lib" / name).write_text("// " + "x" * 700_000 + "\n")
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise", "--no-cache",
             env={"ENIGMA_PACK_MAX_PACK_MB": "1"})
    assert r.returncode == 1 and "EP104" in r.stderr and "bytes read" in r.stderr, r.stderr


def test_a_texture_over_the_pixel_ceiling_is_refused_before_it_is_decoded(tmp_path):
    from PIL import Image

    root = _pack(tmp_path / "pack", [])
    Image.new("RGBA", (300, 300)).save(root / "shaders" / "big.png")
    (root / "shaders" / "shaders.properties").write_text("texture.composite.colortex5=big.png\n")
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise",
             env={"ENIGMA_PACK_MAX_TEXTURE_MPIXELS": "0.05"})
    assert r.returncode == 1, r.stderr
    assert "shaders/shaders.properties:1:" in r.stderr and "EP104 Texture `big.png` is 300x300 pixels" in r.stderr


def test_render_targets_over_the_memory_ceiling_stop_the_render(tmp_path, gl):
    r = _cli("render", "-o", str(tmp_path / "f.png"), "--size", "160x90", "--format", "concise",
             env={"ENIGMA_PACK_MAX_TARGETS_MB": "1"})
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert "EP450 Target" in r.stderr and "over the ceiling of 1 MiB" in r.stderr, r.stderr
    assert not (tmp_path / "f.png").exists()


def test_a_stage_that_flattens_past_the_line_ceiling_is_ep205(tmp_path):
    root = _pack(tmp_path / "pack", ["a.glsl"] * 30)  # unguarded, spliced at every include
    (root / "shaders" / "lib" / "a.glsl").write_text("// a line\n" * 10)
    r = _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise",
             env={"ENIGMA_PACK_MAX_STAGE_LINES": "100"})
    assert r.returncode == 1 and "EP205 Program `shaders/composite.fsh` grows beyond 100 lines" in r.stderr, r.stderr
    assert _cli("build", str(root), "-o", str(tmp_path / "out"), "--format", "concise").returncode == 0
