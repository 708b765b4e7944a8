"""Every grammar in grammars/ is LALR without conflicts or terminal collisions (lark strict mode).

Production loads the grammars without ``strict`` (that needs ``interegular``, a test-only
dependency); this test loads each one through the module that owns it with strict mode forced on.
"""

from __future__ import annotations

from pathlib import Path

import lark
import pytest

from enigma_pack._paths import data_dir

LOADERS = {
    "expr": ("enigma_pack.parse.expr", "_parser"),
    "properties": ("enigma_pack.parse.properties", "_parser"),
    "ppline": ("enigma_pack.resolve.cpp", "_ppline_parser"),
    "ppexpr": ("enigma_pack.resolve.cpp", "_ppexpr_parser"),
    "directives": ("enigma_pack.resolve.directives", "_parser"),
    "boolexpr": ("enigma_pack.resolve.enabled", "_parser"),
    "blockentry": ("enigma_pack.resolve.materials", "_parser"),
}


def test_every_grammar_file_has_a_loader():
    files = {p.stem for p in data_dir("grammars").glob("*.lark")}
    assert files == set(LOADERS)


@pytest.mark.parametrize("name", sorted(LOADERS))
def test_grammar_is_strict_lalr(name, monkeypatch):
    import importlib

    module, attr = LOADERS[name]
    mod = importlib.import_module(module)
    loader = getattr(mod, attr)
    original_open = lark.Lark.open.__func__

    calls = []

    def strict_open(cls, grammar_filename, rel_to=None, **options):
        calls.append(Path(str(grammar_filename)).stem)
        assert options.get("parser") == "lalr", f"{name} is not loaded as LALR"
        options["strict"] = True
        options["cache"] = False  # a cached table would skip the strict checks
        return original_open(cls, grammar_filename, rel_to, **options)

    monkeypatch.setattr(lark.Lark, "open", classmethod(strict_open))
    real = getattr(loader, "__wrapped__", loader)
    parser = real()
    assert isinstance(parser, lark.Lark)
    assert calls == [name], "the loader must open its grammar file through Lark.open"
