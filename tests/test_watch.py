"""`watch`: a changed shared header re-flattens exactly the programs that include it."""

from __future__ import annotations

import os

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
