"""Kills and races lose nothing (enigma_pack.core.atomic): a build killed (SIGKILL) at any moment
leaves the output folder whole — the earlier build, byte for byte, or the complete new one — and
the build cache it was writing serves only whole entries afterwards; two builds racing into one
folder end with one of them, whole; what a killed writer leaves beside the folder is swept."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from enigma_pack.core.atomic import recover_dir, replace_dir, staging_dir

ROOT = Path(__file__).resolve().parents[1]


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _build(pack: Path, out: Path, env: dict, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "enigma_pack", "build", str(pack), "-o", str(out), *extra],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)


@pytest.fixture(scope="module")
def two_builds(tmp_path_factory):
    """A copy of EnigmaDefault (version 1), the same with one header edited (version 2), and the
    complete output of each, built without a cache."""
    base = tmp_path_factory.mktemp("kills")
    pack = base / "pack"
    shutil.copytree(ROOT / "packs" / "EnigmaDefault", pack)
    env = {**os.environ, "ENIGMA_PACK_NO_CACHE": "1"}
    outputs = {}
    for version in (1, 2):
        if version == 2:
            common = pack / "shaders" / "lib" / "common.glsl"
            common.write_text(common.read_text() + "\n// edited: version 2\n")
        out = base / f"v{version}"
        assert _build(pack, out, env).wait(300) == 0
        outputs[version] = _tree(out)
    assert outputs[1] != outputs[2]
    return base, pack, outputs


def test_a_build_killed_at_any_moment_leaves_the_earlier_output_or_the_new_one_whole(two_builds, tmp_path):
    base, pack, outputs = two_builds
    out = tmp_path / "out"
    shutil.copytree(base / "v1", out)
    cache = tmp_path / "cache"
    env = {**os.environ, "ENIGMA_PACK_CACHE": str(cache)}
    # How long a build takes here, then kills spread over it (and a little past, into the swap).
    t0 = time.perf_counter()
    assert _build(pack, tmp_path / "timing", {**env, "ENIGMA_PACK_NO_CACHE": "1"}).wait(300) == 0
    duration = time.perf_counter() - t0
    seen = {1: 0, 2: 0}
    for i in range(10):
        shutil.rmtree(cache, ignore_errors=True)  # every run a cold one: the cache is written as it is killed
        proc = _build(pack, out, env)
        time.sleep(duration * (0.15 + 0.09 * i))
        proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        assert out.is_dir(), f"kill {i}: the output folder is gone"
        got = _tree(out)
        version = next((v for v, tree in outputs.items() if tree == got), None)
        assert version is not None, f"kill {i} at {0.15 + 0.09 * i:.2f} of a build left a mixed output folder"
        seen[version] += 1
        if version == 2:  # the new build landed: start again from the earlier one
            shutil.rmtree(out)
            shutil.copytree(base / "v1", out)
    # Whatever the kills left in the cache, a cached build now is the complete new one.
    assert _build(pack, out, env).wait(300) == 0
    assert _tree(out) == outputs[2]
    assert _build(pack, tmp_path / "again", env).wait(300) == 0
    assert _tree(tmp_path / "again") == outputs[2]
    # A later build swept the staging folders of the killed ones (their processes are gone).
    left = [p.name for p in tmp_path.iterdir() if p.name.startswith(".out.")]
    assert left == [], left
    assert seen[1] > 0, seen  # at least one kill landed before the swap


def test_two_builds_into_one_folder_end_with_one_whole_build(two_builds, tmp_path):
    base, pack, outputs = two_builds
    env = {**os.environ, "ENIGMA_PACK_NO_CACHE": "1"}
    pack2 = tmp_path / "v1" / "pack"  # the same folder name: the manifest names the pack
    shutil.copytree(pack, pack2)
    common = pack2 / "shaders" / "lib" / "common.glsl"
    common.write_text(common.read_text().replace("\n// edited: version 2\n", ""))
    for round_ in range(3):
        out = tmp_path / f"out{round_}"
        if round_ == 1:
            shutil.copytree(base / "v1", out)  # over an existing folder as well as into a new one
        procs = [_build(pack, out, env), _build(pack2, out, env)]
        assert [p.wait(300) for p in procs] == [0, 0]
        got = _tree(out)
        assert got in (outputs[1], outputs[2]), f"round {round_}: the racing builds mixed their files"
        assert [p.name for p in tmp_path.iterdir() if p.name.startswith(f".out{round_}.")] == []


def _without_exchange(tmp_path, monkeypatch, staged: str):
    """(the atomic module with its exchange turned off, an output folder holding "old", a staging
    folder for it holding ``staged``): the two-step fallback's starting point."""
    import enigma_pack.core.atomic as atomic

    target = tmp_path / "out"
    target.mkdir()
    (target / "manifest.json").write_text("old")
    monkeypatch.setattr(atomic, "_exchange", lambda a, b: False)
    staging = staging_dir(target)
    (staging / "manifest.json").write_text(staged)
    return atomic, target, staging


def test_a_two_step_swap_killed_between_its_steps_is_undone(tmp_path, monkeypatch):
    """Where the atomic exchange is unavailable, the old folder is renamed aside first; a kill before
    the new one moves in leaves no folder at all — the next write puts the old one back first."""
    atomic, target, staging = _without_exchange(tmp_path, monkeypatch, "new")
    real_replace = os.replace
    calls = []

    def dies_after_the_first(a, b):
        calls.append((a, b))
        real_replace(a, b)
        if len(calls) == 1:
            raise KeyboardInterrupt  # stands for the kill: nothing after this step runs

    monkeypatch.setattr(atomic.os, "replace", dies_after_the_first)
    with pytest.raises(KeyboardInterrupt):
        replace_dir(staging, target)
    monkeypatch.setattr(atomic.os, "replace", real_replace)
    assert not target.exists()
    recover_dir(target)
    assert (target / "manifest.json").read_text() == "old"


def test_recover_dir_keeps_a_live_writers_staging_and_sweeps_a_dead_ones(tmp_path):
    target = tmp_path / "out"
    mine = staging_dir(target)  # this process: alive
    dead = tmp_path / ".out.tmp-999999999-abc"
    dead.mkdir()
    recover_dir(target)
    assert mine.is_dir() and not dead.exists()


def test_with_the_atomic_exchange_the_folder_is_never_missing(tmp_path):
    """A reader polling the folder while it is replaced 300 times never finds it missing (the
    two-step fallback leaves no folder between its renames: a kill there lost it). (A file inside
    may vanish for a reader that looked the folder up just before the swap: the old folder is then
    being deleted.)"""
    import threading

    import enigma_pack.core.atomic as atomic

    target = tmp_path / "out"
    target.mkdir()
    (target / "manifest.json").write_text("0")
    probe = staging_dir(target)
    if not atomic._exchange(probe, target):
        pytest.skip("no renameat2(RENAME_EXCHANGE) here")
    shutil.rmtree(probe)
    missing = []
    stop = threading.Event()

    def poll() -> None:
        while not stop.is_set():
            if not os.path.isdir(target):
                missing.append(1)

    reader = threading.Thread(target=poll)
    reader.start()
    try:
        for i in range(300):
            staging = staging_dir(target)
            (staging / "manifest.json").write_text(str(i))
            replace_dir(staging, target)
    finally:
        stop.set()
        reader.join()
    assert missing == []
    assert (target / "manifest.json").read_text() == "299"


def test_the_two_step_fallback_survives_another_writer_landing_in_between(tmp_path, monkeypatch):
    """Without the exchange: another writer's folder lands between this writer's two renames; it is
    moved aside in turn and this one lands, whole (before, the rename failed and the build with it)."""
    atomic, target, mine = _without_exchange(tmp_path, monkeypatch, "mine")
    real = {"rename": os.rename, "replace": os.replace}
    landed = []

    def hooked(name):
        def call(a, b):
            if Path(a) == mine and Path(b) == target and not landed:
                # The other writer's folder lands just before this one moves in.
                landed.append(1)
                theirs = staging_dir(target)
                (theirs / "manifest.json").write_text("theirs")
                real["rename"](theirs, target)
            return real[name](a, b)
        return call

    monkeypatch.setattr(atomic.os, "rename", hooked("rename"))
    monkeypatch.setattr(atomic.os, "replace", hooked("replace"))
    replace_dir(mine, target)
    assert landed
    assert (target / "manifest.json").read_text() == "mine"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
