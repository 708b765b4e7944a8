"""The persistent build cache: byte-identical output, exact invalidation, damaged entries rebuilt.

Every test uses a store of its own under ``tmp_path``; builds are compared file by file, and
diagnostics as their concise text.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import time
from pathlib import Path

import pytest

from enigma_pack import _paths
from enigma_pack.build import build_pack
from enigma_pack.core.store import Store
from enigma_pack.resolve.cache import BuildCache, BuildStore
from enigma_pack.resolve.selection import Selection

TESTS = Path(__file__).resolve().parent
REPO = TESTS.parent
sys.path.insert(0, str(REPO / "benchmarks"))

from synthetic_pack import generate  # noqa: E402

PACKS = sorted(
    [REPO / "packs" / "EnigmaDefault", REPO / "packs" / "engine"]
    + [p for sub in ("packs", "packs_iris", "packs_vanilla", "runtime_packs", "broken")
       for p in (TESTS / sub).iterdir() if p.is_dir()]
)


def tree(folder: Path | None) -> dict[str, bytes]:
    if folder is None or not folder.exists():
        return {}
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def outcome(result, out: Path) -> tuple:
    return ([d.concise() for d in result.diagnostics], result.ok, tree(out if result.ok else None))


@pytest.fixture
def store(tmp_path, monkeypatch) -> BuildStore:
    monkeypatch.delenv("ENIGMA_PACK_NO_CACHE", raising=False)
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    return BuildStore.default()


@pytest.mark.parametrize("pack", PACKS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_cached_and_uncached_builds_are_byte_identical(pack, tmp_path, store):
    plain = build_pack(pack, tmp_path / "plain", persist=False)
    expected = outcome(plain, tmp_path / "plain")
    first = build_pack(pack, tmp_path / "first")  # computes everything, fills the store
    assert not first.cached
    assert outcome(first, tmp_path / "first") == expected
    again = build_pack(pack, tmp_path / "again")  # the whole build from the store
    assert again.cached
    assert outcome(again, tmp_path / "again") == expected
    # A caller's own cache (watch) gets the stage tier: every stage comes from the store.
    cache = BuildCache()
    staged = build_pack(pack, tmp_path / "staged", cache=cache)
    assert not staged.cached and cache.stats.misses == 0
    if staged.resolved is not None and staged.resolved.programs:
        assert cache.stats.hits >= cache.stats.loaded > 0
    assert outcome(staged, tmp_path / "staged") == expected


def _stage_entries(resolved) -> list[str]:
    return [path for pb in resolved.programs.values() for path in pb.entry_files.values() if path]


def test_editing_one_header_reflattens_exactly_the_stages_whose_closure_contains_it(tmp_path, store):
    pack = generate(tmp_path / "syn", programs=40, depth=4, width=6)
    out = tmp_path / "out"
    cold = BuildCache(store=store.stages)
    first = build_pack(pack, out, cache=cold)
    assert first.ok
    stages = _stage_entries(first.resolved)
    assert cold.stats.misses == len(stages) and cold.stats.loaded == 0

    # Nothing changed: a new process (a fresh in-memory cache) preprocesses nothing.
    warm = BuildCache(store=store.stages)
    assert build_pack(pack, out, cache=warm).ok
    assert (warm.stats.misses, warm.stats.loaded) == (0, len(stages))

    header = "shaders/lib/l0_2.glsl"
    graph = first.resolved.graph
    expected = sorted(s for s in stages if header in graph.closure(s))
    assert 0 < len(expected) < len(stages)
    p = pack / header
    p.write_text(p.read_text() + "float edited_here(float x) { return x; }\n")
    edited = BuildCache(store=store.stages)
    result = build_pack(pack, out, cache=edited)
    assert result.ok
    assert edited.stats.misses == len(expected)
    assert edited.stats.loaded == len(stages) - len(expected)
    recomputed = sorted(key[1] for key in edited.computed if key[0] == "flatten")
    assert recomputed == expected
    # ... and the result is what a build without any cache gives.
    plain = build_pack(pack, tmp_path / "plain", persist=False)
    assert tree(out) == tree(tmp_path / "plain")
    assert [d.concise() for d in result.diagnostics] == [d.concise() for d in plain.diagnostics]


def test_an_unchanged_pack_is_served_whole_and_any_change_misses(tmp_path, store, monkeypatch):
    pack = REPO / "tests" / "packs" / "iris_every"
    copy = tmp_path / "pack"
    import shutil

    shutil.copytree(pack, copy)
    assert not build_pack(copy, tmp_path / "o1").cached
    assert build_pack(copy, tmp_path / "o2").cached
    # The same bytes with a new mtime: content-addressed, still a hit.
    f = next(p for p in sorted(copy.rglob("*.fsh")))
    os.utime(f, ns=(1, 1))
    assert build_pack(copy, tmp_path / "o3").cached
    # Another selection, other content, another tool: misses.
    assert not build_pack(copy, tmp_path / "o4", Selection(profile="nope")).cached
    f.write_text(f.read_text() + "\n// changed\n")
    assert not build_pack(copy, tmp_path / "o5").cached
    assert build_pack(copy, tmp_path / "o6").cached
    monkeypatch.setattr(_paths, "_FINGERPRINT", "another version of the tool")
    assert not build_pack(copy, tmp_path / "o7").cached
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    assert not build_pack(copy, tmp_path / "o8").cached
    assert not build_pack(copy, tmp_path / "o9").cached


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty", "foreign"])
def test_a_damaged_entry_is_detected_and_rebuilt_never_used(tmp_path, store, damage):
    pack = REPO / "packs" / "EnigmaDefault"
    plain = build_pack(pack, tmp_path / "plain", persist=False)
    assert build_pack(pack, tmp_path / "o1").ok
    damaged = [p for s in (store.builds, store.stages) for _, _, p in s.entries()]
    assert len(damaged) > 3
    for p in damaged:
        blob = p.read_bytes()
        if damage == "truncate":
            p.write_bytes(blob[: len(blob) // 2])
        elif damage == "flip":
            i = len(blob) - 7
            p.write_bytes(blob[:i] + bytes([blob[i] ^ 0x40]) + blob[i + 1:])
        elif damage == "empty":
            p.write_bytes(b"")
        else:
            p.write_bytes(b"ENIGMA-STORE 2 r 00000000 5\nhello")
    again = build_pack(pack, tmp_path / "o2")
    assert not again.cached
    assert tree(tmp_path / "o2") == tree(tmp_path / "plain")
    assert [d.concise() for d in again.diagnostics] == [d.concise() for d in plain.diagnostics]
    # The damaged entries were replaced by good ones: the next build is whole from the store.
    assert build_pack(pack, tmp_path / "o3").cached
    assert tree(tmp_path / "o3") == tree(tmp_path / "plain")


def test_store_checks_evicts_least_recently_used_and_survives_a_read_only_folder(tmp_path):
    s = Store("t", "1", root=tmp_path, max_bytes=10_500)  # a scan evicts down to 80 %: 8,400
    a, b, c = (os.urandom(4000) for _ in range(3))  # incompressible: sizes stay what they are
    assert s.put("a" * 64, a) and s.put("b" * 64, b)
    os.utime(s.path("a" * 64), (1, 1))
    os.utime(s.path("b" * 64), (2, 2))
    assert s.get("a" * 64) == a  # a hit refreshes a: b is now the least recently used
    assert s.put("c" * 64, c)
    assert s.evict() == 1
    assert s.get("b" * 64) is None and s.get("a" * 64) == a and s.get("c" * 64) == c
    # A truncated entry reads as a miss and is removed.
    p = s.path("a" * 64)
    p.write_bytes(p.read_bytes()[:-3])
    assert s.get("a" * 64) is None and not p.exists() and s.corrupt == 1
    assert s.get("c" * 64) == c
    # A folder that cannot be written only costs time.
    blocked = tmp_path / "file-not-folder"
    blocked.write_text("")
    r = Store("t", "1", root=blocked)
    assert r.put("d" * 64, b"z") is False and r.get("d" * 64) is None


def test_store_scans_its_entries_only_when_the_ledger_says_the_bound_is_near(tmp_path, monkeypatch):
    """Listing every entry costs ~0.1 s per 10,000 (it cost a fuzzed build 0.3 s of its 0.4): after
    the first scan, evict() only moves the ledger until the bytes written reach the bound, then it
    scans and evicts down to 80 %; a day-old ledger is rescanned; a second Store (another
    process) adds to the same ledger."""
    scans = []
    real = Store.entries
    monkeypatch.setattr(Store, "entries", lambda self: scans.append(1) or real(self))
    s = Store("t", "1", root=tmp_path, max_bytes=120_000, compress=False)  # entries ~1,030 bytes
    assert s.evict() == 0 and scans == []  # nothing written: nothing to do
    s.put("0" * 64, os.urandom(1000))
    assert s.evict() == 0 and len(scans) == 1  # no ledger yet: one scan
    for i in range(1, 60):
        s.put(f"{i:064x}", os.urandom(1000))
        assert s.evict() == 0
    assert len(scans) == 1, "evict() listed the store although the ledger was far below the bound"
    other = Store("t", "1", root=tmp_path, max_bytes=120_000, compress=False)
    for i in range(60, 100):
        other.put(f"{i:064x}", os.urandom(1000))
    assert other.evict() == 0 and len(scans) == 1
    for i in range(100, 120):  # past 120,000 bytes by the ledger: a scan, down to 96,000
        s.put(f"{i:064x}", os.urandom(1000))
    removed = s.evict()
    assert len(scans) == 2 and removed > 20
    assert sum(size for _, size, _ in real(s)) <= 96_000
    # A ledger a day old is not trusted.
    total, _ = (s.folder / ".usage").read_text().split()
    (s.folder / ".usage").write_text(f"{total} {time.time() - 2 * Store.LEDGER_TTL_S}\n")
    s.put("f" * 64, b"x")
    s.evict()
    assert len(scans) == 3


def _build_into(args) -> tuple:
    pack, out, cache = args
    os.environ["ENIGMA_PACK_CACHE"] = cache
    r = build_pack(pack, out)
    return r.ok, [d.concise() for d in r.diagnostics]


def test_concurrent_builds_sharing_one_store_all_succeed_identically(tmp_path, store):
    pack = REPO / "packs" / "EnigmaDefault"
    plain = build_pack(pack, tmp_path / "plain", persist=False)
    outs = [tmp_path / f"o{i}" for i in range(4)]
    ctx = multiprocessing.get_context("spawn")
    with ctx.Pool(4) as pool:
        results = pool.map(_build_into, [(pack, o, os.environ["ENIGMA_PACK_CACHE"]) for o in outs])
    assert all(ok for ok, _ in results)
    for (_, diags), o in zip(results, outs):
        assert diags == [d.concise() for d in plain.diagnostics]
        assert tree(o) == tree(tmp_path / "plain")


_PROBE = r"""
import atexit, json, sys
atexit.register(lambda: print(json.dumps(sorted(m for m in ("lark", "networkx", "moderngl", "numpy") if m in sys.modules))))
from enigma_pack.cli import main
sys.argv = ["enigma-pack", "build", sys.argv[1], "-o", sys.argv[2], "--format", "concise"]
main()
"""


def test_a_build_served_from_the_cache_loads_no_parser_graph_or_gl_library(tmp_path, store):
    import subprocess

    env = dict(os.environ)
    pack = REPO / "packs" / "EnigmaDefault"
    first = subprocess.run([sys.executable, "-c", _PROBE, str(pack), str(tmp_path / "a")],
                           capture_output=True, text=True, env=env)
    assert first.returncode == 0, first.stderr
    assert '"lark"' in first.stdout.splitlines()[-1]  # a real build parses
    again = subprocess.run([sys.executable, "-c", _PROBE, str(pack), str(tmp_path / "b")],
                           capture_output=True, text=True, env=env)
    assert again.returncode == 0, again.stderr
    assert again.stdout.splitlines()[-1] == "[]"
    assert tree(tmp_path / "a") == tree(tmp_path / "b")


def test_an_output_already_up_to_date_is_left_alone_and_a_damaged_one_is_restored(tmp_path, store):
    pack = REPO / "packs" / "EnigmaDefault"
    out = tmp_path / "out"
    first = build_pack(pack, out)
    expected = tree(out)
    manifest = out / "manifest.json"
    before = manifest.stat().st_mtime_ns, manifest.stat().st_ino
    again = build_pack(pack, out)
    assert again.cached and again.ok
    assert (manifest.stat().st_mtime_ns, manifest.stat().st_ino) == before  # nothing written
    assert again.manifest.counts() == first.manifest.counts()
    assert again.manifest.data == first.manifest.data
    some = sorted(again.manifest.programs)[0]
    assert again.manifest.programs[some] == first.manifest.programs[some]
    assert [d.concise() for d in again.diagnostics] == [d.concise() for d in first.diagnostics]
    # Any change inside the output (an edit, a deletion, an extra file) makes the next build write it.
    victim = out / some
    victim.write_text("// broken by hand\n")
    (out / "programs" / "stray.fsh").write_text("x")
    repaired = build_pack(pack, out)
    assert repaired.cached
    assert tree(out) == expected
    victim.unlink()
    assert build_pack(pack, out).cached and tree(out) == expected


def test_a_pack_with_a_link_out_of_its_root_is_cached_and_the_link_is_part_of_the_key(tmp_path, store):
    import shutil

    pack = tmp_path / "pack"
    shutil.copytree(REPO / "tests" / "packs" / "iris_every", pack)
    outside = tmp_path / "outside.glsl"
    outside.write_text("float secret() { return 1.0; }\n")
    (pack / "shaders" / "leak.glsl").symlink_to(outside)
    first = build_pack(pack, tmp_path / "o1")
    assert not first.cached
    again = build_pack(pack, tmp_path / "o2")
    assert again.cached  # the escape is recorded before the key is made, so the key is stable
    assert [d.concise() for d in again.diagnostics] == [d.concise() for d in first.diagnostics]
    # Pointing the link elsewhere outside the root changes the key.
    other = tmp_path / "other.glsl"
    other.write_text("// other\n")
    (pack / "shaders" / "leak.glsl").unlink()
    (pack / "shaders" / "leak.glsl").symlink_to(other)
    assert not build_pack(pack, tmp_path / "o3").cached


def test_the_stat_index_is_bounded_too(tmp_path, monkeypatch):
    """Every pack folder built gets a stat-index entry; a CI building in a new temporary folder each
    run must not grow the index without end (it had no eviction: 112 MB after 20,000 fuzzed builds)."""
    import enigma_pack.resolve.cache as cache_mod

    monkeypatch.setattr(cache_mod, "INDEX_MAX_BYTES", 1_500)
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(tmp_path / "cache"))
    for i in range(12):
        pack = tmp_path / f"p{i}"
        (pack / "shaders").mkdir(parents=True)
        (pack / "shaders" / "composite.fsh").write_text(f"#version 330 core\n// {i}\n" + "// pad\n" * 40 + "void main() {}\n")
        assert build_pack(pack, tmp_path / f"o{i}").ok
    store = BuildStore.default().index
    sizes = [size for _, size, _ in store.entries()]
    assert 0 < sum(sizes) <= 1_500, sizes
    assert len(sizes) < 12, "every entry kept: nothing was evicted"
