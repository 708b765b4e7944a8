"""Turn a flattened program stage into the exact text a driver compiles: the one source preparation.

``enigma-pack lint`` (its "will it render" verdict) and the runtime both call :func:`prepare_stage`,
so on one driver and one selection the text lint compiles is byte-for-byte the text render compiles.
Every step keeps the line count, so driver line numbers stay lines of the flattened file, which the
manifest's source map (:mod:`enigma_pack.core.sourcemap`) turns into pack lines:

1. ``#line`` lines outside block comments are blanked: drivers then report lines of the flattened
   file whatever the GLSL version's ``#line`` numbering (Mesa, for one, prints source number 0 for
   semantic errors after ``#line N S``);
2. every ``#include`` word becomes ``#_nclude`` (same length, so columns hold): flattening resolved all
   real includes, and moderngl expands the text of one anywhere, comments included;
3. functions ``main`` cannot reach are removed, as Iris does before compiling ("Removing unused
   function …"); real packs keep helpers naming uniforms a program never declares
   (:mod:`.unused`);
4. compatibility-profile stages (``#version 120``, ``#version 400 compatibility``) are rewritten for
   the core context the runtime renders with (:mod:`.compat`);
5. given the driver's ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE``, a compute stage whose ``shared`` arrays
   exceed it keeps the largest of them in storage buffers instead (:mod:`.shared`), so a pack
   written for NVIDIA's 48 KiB links on llvmpipe's 32 KiB.
"""

from __future__ import annotations

import hashlib
import re
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

from ..store import Store, cache_disabled, files_fingerprint
from .compat import to_core
from .shared import SharedSpill, spill_shared
from .unused import remove_unused_functions

__all__ = ["PreparedStage", "defuse_pastes", "preparation_fingerprint", "prepare_stage", "prepare_stage_uncached",
           "prepare_text"]

_LINE_DIRECTIVE = re.compile(r"^[ \t]*#[ \t]*line\b")
_DEFINE = re.compile(r"^[ \t]*#[ \t]*define\b")
_INCLUDE_WORD = re.compile(r"#([ \t]*)include\b")
_COMMENT_TOKEN = re.compile(r"//|/\*")
_LINE_RESET = re.compile(r"^[ \t]*#[ \t]*line[ \t]+(\d+)[ \t]*$")


@dataclass(frozen=True, slots=True)
class PreparedStage:
    """One stage as compiled.

    Attributes:
        text: The text handed to the driver (same line count as the flattened stage).
        removed: Names of the unused functions that were removed, sorted.
        rewritten: Whether the stage was rewritten from the compatibility profile.
        rewrites: What that rewrite changed, one short phrase each.
        shared: For a compute stage over the driver's shared-memory limit, what was moved to storage
            buffers (the runtime binds one per :attr:`SharedSpill.arrays` entry); None when it fits
            or no limit was given.
    """

    text: str
    removed: tuple[str, ...] = ()
    rewritten: bool = False
    rewrites: tuple[str, ...] = ()
    shared: SharedSpill | None = None

    def numbered(self) -> str:
        """The text with line ``i`` being what the driver calls line ``i``.

        The compat rewrite inserts its declarations after ``#version`` and puts the rest back on its
        numbers with ``#line N``; this drops the inserted lines, so a driver column can be read off
        the line it names (Mesa's column fix-up).

        Examples:
            >>> PreparedStage("#version 330 core\\nout vec4 o;\\n#line 2\\nvoid main() {}", rewritten=True).numbered()
            '#version 330 core\\nvoid main() {}'
        """
        if not self.rewritten:
            return self.text
        lines = self.text.split("\n")
        for k, line in enumerate(lines):
            m = _LINE_RESET.match(line)
            if m:
                return "\n".join(lines[: int(m.group(1)) - 1] + lines[k + 1:])
        return self.text


def block_comment_starts(lines: list[str]) -> list[bool]:
    """For each line, whether it begins inside a ``/* … */`` comment (``//`` comments end at the line)."""
    inside = False
    out = []
    for line in lines:
        out.append(inside)
        if not inside and "/" not in line:
            continue
        i = 0
        while True:
            if inside:
                j = line.find("*/", i)
                if j < 0:
                    break
                inside, i = False, j + 2
            else:
                m = _COMMENT_TOKEN.search(line, i)
                if m is None or m.group() == "//":
                    break
                inside, i = True, m.end()
    return out


def _word_char(c: str) -> bool:
    return c.isalnum() or c == "_"


def defuse_pastes(line: str) -> str:
    """A ``#define`` line with each ``##`` beside a punctuator blanked, columns kept.

    Pasting an identifier and a ``(`` (``colors2_ ## a ## _to_ ## b ##(x)``, Alpha Piscium) makes no
    valid token: Mesa's preprocessor refuses the program, while the one Iris runs packs through (JCPP)
    re-reads the pasted text as the two tokens it was, which is what leaving them side by side gives.

    Examples:
        >>> defuse_pastes("#define f(a, x) g_ ## a ##(x)")
        '#define f(a, x) g_ ## a   (x)'
        >>> defuse_pastes("#define CAT(a, b) a ## b")
        '#define CAT(a, b) a ## b'
    """
    if "##" not in line:
        return line
    out = list(line)
    i = line.find("##")
    while i >= 0:
        right = line[i + 2:].lstrip(" \t")[:1]
        left = line[:i].rstrip(" \t")[-1:]
        if (right and right != "#" and not _word_char(right)) or (left and left != "#" and not _word_char(left)):
            out[i] = out[i + 1] = " "
        i = line.find("##", i + 2)
    return "".join(out)


def prepare_text(text: str) -> str:
    """Steps 1 and 2 only: ``#line`` lines blanked and ``#include`` words defused, lines and columns
    kept; also token pastes Iris's preprocessor accepts and Mesa's refuses (:func:`defuse_pastes`).

    Examples:
        >>> prepare_text("#version 330\\n#line 2 1\\n// see #include \\"a.glsl\\"\\nvoid main(){}\\n")
        '#version 330\\n\\n// see #_nclude "a.glsl"\\nvoid main(){}\\n'
        >>> prepare_text("/* a\\n#line 3 */ int x;")
        '/* a\\n#line 3 */ int x;'
    """
    lines = text.split("\n")
    in_comment = block_comment_starts(lines)
    lines = ["" if not in_comment[i] and _LINE_DIRECTIVE.match(ln) else
             defuse_pastes(ln) if not in_comment[i] and "##" in ln and _DEFINE.match(ln) else ln
             for i, ln in enumerate(lines)]
    return _INCLUDE_WORD.sub(lambda m: f"#{m.group(1)}_nclude", "\n".join(lines))


#: Prepared stages kept in this process (a render prepares every program once; lint twice).
_MEMORY: OrderedDict[str, PreparedStage] = OrderedDict()
_MEMORY_ENTRIES = 512
_FINGERPRINT: list[str] = []


def preparation_fingerprint() -> str:
    """Stands for this preparation's code (the files of ``core/glsl``): an edit is a new key, here
    and in every cache of what the prepared text gives (lint's driver results)."""
    if not _FINGERPRINT:
        _FINGERPRINT.append(files_fingerprint(Path(__file__).resolve().parent, suffixes=(".py",)))
    return _FINGERPRINT[0]


def prepare_stage(text: str, stage: str, *, remove_unused: bool = True, core: bool = True,
                  shared_limit: int | None = None) -> PreparedStage:
    """:func:`prepare_stage_uncached`, remembered: in this process and in the user's cache folder
    (``core.store``; off with ``$ENIGMA_PACK_NO_CACHE``), keyed by the text, the arguments and this
    code. A large pack's preparation is seconds of pure Python (Photon: ~4 s of a
    6 s preview render) and the same at every render and lint of an unchanged program.
    """
    key = hashlib.sha256("\0".join((
        preparation_fingerprint(), stage, str(remove_unused), str(core), str(shared_limit), text,
    )).encode("utf-8", "surrogatepass")).hexdigest()
    hit = _MEMORY.get(key)
    if hit is not None:
        _MEMORY.move_to_end(key)
        return hit
    store = None if cache_disabled() else Store("prepared", "1")
    if store is not None:
        hit = store.get_object(key, PreparedStage)
    if hit is None:
        hit = prepare_stage_uncached(text, stage, remove_unused=remove_unused, core=core, shared_limit=shared_limit)
        if store is not None and store.put_object(key, hit):
            store.evict()
    _MEMORY[key] = hit
    if len(_MEMORY) > _MEMORY_ENTRIES:
        _MEMORY.popitem(last=False)
    return hit


def prepare_stage_uncached(text: str, stage: str, *, remove_unused: bool = True, core: bool = True,
                   shared_limit: int | None = None) -> PreparedStage:
    """Prepare one flattened ``stage`` (``vertex``, ``fragment``, ``compute``, …) for compiling.

    Args:
        text: The stage as ``enigma-pack build`` flattened it.
        stage: Its stage name (the compat rewrite declares stage-specific inputs and outputs).
        remove_unused: Remove functions ``main`` cannot reach (Iris does; ``lint --keep-unused`` not).
        core: Rewrite compatibility-profile GLSL for a core context (the runtime's context).
        shared_limit: The driver's ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE``; a compute stage over it
            gets its largest ``shared`` arrays moved to storage buffers (None: never).

    Examples:
        >>> p = prepare_stage_uncached(
        ...     "#version 330 core\\n#line 2 1\\nfloat f() { return 1.0; }\\nvoid main() {}\\n", "fragment")
        >>> p.text, p.removed, p.rewritten
        ('#version 330 core\\n\\n\\nvoid main() {}\\n', ('f',), False)
    """
    out = prepare_text(text)
    removed: list[str] = []
    if remove_unused:
        stripped, removed = remove_unused_functions(out)
        if stripped.count("\n") != out.count("\n"):
            # The source map counts lines of the flattened file; a transform that moves lines would
            # make every mapped diagnostic wrong: a bug in the transform, not in the pack.
            raise RuntimeError("remove_unused_functions changed the line count of the source")
        out = stripped
    rewritten, rewrites = False, ()
    if core:
        result = to_core(out, stage)
        if result.changed:
            out, rewritten, rewrites = result.text, True, tuple(result.rewrites)
    shared = None
    if shared_limit is not None and stage == "compute":
        out, shared = spill_shared(out, shared_limit)
        if shared is not None and rewritten:
            # Lines the compat rewrite added after `#version` (and its `#line`) are not the pack's.
            shared = shared.shifted(text.count("\n") - out.count("\n"))
    return PreparedStage(out, tuple(sorted(removed)), rewritten, rewrites, shared)
