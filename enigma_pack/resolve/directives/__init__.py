"""Comment and const directives of preprocessed GLSL turned into draw buffers, render state and settings.

Input is the preprocessed *active* source of one program stage: the verbatim lines (comments kept,
inactive code removed, each with its real pack file and line) and, for const directives, the same lines
with macros expanded. Two kinds of directive are read, the way Iris reads them:

* comment directives in fragment sources — ``/* RENDERTARGETS: 0,3 */``, ``/* DRAWBUFFERS:03 */`` and the
  seed's ``DEPTH_TEST``, ``DEPTH_WRITE``, ``CULLFACE``, ``BLEND`` — found by a text search, not a parse;
* const directives — ``const int colortex0Format = RGBA16F;`` and friends — found by a line scan and
  dispatched by name to pack-wide settings (:class:`DirectiveState`) or per-program ones
  (:func:`program_directives`).

Value bodies are parsed with ``grammars/directives.lark``. Where Iris is stricter than the meaning
requires (spaces in ``RENDERTARGETS``, ``const int shadowDistance``), the meaning is accepted and a
warning says what Iris would do.

Modules: :mod:`.text` (the value grammar and positions), :mod:`.comment` (comment directives),
:mod:`.consts` (the const-directive scan and its application) and :mod:`.table` (the names and what
they set).
"""

from __future__ import annotations

from .comment import CommentDirectives, DirectiveMatch, find_comment_directive, read_comment_directives
from .consts import (
    ConstDirective,
    DirectiveState,
    apply_const_directives,
    program_directives,
    scan_const_directives,
)
from .text import BLEND_OPS, CULL_FACES, DEPTH_TESTS, MAX_COLOR_BUFFERS
from .text import _parser as _parser  # the grammar loader, for tests/test_grammars.py

__all__ = [
    "BLEND_OPS",
    "CULL_FACES",
    "DEPTH_TESTS",
    "MAX_COLOR_BUFFERS",
    "CommentDirectives",
    "ConstDirective",
    "DirectiveMatch",
    "DirectiveState",
    "apply_const_directives",
    "find_comment_directive",
    "program_directives",
    "read_comment_directives",
    "scan_const_directives",
]
