"""``prepare_stage`` is remembered (in the process and in the cache folder) and the remembered
result is the computed one; a damaged entry is recomputed; ``ENIGMA_PACK_NO_CACHE`` writes nothing."""

from __future__ import annotations

from pathlib import Path

from enigma_pack.core.glsl import prepare
from enigma_pack.core.glsl.prepare import prepare_stage, prepare_stage_uncached

ROOT = Path(__file__).resolve().parent.parent


def _stages(tmp_path):
    from enigma_pack.build import build_pack

    out = tmp_path / "out"
    assert build_pack(ROOT / "packs" / "EnigmaDefault", out).ok
    for p in sorted((out / "programs").iterdir()):
        stage = {".vsh": "vertex", ".fsh": "fragment", ".csh": "compute", ".gsh": "geometry"}.get(p.suffix)
        if stage:
            yield p.read_text(encoding="utf-8"), stage


def _entries(cache: Path) -> list[Path]:
    return [p for p in cache.glob("prepared-*/*/*") if p.is_file()]


def test_remembered_preparation_is_the_computed_one(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(cache))
    monkeypatch.delenv("ENIGMA_PACK_NO_CACHE", raising=False)
    stages = list(_stages(tmp_path))
    assert len(stages) > 10
    for text, stage in stages:
        prepare._MEMORY.clear()
        first = prepare_stage(text, stage, shared_limit=32768)
        prepare._MEMORY.clear()
        again = prepare_stage(text, stage, shared_limit=32768)  # from the cache folder
        assert first == again == prepare_stage_uncached(text, stage, shared_limit=32768)
    assert len(_entries(cache)) >= len({t for t, _ in stages})
    # Another argument is another entry, not the same one.
    text, stage = stages[0]
    assert prepare_stage(text, stage, core=False) == prepare_stage_uncached(text, stage, core=False)


def test_a_damaged_entry_is_recomputed(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(cache))
    monkeypatch.delenv("ENIGMA_PACK_NO_CACHE", raising=False)
    text = "#version 330 core\nfloat unused() { return 1.0; }\nvoid main() {}\n"
    prepare._MEMORY.clear()
    good = prepare_stage(text, "fragment")
    (entry,) = _entries(cache)
    entry.write_bytes(entry.read_bytes()[:-7] + b"garbage")
    prepare._MEMORY.clear()
    assert prepare_stage(text, "fragment") == good == prepare_stage_uncached(text, "fragment")
    assert good.removed == ("unused",)


def test_no_cache_writes_nothing(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("ENIGMA_PACK_CACHE", str(cache))
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    prepare._MEMORY.clear()
    prepare_stage("#version 330 core\nvoid main() {}\n", "fragment")
    assert _entries(cache) == []
