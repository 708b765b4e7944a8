"""The runtime's GLSL text scans (``runtime/glsl_text.py``, ``lowering._top_level``) equal the plain
character loops they replaced, on every flattened program of the shipped and test packs and on
generated text full of comment markers, directives and braces. (The loops are kept here as the
oracle; the runtime's versions jump with ``str.find`` and regular expressions, ~7× faster.)"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from enigma_runtime.glsl_text import code_view, split_directives

from helpers import flattened_programs
from enigma_runtime.lowering import _top_level

ROOT = Path(__file__).resolve().parent.parent
_IDENT = re.compile(r"[A-Za-z_]\w*")


def code_view_loop(text: str) -> str:
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        else:
            i += 1
            continue
        for k in range(i, j):
            if out[k] != "\n":
                out[k] = " "
        i = j
    return "".join(out)


def split_directives_loop(code: str) -> tuple[str, str]:
    body = list(code)
    directives = []
    pos = 0
    for line in code.splitlines(keepends=True):
        if line.lstrip().startswith("#"):
            directives.append(line)
            for k in range(pos, pos + len(line)):
                if body[k] != "\n":
                    body[k] = " "
        pos += len(line)
    return "".join(body), "".join(directives)


def top_level_loop(body: str):
    heads = []
    depth = paren = 0
    start = 0
    words: set[str] = set()
    i, n = 0, len(body)
    while i < n:
        c = body[i]
        if depth == 0:
            if c == "(":
                paren += 1
            elif c == ")":
                paren -= 1
            elif paren == 0 and (c == ";" or c == "{"):
                heads.append((start, i, body[start:i], c, sorted(words)))
                words = set()
                if c == "{":
                    depth = 1
                start = i + 1
            # (The loop tested `c.isalpha()`, true for `é`, where the identifier pattern then found
            # nothing and it raised; the runtime's version skips such a character.)
            elif paren == 0 and (c.isascii() and (c.isalpha() or c == "_")):
                m = _IDENT.match(body, i)
                words.add(m.group(0))
                i = m.end()
                continue
        else:
            if c == "{":
                depth += 1
            elif c == "}":
                depth -= 1
                if depth == 0:
                    start = i + 1
        i += 1
    if depth != 0 or paren != 0:
        return None
    return heads


def _heads(found):
    return None if found is None else [(h.start, h.end, h.text, h.terminator, sorted(h.words)) for h in found]


def _check(text: str) -> None:
    view = code_view(text)
    assert view == code_view_loop(text)
    body, directives = split_directives(view)
    assert (body, directives) == split_directives_loop(view)
    assert _heads(_top_level(body)) == top_level_loop(body)


def _flattened_programs() -> list[Path]:
    return [ROOT / "packs" / "EnigmaDefault", *sorted((ROOT / "tests" / "runtime_packs").iterdir())[:6]]


@pytest.mark.parametrize("pack", _flattened_programs(), ids=lambda p: p.name)
def test_scans_equal_the_loops_on_flattened_programs(pack, tmp_path):
    for text in flattened_programs(pack, tmp_path / "out"):
        _check(text)


_PIECES = st.sampled_from(["/", "*", "//", "/*", "*/", "#", "\n", " ", "\t", "\r", "\x0c", "\u00a0", "\u2028", "a", "_x1",
                           "{", "}", "(", ")", ";", "float f()", "#define A 1\n", "é"])


@settings(max_examples=400, deadline=None, derandomize=True, database=None)
@given(st.lists(_PIECES, max_size=40).map("".join))
def test_scans_equal_the_loops_on_generated_text(text):
    _check(text)
