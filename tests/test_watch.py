"""`watch`: a changed shared header re-flattens exactly the programs that include it."""

from __future__ import annotations

import os

import pytest

from enigma_pack.cli import main
from enigma_pack.app.watch import Watcher


def _touch(path, text):
    path.write_text(text)
    st = path.stat()
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10_000_000))


def test_watcher_rebuilds_only_dependants(make_pack, tmp_path):
    pack = make_pack(
        {
            "shaders/composite.fsh": '#version 330 core\n#include "/lib/shared.glsl"\nvoid main() {}\n',
            "shaders/composite1.fsh": '#version 330 core\n#include "/lib/other.glsl"\nvoid main() {}\n',
            "shaders/lib/shared.glsl": "// shared\n",
            "shaders/lib/other.glsl": "// other\n",
        }
    )
    w = Watcher(pack, tmp_path / "out")
    first = w.start()
    assert first.ok and (tmp_path / "out" / "manifest.json").is_file()
    assert w.poll() is None
    _touch(pack / "shaders" / "lib" / "shared.glsl", "// shared, edited\nfloat x;\n")
    ev = w.poll()
    assert ev is not None and ev.changed == ["shaders/lib/shared.glsl"]
    assert ev.invalidated == ["composite"]
    assert ev.reflattened == 1  # only composite's fragment stage; its vertex stage and composite1 are cached
    assert "float x;" in (tmp_path / "out" / "programs" / "composite.fsh").read_text()
    _touch(pack / "shaders" / "lib" / "shared.glsl", '#include "missing.glsl"\n')
    bad = w.poll()
    assert not bad.ok and any(d.code == "EP201" for d in bad.diagnostics)
    assert "float x;" in (tmp_path / "out" / "programs" / "composite.fsh").read_text()  # last good output kept


def test_watch_once_cli(runner, make_pack, tmp_path):
    pack = make_pack({"shaders/composite.fsh": "#version 330 core\nvoid main() {}\n"})
    r = runner.invoke(main, ["watch", str(pack), "-o", str(tmp_path / "o"), "--once"])
    assert r.exit_code == 0, r.output
    assert "initial build" in r.stdout


def test_the_watch_own_outputs_inside_the_pack_are_not_edits(make_pack):
    """`cd MyPack && enigma-pack watch . -o build --render preview.png`: the build folder, the
    preview and their atomic writes' temporary siblings never trigger a rebuild."""
    pack = make_pack({"shaders/composite.fsh": "#version 330 core\nvoid main() {}\n"})
    preview = pack / "preview.png"
    w = Watcher(pack, pack / "build", ignore=[preview], settle=0.0)
    assert w.start().ok and (pack / "build" / "manifest.json").is_file()
    assert w.poll() is None  # the build it just wrote inside the pack is not an edit
    preview.write_bytes(b"png")
    (pack / ".preview.png.abc123.png").write_bytes(b"half-written")
    (pack / ".build.old-xyz").mkdir()
    (pack / ".build.old-xyz" / "manifest.json").write_text("{}")
    assert w.poll() is None
    _touch(pack / "shaders" / "composite.fsh", "#version 330 core\nvoid main() { }\n")
    ev = w.poll()
    assert ev is not None and ev.changed == ["shaders/composite.fsh"]
    assert w.poll() is None  # and that rebuild's own output is not an edit either


def test_one_save_in_several_writes_is_one_rebuild(make_pack, tmp_path):
    import threading
    import time

    pack = make_pack({"shaders/composite.fsh": "#version 330 core\nvoid main() {}\n",
                      "shaders/lib/a.glsl": "// a\n"})
    w = Watcher(pack, tmp_path / "out", settle=0.15)
    w.start()

    def save():
        for i in range(3):  # an editor writing a temporary file, then the file, then touching it
            _touch(pack / "shaders" / "lib" / "a.glsl", f"// a {i}\n")
            time.sleep(0.05)

    writer = threading.Thread(target=save)
    _touch(pack / "shaders" / "composite.fsh", "#version 330 core\nvoid main() { }\n")
    writer.start()
    ev = w.poll()
    writer.join()
    assert ev is not None and ev.changed == ["shaders/composite.fsh", "shaders/lib/a.glsl"]
    assert (pack / "shaders" / "lib" / "a.glsl").read_text() == "// a 2\n"
    assert w.poll() is None


VSH = ("#version 330 core\nin vec3 vaPosition;\nin vec2 vaUV0;\nout vec2 texcoord;\n"
       "void main() { gl_Position = vec4(vaPosition * 2.0 - 1.0, 1.0); texcoord = vaUV0; }\n")


@pytest.mark.gl
def test_a_glsl_error_shows_at_its_line_without_render(runner, make_pack, tmp_path, gl):
    pack = make_pack({"shaders/composite.vsh": VSH,
                      "shaders/composite.fsh": "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(oops);\n}\n"})
    r = runner.invoke(main, ["watch", str(pack), "-o", str(tmp_path / "o"), "--once", "--format", "concise"])
    assert r.exit_code == 1, r.output
    assert "shaders/composite.fsh:4:" in r.output and "EP431" in r.output and "oops" in r.output
    assert "failed (1 error" in r.output or "failed (2 errors" in r.output
    quiet = runner.invoke(main, ["watch", str(pack), "-o", str(tmp_path / "o2"), "--once", "--no-compile"])
    assert quiet.exit_code == 0 and "rebuilt" in quiet.output and "EP431" not in quiet.output


def test_file_events_wake_the_watch_on_an_edit(tmp_path):
    import threading

    from enigma_pack.app.fsevents import FolderEvents

    (tmp_path / "shaders" / "lib").mkdir(parents=True)
    (tmp_path / "shaders" / "a.glsl").write_text("// a\n")
    events = FolderEvents(tmp_path)
    if not events.available:
        pytest.skip("no inotify here")
    try:
        assert events.wait(0.05) is False  # nothing happened
        threading.Timer(0.1, lambda: (tmp_path / "shaders" / "a.glsl").write_text("// b\n")).start()
        assert events.wait(5.0) is True  # True: woken by the write (a timeout returns False)
        # A folder created later is watched too.
        (tmp_path / "shaders" / "new").mkdir()
        assert events.wait(2.0) is True
        threading.Timer(0.1, lambda: (tmp_path / "shaders" / "new" / "x.glsl").write_text("// x\n")).start()
        assert events.wait(5.0) is True
    finally:
        events.close()
    assert not events.available
