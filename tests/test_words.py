"""The word-start searches of ``core/glsl/words.py`` equal the ``\\b`` patterns they replace, match for
match, on the flattened programs of shipped and test packs and on generated text; the compat
rewrite's declaration test equals its one-pattern form; the one-scan ``#define`` reading equals the
per-directive one. (The ``\\b`` forms are the oracle: a leading ``\\b`` made each search scan every
position, ~1 s of a large pack's source preparation.)"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enigma_pack.core.glsl import compat
from enigma_pack.core.glsl.unused import _defines_by_group, _defines_one_scan, mask_source
from enigma_pack.core.glsl.words import word_findall, word_finditer, word_search, word_sub
from helpers import flattened_programs

ROOT = Path(__file__).resolve().parent.parent

PATTERNS = [
    compat._TEXTURE_SAMPLER,
    compat._UNSIGNED_INT,
    compat._VARYING_OUT,
    compat._FTRANSFORM,
    compat._OUT_DECL,
    compat._MAIN,
    compat._indexed("gl_FragData"),
    compat._indexed("gl_TexCoord", 1),
    compat._indexed("gl_TextureMatrix"),
    re.compile(r"in\b"),
]


def _bounded(pattern: re.Pattern) -> re.Pattern:
    return re.compile(r"\b" + pattern.pattern, pattern.flags)


def _declared_oracle(text: str, name: str) -> bool:
    return re.search(r"\b(?:in|uniform|attribute|varying|out)\b[^;{}]*\b" + re.escape(name) + r"\b", text) is not None


def _check(text: str) -> None:
    for pattern in PATTERNS:
        oracle = _bounded(pattern)
        assert [m.span() for m in word_finditer(pattern, text)] == [m.span() for m in oracle.finditer(text)]
        assert word_findall(pattern, text) == oracle.findall(text)
        found, expected = word_search(pattern, text), oracle.search(text)
        assert (found and found.span()) == (expected and expected.span())
        assert word_sub(pattern, "<\\g<0>>", text) == oracle.sub("<\\g<0>>", text)
    for name in ("vaPosition", "chunkOffset", "iris_FragData0", "x"):
        assert compat._declared(text, name) == _declared_oracle(text, name), name
    groups = mask_source(text.split("\n")).groups
    scanned = _defines_one_scan(groups)
    if scanned is not None:
        assert scanned == _defines_by_group(groups)


def _packs() -> list[Path]:
    return [ROOT / "packs" / "EnigmaDefault", *sorted((ROOT / "tests" / "packs_vanilla").iterdir())]


@pytest.mark.parametrize("pack", _packs(), ids=lambda p: p.name)
def test_word_searches_equal_the_bounded_patterns_on_flattened_programs(pack, tmp_path):
    defines = 0
    for text in flattened_programs(pack, tmp_path / "out"):
        _check(text)
        # The compat rewrite's own view: the text with its comments and directives masked.
        _check(mask_source(text.split("\n")).text)
        defines += len(mask_source(text.split("\n")).defines)
    assert defines > 0 or pack.name != "EnigmaDefault"


_PIECES = st.sampled_from([
    " ", "\t", "\n", "\r", "\u00a0", "é", "_", "x", "1", ".", ";", "{", "}", "(", ")", "[", "]", "=", "\\",
    "out", "in", "uniform", "varying", "attribute", "vec4", "float", "x1", "vaPosition", "chunkOffset",
    "iris_FragData0", "sampler2D", "texture", "unsigned", "int", "ftransform", "main", "void",
    "gl_FragData", "gl_TexCoord", "gl_TextureMatrix", "[1]", "[ 0 ]", "flat", "highp",
    "#define", "#define A(x) x##y", "#", "//", "/*", "*/",
])


@settings(max_examples=600, deadline=None, derandomize=True, database=None)
@given(st.lists(_PIECES, max_size=40).map(" ".join), st.lists(_PIECES, max_size=30).map("".join))
def test_word_searches_equal_the_bounded_patterns_on_generated_text(spaced, packed):
    _check(spaced)
    _check(packed)


def test_a_word_inside_a_longer_name_is_not_a_match():
    text = "layout(location = 0) out vec4 c; xout vec4 d; _out vec4 e; éout vec4 f;"
    assert [m.group(2) for m in word_finditer(compat._OUT_DECL, text)] == ["c"]
    assert word_sub(compat._UNSIGNED_INT, "uint", "unsigned int a; myunsigned int b;") == "uint a; myunsigned int b;"
    assert compat._declared("uniform vec3 a, chunkOffset;", "chunkOffset")
    assert not compat._declared("uniform vec3 a; vec3 b = chunkOffset;", "chunkOffset")
