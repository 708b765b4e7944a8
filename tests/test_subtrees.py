"""The include-subtree memo (``resolve/cpp/subtrees.py``) changes nothing but the work done.

Every stage flattened with the memo must equal the same stage flattened without it — text, source
map, active lines, expanded text, the macro table (its order too), the included files and every
diagnostic — for every test pack and shipped pack, and for crafted headers whose result depends on
the state they start in (macro values, outer macro bodies, budgets, depth) or that the memo must
refuse (unbalanced conditionals, ``##``, ``#version``). Where it should replay, the replays are
counted.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from enigma_pack.core.diagnostics import Diagnostics
from enigma_pack.core.lines import split_lines
from enigma_pack.resolve import flatten as flatten_mod
from enigma_pack.resolve.flatten import flatten_stage, subtree_store
from enigma_pack.resolve.includes import IncludeGraph
from enigma_pack.resolve.macros import STAGE_MACROS, stage_macros, standard_macros

ROOT = Path(__file__).resolve().parent.parent
PACK_DIRS = sorted(
    [p for d in ("packs", "packs_iris", "packs_vanilla", "broken", "runtime_packs") for p in (ROOT / "tests" / d).iterdir()
     if p.is_dir()]
    + [ROOT / "packs" / "EnigmaDefault"]
)


def _fields(fs, diags: Diagnostics):
    if fs is None:
        return None, [repr(d) for d in diags]
    return (
        fs.text, fs.segments, fs.files, [(sl.text, sl.path, sl.line) for sl in fs.lines], fs.expanded,
        list(fs.macros.items()), fs.included,
    ), [repr(d) for d in diags]


def _both(files: dict[str, str], stages: list[str], env: dict | None = None):
    """Flatten ``stages`` without and with one shared memo; assert equal; return the memo's store."""
    env = env if env is not None else standard_macros()
    graph = IncludeGraph.build(stages, files.get, lambda p: p in files, Diagnostics())

    def lines(path: str) -> list[str]:
        return split_lines(files[path])

    store = subtree_store(graph, lines, [*env, *STAGE_MACROS.values()])
    store.codes = set()
    for stage in stages:
        defines = {**env, **stage_macros("fragment")}
        d1, d2 = Diagnostics(), Diagnostics()
        plain = _fields(flatten_stage(stage, graph, lines, defines, False, d1, {}), d1)
        memo = _fields(flatten_stage(stage, graph, lines, defines, False, d2, {}, store), d2)
        assert memo == plain, stage
        store.codes.update(d.code for d in d1)
    return store


def _resolve_stages(pack: Path, memo: bool, monkeypatch):
    from enigma_pack.build import resolve

    monkeypatch.setattr(flatten_mod, "SUBTREE_MEMO", memo)
    resolved, diags = resolve(pack)
    stages = {}
    if resolved is not None:
        for key, pb in resolved.programs.items():
            for stage, fs in pb.stages.items():
                stages[(key, stage)] = _fields(fs, Diagnostics())[0]
    return stages, [repr(d) for d in diags]


@pytest.mark.parametrize("pack", PACK_DIRS, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_every_pack_flattens_the_same_with_the_memo(pack, monkeypatch):
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    monkeypatch.setenv("ENIGMA_PACK_JOBS", "1")
    assert _resolve_stages(pack, True, monkeypatch) == _resolve_stages(pack, False, monkeypatch)


def _synthetic(root: Path, **shape) -> Path:
    """The benchmarks' synthetic pack (deep guarded headers) at ``root``."""
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        from synthetic_pack import generate
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return generate(root, **shape)


def _count_stores(monkeypatch) -> list:
    """The subtree stores the resolver makes from now on, in order (to read their counts)."""
    import enigma_pack.resolve.resolver as resolver

    stores = []
    real = flatten_mod.subtree_store

    def counting(*a, **k):
        stores.append(real(*a, **k))
        return stores[-1]

    monkeypatch.setattr(resolver, "subtree_store", counting)
    return stores


def test_synthetic_pack_flattens_the_same_and_replays(tmp_path, monkeypatch):
    pack = _synthetic(tmp_path / "syn", programs=24, depth=6, width=4)
    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    monkeypatch.setenv("ENIGMA_PACK_JOBS", "1")
    stores = _count_stores(monkeypatch)
    with_memo = _resolve_stages(pack, True, monkeypatch)
    assert with_memo == _resolve_stages(pack, False, monkeypatch)
    assert stores and stores[0].hits > 0 and stores[0].misses > 0  # shared guarded headers are replayed


# ---------------------------------------------------------------------------- crafted headers

MAIN = '#version 330\n{body}\nvoid main() {{}}\n'


def _prog(body: str) -> str:
    return MAIN.format(body=body)


def test_a_header_under_different_macro_values_gives_each_its_own_result():
    store = _both({
        "shaders/a.fsh": _prog('#define MODE 1\n#include "/lib/h.glsl"\n#undef MODE\n#define MODE 2\n#include "/lib/h.glsl"\n'
                               '#include "/lib/h.glsl"'),
        "shaders/b.fsh": _prog('#define MODE 2\n#include "/lib/h.glsl"'),
        "shaders/lib/h.glsl": "#if MODE == 1\nfloat one;\n#else\nfloat two_ = MODE;\n#endif\n",
    }, ["shaders/a.fsh", "shaders/b.fsh"])
    # The second MODE 2 include in a replays; b's MODE 2 is another definition (its origin differs).
    assert store.hits == 1


def test_an_outer_macro_body_is_part_of_the_state():
    # `h.glsl` names only F; F's body reads SCALE, whose value differs: the replay must not happen.
    store = _both({
        "shaders/a.fsh": _prog('#define SCALE 2.0\n#define F(x) (x * SCALE)\n#include "/lib/h.glsl"'),
        "shaders/b.fsh": _prog('#define SCALE 3.0\n#define F(x) (x * SCALE)\n#include "/lib/h.glsl"'),
        "shaders/c.fsh": _prog('#define SCALE 3.0\n#define F(x) (x * SCALE)\n#include "/lib/h.glsl"'),
        "shaders/lib/h.glsl": "float y = F(1.0);\n",
    }, ["shaders/a.fsh", "shaders/b.fsh", "shaders/c.fsh"])
    assert store.hits == 0  # each program defines its own F (another origin): no replay is equal


def test_guards_defined_earlier_are_state():
    _both({
        "shaders/a.fsh": _prog('#include "/lib/x.glsl"\n#include "/lib/y.glsl"'),
        "shaders/b.fsh": _prog('#include "/lib/y.glsl"\n#include "/lib/x.glsl"'),
        "shaders/lib/x.glsl": '#ifndef X_H\n#define X_H\n#include "/lib/z.glsl"\nfloat x;\n#endif\n',
        "shaders/lib/y.glsl": '#ifndef Y_H\n#define Y_H\n#include "/lib/z.glsl"\nfloat y;\n#endif\n',
        "shaders/lib/z.glsl": '#ifndef Z_H\n#define Z_H\nfloat z;\n#endif\n',
    }, ["shaders/a.fsh", "shaders/b.fsh"])


def test_diagnostics_of_a_replayed_header_are_replayed_and_deduplicated_in_their_context():
    store = _both({
        "shaders/a.fsh": _prog('#define K 1\n#include "/lib/w.glsl"\n#include "/lib/w.glsl"'),
        "shaders/b.fsh": _prog('#include "/lib/w.glsl"'),
        "shaders/c.fsh": _prog('#include "/lib/w.glsl"\n#include "/lib/w.glsl"'),
        "shaders/lib/w.glsl": "#warning careful\n#define K 2\n#frob\nfloat w;\n",
    }, ["shaders/a.fsh", "shaders/b.fsh", "shaders/c.fsh"])
    assert {"EP197", "EP126", "EP128"} <= store.codes and store.hits >= 1


def test_unbalanced_headers_pasting_and_version_are_not_memoised():
    store = _both({
        "shaders/a.fsh": _prog('#include "/lib/open.glsl"\nold();\n#else\nnew();\n#endif\n#include "/lib/paste.glsl"\n'
                               '#include "/lib/ver.glsl"'),
        "shaders/b.fsh": _prog('#include "/lib/open.glsl"\n#endif\n#include "/lib/paste.glsl"\n#include "/lib/ver.glsl"'),
        "shaders/lib/open.glsl": "#if MC_VERSION < 11300\n",
        "shaders/lib/paste.glsl": "#define CAT(a, b) a##b\nfloat CAT(x, y);\n",
        "shaders/lib/ver.glsl": "#version 120\nfloat v = __VERSION__;\n",
    }, ["shaders/a.fsh", "shaders/b.fsh"])
    assert store.hits == 0 and "EP136" in store.codes
    assert store.reach("shaders/lib/open.glsl") is None and store.reach("shaders/lib/paste.glsl") is None


def test_redefinitions_name_the_definition_in_effect():
    store = _both({
        "shaders/a.fsh": _prog('#define V 1\n#include "/lib/r.glsl"'),
        "shaders/b.fsh": _prog('#define V 1\n#include "/lib/r.glsl"'),
        "shaders/c.fsh": _prog('#include "/lib/r.glsl"\n#include "/lib/r.glsl"'),
        "shaders/lib/r.glsl": "#define V 2\nfloat r = V;\n",
    }, ["shaders/a.fsh", "shaders/b.fsh", "shaders/c.fsh"])
    assert "EP126" in store.codes


def test_the_stage_line_budget_holds_across_replays(monkeypatch):
    monkeypatch.setenv("ENIGMA_PACK_MAX_STAGE_LINES", "40")
    body = "\n".join(f"float h{i};" for i in range(10))
    store = _both({
        "shaders/a.fsh": _prog("\n".join('#include "/lib/h.glsl"' for _ in range(6))),
        "shaders/b.fsh": _prog('#include "/lib/h.glsl"\n#include "/lib/h.glsl"'),
        "shaders/lib/h.glsl": '#include "/lib/g.glsl"\n' + body + "\n",
        "shaders/lib/g.glsl": "float g;\n",
    }, ["shaders/b.fsh", "shaders/a.fsh"])
    assert "EP205" in store.codes and store.hits >= 1


def _chain(length: int) -> dict[str, str]:
    """Headers d0 … d{length}, each including the next."""
    files = {f"shaders/lib/d{i}.glsl": f'#include "/lib/d{i + 1}.glsl"\nfloat d{i};\n' for i in range(length)}
    files[f"shaders/lib/d{length}.glsl"] = "float bottom;\n"
    return files


def test_the_include_depth_limit_holds_across_replays():
    files = _chain(110)
    files["shaders/a.fsh"] = _prog('#include "/lib/d30.glsl"')
    files["shaders/b.fsh"] = _prog('#include "/lib/d0.glsl"')
    files["shaders/c.fsh"] = _prog('#include "/lib/d5.glsl"')
    files["shaders/d.fsh"] = _prog('#include "/lib/d30.glsl"')
    store = _both(files, ["shaders/a.fsh", "shaders/b.fsh", "shaders/c.fsh", "shaders/d.fsh"])
    assert "EP132" in store.codes and store.hits >= 1


def test_a_chain_of_thousands_of_includes_is_reported_not_a_recursion_error():
    files = _chain(3000)
    files["shaders/a.fsh"] = _prog('#include "/lib/d0.glsl"')
    files["shaders/b.fsh"] = _prog('#include "/lib/d2950.glsl"')
    store = _both(files, ["shaders/a.fsh", "shaders/b.fsh"])
    assert "EP132" in store.codes and store.height("shaders/lib/d0.glsl") == 3001


def test_expansion_bounds_are_not_replayed_into_another_budget():
    bomb = "#define A0 x\n" + "".join(f"#define A{i} A{i - 1} A{i - 1}\n" for i in range(1, 19))
    store = _both({
        "shaders/a.fsh": _prog('#include "/lib/bomb.glsl"\n#include "/lib/use.glsl"\n#include "/lib/use.glsl"'),
        "shaders/b.fsh": _prog('#include "/lib/bomb.glsl"\n#include "/lib/use.glsl"'),
        "shaders/lib/bomb.glsl": bomb,
        "shaders/lib/use.glsl": "float u = A16;\nfloat v = A18;\n",
    }, ["shaders/a.fsh", "shaders/b.fsh"])
    assert "EP133" in store.codes


def test_builds_with_and_without_the_memo_write_the_same_files(tmp_path, monkeypatch):
    from enigma_pack.build import build_pack

    monkeypatch.setenv("ENIGMA_PACK_NO_CACHE", "1")
    outs = []
    for memo in (False, True):
        monkeypatch.setattr(flatten_mod, "SUBTREE_MEMO", memo)
        out = tmp_path / f"out{int(memo)}"
        assert build_pack(ROOT / "packs" / "EnigmaDefault", out).ok
        outs.append({p.relative_to(out): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()})
    assert outs[0] == outs[1]


def test_watch_keeps_entries_across_builds_and_an_edit_invalidates_its_includers(tmp_path, monkeypatch):
    """watch's cache keeps the memo's entries: after a header edit the next build replays the
    headers that did not change and re-records the edited one's includers, and equals a fresh build."""
    import shutil

    from enigma_pack.build import resolve
    from enigma_pack.resolve.cache import BuildCache

    pack = _synthetic(tmp_path / "syn", programs=16, depth=5, width=3)
    monkeypatch.setenv("ENIGMA_PACK_JOBS", "1")
    stores = _count_stores(monkeypatch)
    cache = BuildCache()
    resolve(pack, cache=cache)
    first_recorded = stores[-1].misses
    header = pack / "shaders" / "lib" / "l1_0.glsl"
    header.write_text(header.read_text().replace("* 1.0", "* 1.5") + "\nfloat edited_ = 1.0;\n")
    cache.values.clear()  # every stage flattened again: only the memo's entries remain
    watched, _ = resolve(pack, cache=cache)
    second = stores[-1]
    assert second.hits > 0 and 0 < second.misses < first_recorded

    fresh_dir = tmp_path / "fresh"
    shutil.copytree(pack, fresh_dir)
    monkeypatch.setattr(flatten_mod, "SUBTREE_MEMO", False)
    fresh, _ = resolve(fresh_dir)
    rows = lambda r: {(k, st): (fs.text.replace(str(fresh_dir), str(pack)), fs.segments, fs.expanded)  # noqa: E731
                      for k, pb in r.programs.items() for st, fs in pb.stages.items()}
    assert rows(watched) == rows(fresh)
    assert any("edited_" in fs.text for pb in watched.programs.values() for fs in pb.stages.values())
