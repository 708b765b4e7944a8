"""Turn a compute stage whose ``shared`` arrays exceed the driver's limit into one that keeps the
largest of them in a per-work-group slice of a shader storage buffer, every line kept.

A compute program's ``shared`` variables must fit ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE``: 49152
bytes on NVIDIA, 32768 (the GL minimum) on Mesa's llvmpipe and others, so a pack written on NVIDIA
can fail to link elsewhere ("Too much shared memory used"). :func:`spill_shared` sizes the top-level
``shared`` declarations (scalar, vector and matrix types of ``float``/``double``/``int``/``uint``/
``bool``, arrays of any depth, several names per declaration; std430 sizes, a ``vec3`` element
counting 16 bytes as drivers count it) and, when they exceed the limit, moves the largest arrays
until the rest fits. Each moved array ``T name[N][M]`` becomes, in place of its declaration, a block

    layout(std430, binding = B) coherent buffer EnigmaShared_name { T enigma_shared_name[][N][M]; };

and every use of ``name`` (outside comments; ``#define`` bodies included) becomes
``enigma_shared_name[WG]`` with ``WG`` the flat work-group index
``gl_WorkGroupID.x + gl_NumWorkGroups.x * (gl_WorkGroupID.y + gl_NumWorkGroups.y * gl_WorkGroupID.z)``.
That is a postfix expression of the array's own type, so indexing, ``.length()``, passing it (or a
row of it) to a function and assignments read exactly as before, whatever the operators around it.
The caller binds, before each dispatch, a buffer of (work groups × :attr:`SpilledArray.slice_bytes`)
at :attr:`SpilledArray.binding`. Because ``barrier()`` orders shared memory only, each
``barrier();`` becomes ``{ memoryBarrierBuffer(); barrier(); }`` and each
``memoryBarrierShared();`` ``{ memoryBarrierShared(); memoryBarrierBuffer(); }``.

Replacements stay on their lines, so no ``#line`` is needed: driver line numbers remain lines of
the flattened file. Bindings are chosen from the text alone (the highest below 16 no
``binding = n`` of the text names; the runtime binds a pack's ``bufferObject.<i>`` at ``i``), so
lint and the runtime pick the same. Nothing changes when the stage fits, when a size cannot be
read, when the stage is older than GLSL 4.30, when an array is also the name of a local (it cannot
be renamed safely), or when the scalars alone exceed the limit: then the driver's link error stays.
"""

from __future__ import annotations

import ast
import bisect
import re
from dataclasses import dataclass

from .unused import mask_line, mask_source

__all__ = ["GL_MINIMUM_SHARED", "NVIDIA_SHARED", "SharedSpill", "SharedVariable", "SpilledArray",
           "shared_variables", "spill_shared", "type_size"]

#: ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` every GL 4.3 driver offers at least (llvmpipe's value).
GL_MINIMUM_SHARED = 32768
#: NVIDIA's ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE``, what packs are usually written against.
NVIDIA_SHARED = 49152

#: Bindings are taken from here down (GL_MAX_COMPUTE_SHADER_STORAGE_BLOCKS is 16 on llvmpipe).
_BINDINGS = 16
_WORK_GROUP = "gl_WorkGroupID.x + gl_NumWorkGroups.x * (gl_WorkGroupID.y + gl_NumWorkGroups.y * gl_WorkGroupID.z)"

_QUALIFIERS = r"(?:(?:highp|mediump|lowp|precise|coherent|volatile|restrict)\s+)*"
_TYPE = r"(?:float|double|int|uint|bool|[biud]?vec[234]|d?mat[234](?:x[234])?)"
_DECLARATION = re.compile(r"shared\s+" + _QUALIFIERS + r"(" + _TYPE + r")\b\s*((?:\[[^\[\];]*\]\s*)*)([^;]*);")
_DECLARATOR = re.compile(r"\s*([A-Za-z_]\w*)\s*((?:\[[^\[\];]*\]\s*)*)\s*$")
_DIMENSION = re.compile(r"\[([^\[\]]*)\]")
_SHARED_WORD = re.compile(r"shared\b")
_VERSION = re.compile(r"^[ \t]*#[ \t]*version[ \t]+(\d+)", re.MULTILINE)
_DEFINE = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)(\([^)]*\))?")
_OBJECT_DEFINE = re.compile(r"^\s*#\s*define\s+([A-Za-z_]\w*)(?!\()\s+(.*?)\s*$")
_CONST = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?(?:int|uint)\s+([A-Za-z_]\w*)\s*=\s*([^;,]+);")
_BINDING = re.compile(r"binding\s*=\s*(\w+)")
_BARRIER = re.compile(r"barrier[ \t]*\([ \t]*\)[ \t]*;")
_SHARED_BARRIER = re.compile(r"memoryBarrierShared[ \t]*\([ \t]*\)[ \t]*;")
_INT_LITERAL = re.compile(r"\b(0[xX][0-9a-fA-F]+|\d+)[uU]?\b")
_IDENT = re.compile(r"[A-Za-z_]\w*")
_LOCAL_SIZE = re.compile(r"layout\s*\(([^)]*local_size_[xyz][^)]*)\)\s*in\s*;")
_LOCAL_AXIS = re.compile(r"local_size_([xyz])\s*=\s*([^,)\s]+)")
_WORK_GROUP_SIZE = re.compile(r"\bgl_WorkGroupSize\s*\.\s*([xyz])\b")
# Words that may stand right before a use of a variable (anything else before it declares a name).
_EXPRESSION_WORDS = frozenset(("return", "else", "case", "do"))


def _words(pattern: re.Pattern, text: str):
    """Matches of ``pattern`` (which starts with an identifier) not inside a longer name or after ``.``.

    The boundary is checked by hand: a leading look-behind keeps the regex engine from scanning for
    the literal, many times slower on the 200 KB stages real packs flatten to.
    """
    for m in pattern.finditer(text):
        before = text[m.start() - 1] if m.start() else " "
        if not (before.isalnum() or before in "_."):
            yield m


@dataclass(frozen=True, slots=True)
class SharedVariable:
    """One name of a top-level ``shared`` declaration.

    Attributes:
        name: The variable.
        type: Its element type (``vec3``).
        dims: Its array sizes, outermost first (``()`` for a scalar).
        size: Bytes it takes (std430).
        line: The 1-based line its declaration starts on.
    """

    name: str
    type: str
    dims: tuple[int, ...]
    size: int
    line: int


@dataclass(frozen=True, slots=True)
class SpilledArray:
    """A ``shared`` array moved to a storage buffer.

    Attributes:
        name: The array's name in the pack.
        binding: The storage-buffer binding its block uses.
        slice_bytes: Bytes of the buffer per work group (the std430 size of the array).
        line: The 1-based line of its declaration.
    """

    name: str
    binding: int
    slice_bytes: int
    line: int


@dataclass(frozen=True, slots=True)
class SharedSpill:
    """What :func:`spill_shared` found for a stage whose ``shared`` data exceeds the limit.

    Attributes:
        declared: Bytes of shared memory the stage declares (std430).
        limit: The driver's limit it exceeds.
        arrays: The arrays moved to storage buffers (empty when none could be).
        reason: Why nothing was moved (empty when something was).
        line: The 1-based line of the largest declaration (where a diagnostic points).

    Line numbers are lines of the text given to :func:`spill_shared` (of the flattened stage once
    :func:`~enigma_pack.core.glsl.prepare.prepare_stage` has made them so).
    """

    declared: int
    limit: int
    arrays: tuple[SpilledArray, ...] = ()
    reason: str = ""
    line: int = 1

    def shifted(self, lines: int) -> SharedSpill:
        """The same record with every line number moved by ``lines``."""
        arrays = tuple(SpilledArray(a.name, a.binding, a.slice_bytes, a.line + lines) for a in self.arrays)
        return SharedSpill(self.declared, self.limit, arrays, self.reason, self.line + lines)

    @property
    def kept(self) -> int:
        """Bytes of shared memory left after the move."""
        return self.declared - sum(a.slice_bytes for a in self.arrays)


def _scalar(kind: str) -> int:
    return 8 if kind == "double" or kind.startswith("d") else 4


def _layout(type_name: str) -> tuple[int, int]:
    """(size, alignment) of a non-array GLSL type in std430.

    Examples:
        >>> _layout("float"), _layout("vec3"), _layout("mat3"), _layout("mat2"), _layout("dvec3")
        ((4, 4), (12, 16), (48, 16), (16, 8), (24, 32))
    """
    m = re.fullmatch(r"(d?)mat([234])(?:x([234]))?", type_name)
    if m:
        columns, rows = int(m.group(2)), int(m.group(3) or m.group(2))
        _, column_align = _layout(f"{m.group(1)}vec{rows}")
        return columns * column_align, column_align
    m = re.fullmatch(r"([biud]?)vec([234])", type_name)
    if m:
        n, scalar = int(m.group(2)), _scalar(m.group(1))
        return n * scalar, (2 if n == 2 else 4) * scalar
    scalar = _scalar(type_name)
    return scalar, scalar


def type_size(type_name: str, dims: tuple[int, ...]) -> int:
    """Bytes of ``type_name`` with array sizes ``dims`` in std430 (array strides rounded up to the
    element's alignment, so an array of ``vec3`` takes 16 bytes an element).

    Examples:
        >>> type_size("vec3", (256, 9)), type_size("float", (1024,)), type_size("vec3", ())
        (36864, 4096, 12)
    """
    size, align = _layout(type_name)
    if not dims:
        return size
    stride = -(-size // align) * align
    count = 1
    for d in dims:
        count *= d
    return stride * count


def _literal(m: re.Match) -> str:
    digits = m.group(1)
    if digits[:2] in ("0x", "0X"):
        return str(int(digits, 16))
    if len(digits) > 1 and digits.startswith("0"):
        return str(int(digits, 8)) if all(c in "01234567" for c in digits) else digits
    return digits


def _evaluate(expr: str, names: dict[str, str], depth: int = 0) -> int | None:
    """The value of an integer constant expression (literals, `#define`s, `const int`s), or None.

    Examples:
        >>> _evaluate("N * 2u + 0x10", {"N": "(4 << 2)"}), _evaluate("M", {}), _evaluate("010 / 3", {})
        (48, None, 2)
    """
    if depth > 8:
        return None
    text = _INT_LITERAL.sub(_literal, expr)
    for word in set(_IDENT.findall(text)) - {"int", "uint"}:
        if word not in names:
            return None
        value = _evaluate(names[word], names, depth + 1)
        if value is None:
            return None
        text = re.sub(rf"\b{word}\b", f"({value})", text)
    text = text.replace("/", "//")
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError:
        return None
    return _eval_node(tree.body)


_BINARY = {ast.Add: lambda a, b: a + b, ast.Sub: lambda a, b: a - b, ast.Mult: lambda a, b: a * b,
           ast.FloorDiv: lambda a, b: a // b if b else None, ast.Mod: lambda a, b: a % b if b else None,
           ast.LShift: lambda a, b: a << b if 0 <= b < 32 else None,
           ast.RShift: lambda a, b: a >> b if b >= 0 else None,
           ast.BitAnd: lambda a, b: a & b, ast.BitOr: lambda a, b: a | b, ast.BitXor: lambda a, b: a ^ b}


def _eval_node(node) -> int | None:
    if isinstance(node, ast.Constant) and type(node.value) is int:
        return node.value
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
        value = _eval_node(node.operand)
        return None if value is None else (-value if isinstance(node.op, ast.USub) else value)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        a, b = _eval_node(node.left), _eval_node(node.right)
        return None if a is None or b is None else _BINARY[type(node.op)](a, b)
    if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("int", "uint")
            and len(node.args) == 1 and not node.keywords):
        return _eval_node(node.args[0])
    return None


@dataclass(frozen=True, slots=True)
class _Statement:
    start: int  # offset of `shared`
    end: int  # offset just past the `;`
    head: str  # `shared [qualifiers] type[dims]`, whitespace collapsed
    variables: tuple[SharedVariable, ...]
    declarators: tuple[str, ...]  # each name's text (`a[4]`), for the names kept shared


@dataclass(frozen=True, slots=True)
class _Scan:
    statements: tuple[_Statement, ...]
    complete: bool  # every top-level `shared` declaration was read and sized
    names: dict[str, str]  # constants for sizes and bindings


def _line_starts(text: str) -> list[int]:
    return [0] + [m.end() for m in re.finditer("\n", text)]


def _squeeze(text: str) -> str:
    return " ".join(text.split())


def _scan(text: str, masked: str, directive_lines: list[str]) -> _Scan:
    """The top-level ``shared`` declarations of ``masked`` (comments and directives blanked)."""
    names: dict[str, str] = {}
    for line in directive_lines:
        m = _OBJECT_DEFINE.match(line)
        if m:
            names[m.group(1)] = m.group(2)
    for m in _CONST.finditer(masked):
        names.setdefault(m.group(1), m.group(2))
    # `gl_WorkGroupSize` is the declared local size (packs size shared arrays by it).
    local = {axis: "1" for axis in "xyz"}
    for m in _LOCAL_SIZE.finditer(masked):
        for axis, value in _LOCAL_AXIS.findall(m.group(1)):
            local[axis] = value
    for axis, value in local.items():
        names[f"gl_WorkGroupSize_{axis}"] = value
    starts = _line_starts(text)
    statements: list[_Statement] = []
    complete = True
    depth, pos = 0, 0
    for m in _words(_SHARED_WORD, masked):
        depth += masked.count("{", pos, m.start()) - masked.count("}", pos, m.start())
        pos = m.start()
        j = m.start() - 1
        while j >= 0 and masked[j] in " \t\r\n":
            j -= 1
        if depth != 0 or (j >= 0 and masked[j] in "(,"):  # `layout(shared)` of a uniform block
            continue
        d = _DECLARATION.match(masked, m.start())
        if d is None:
            complete = False
            continue
        type_name, type_dims = d.group(1), d.group(2)
        line = bisect.bisect_right(starts, m.start())
        variables, declarators = [], []
        for part in d.group(3).split(","):
            p = _DECLARATOR.match(part)
            dims = [_evaluate(_WORK_GROUP_SIZE.sub(r"gl_WorkGroupSize_\1", x), names)
                    for x in _DIMENSION.findall(p.group(2) + type_dims)] if p else [None]
            if p is None or any(x is None or x < 1 for x in dims):
                complete = False
                break
            dims_t = tuple(int(x) for x in dims)  # type: ignore[arg-type]
            variables.append(SharedVariable(p.group(1), type_name, dims_t, type_size(type_name, dims_t), line))
            declarators.append(_squeeze(part))
        else:
            statements.append(_Statement(m.start(), d.end(), _squeeze(masked[m.start():d.start(3)]),
                                         tuple(variables), tuple(declarators)))
    return _Scan(tuple(statements), complete, names)


@dataclass(frozen=True, slots=True)
class _Code:
    """The text with comments blanked and preprocessor lines blanked except ``#define`` bodies.

    Attributes:
        text: That text (same offsets as the source; a body's line-continuing ``\\`` blanked too).
        directives: The comment-free directive lines.
        segments: Offsets where a run of code starts (a ``#define`` body, the code after a directive):
            a token before one does not belong to what follows it.
        params: Segment start -> the parameters of the macro whose body it is.
    """

    text: str
    directives: tuple[str, ...]
    segments: tuple[int, ...]
    params: dict[int, frozenset[str]]


def _code_mask(lines: list[str], directive: tuple[bool, ...]) -> _Code:
    out: list[str] = []
    directives: list[str] = []
    segments: list[int] = [0]
    params: dict[int, frozenset[str]] = {}
    in_comment = False
    offset = 0
    in_define = False  # a #define body continues on this line
    for i, line in enumerate(lines):
        masked, in_comment = mask_line(line, in_comment)
        continues = line.rstrip("\r").endswith("\\")
        if directive[i]:
            if in_define:
                body = masked
            else:
                directives.append(masked)
                m = _DEFINE.match(masked)
                in_define = m is not None
                if m:
                    segments.append(offset + m.end())
                    params[offset + m.end()] = frozenset(_IDENT.findall(m.group(2) or ""))
                    body = " " * m.end() + masked[m.end():]
                else:
                    body = " " * len(masked)
            stripped = body.rstrip("\r").rstrip("\\")
            out.append(stripped + " " * (len(body) - len(stripped)))
            if not continues:
                in_define = False
                segments.append(offset + len(line) + 1)
        else:
            out.append(masked)
        offset += len(line) + 1
    return _Code("\n".join(out), tuple(directives), tuple(segments), params)


def _uses(code: _Code, name: str, skip: list[tuple[int, int]]) -> list[int] | None:
    """Offsets of every use of ``name`` as a variable outside ``skip`` (member names after ``.`` are
    not uses), or None when one of them declares a local of that name or a macro has it as parameter."""
    text = code.text
    found = []
    for m in re.finditer(rf"{re.escape(name)}\b", text):
        start = m.start()
        if start and (text[start - 1].isalnum() or text[start - 1] == "_"):
            continue
        if any(a <= start < b for a, b in skip):
            continue
        k = bisect.bisect_right(code.segments, start) - 1
        floor = code.segments[k]
        if name in code.params.get(floor, ()):
            return None
        j = start - 1
        while j >= floor and text[j] in " \t\r\n":
            j -= 1
        if j >= floor and text[j] == ".":
            continue
        if j >= floor and (text[j] == "]" or text[j].isalnum() or text[j] == "_"):
            word = re.search(r"\w+$", text[max(floor, j - 40):j + 1])
            if text[j] == "]" or word is None or word.group() not in _EXPRESSION_WORDS:
                return None
        found.append(start)
    return found


def shared_variables(text: str) -> tuple[SharedVariable, ...] | None:
    """The top-level ``shared`` variables of ``text`` in order, or None if one cannot be sized.

    Examples:
        >>> shared_variables("shared vec3 a[256][9];\\nshared float b[SIZE], c;")  # SIZE is unknown
        >>> [(v.name, v.size, v.line) for v in shared_variables("#define N 64\\nshared float b[N * 2], c;")]
        [('b', 512, 2), ('c', 4, 2)]
    """
    lines = text.split("\n")
    source = mask_source(lines)
    scan = _scan(text, "\n".join(source.lines), _code_mask(lines, source.directive).directives)
    if not scan.complete:
        return None
    return tuple(v for s in scan.statements for v in s.variables)


def _declared_total(variables) -> int:
    """Bytes a driver reserves: each name once (its largest declaration), each rounded to 16."""
    sizes: dict[str, int] = {}
    for v in variables:
        sizes[v.name] = max(sizes.get(v.name, 0), -(-v.size // 16) * 16 if v.dims else v.size)
    return sum(sizes.values())


def _free_bindings(code: str, names: dict[str, str]) -> list[int]:
    used = set()
    for m in _words(_BINDING, code):
        value = _evaluate(m.group(1), names)
        if value is not None:
            used.add(value)
    return [b for b in range(_BINDINGS - 1, -1, -1) if b not in used]


def spill_shared(text: str, limit: int | None) -> tuple[str, SharedSpill | None]:
    """Move ``shared`` arrays of a compute stage into storage buffers until the rest fits ``limit``.

    Args:
        text: A prepared compute stage (comments and preprocessor lines may be present).
        limit: The driver's ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` (None or 0: unknown, nothing changes).

    Returns:
        The text (the input itself when nothing moved; else the same number of lines), and None when
        the shared data fits, else what was moved (:attr:`SharedSpill.arrays` empty, with a reason,
        when nothing could be).

    Examples:
        >>> src = ("#version 430 core\\nlayout(local_size_x = 64) in;\\nshared float big[8192], small[64];\\n"
        ...        "void main() { big[gl_LocalInvocationIndex] = 1.0; barrier(); small[0] = big[1]; }\\n")
        >>> out, spill = spill_shared(src, 32768)
        >>> print(out)  # doctest: +NORMALIZE_WHITESPACE
        #version 430 core
        layout(local_size_x = 64) in;
        shared float small[64]; layout(std430, binding = 15) coherent buffer EnigmaShared_big
          { float enigma_shared_big[][8192]; };
        void main() { enigma_shared_big[gl_WorkGroupID.x + gl_NumWorkGroups.x * (gl_WorkGroupID.y
          + gl_NumWorkGroups.y * gl_WorkGroupID.z)][gl_LocalInvocationIndex] = 1.0;
          { memoryBarrierBuffer(); barrier(); } small[0] = enigma_shared_big[gl_WorkGroupID.x
          + gl_NumWorkGroups.x * (gl_WorkGroupID.y + gl_NumWorkGroups.y * gl_WorkGroupID.z)][1]; }
        >>> spill
        SharedSpill(declared=33024, limit=32768, arrays=(SpilledArray(name='big', binding=15, slice_bytes=32768, line=3),), reason='', line=3)
        >>> spill_shared(src, 49152)[1] is None and spill_shared(src, None)[0] == src
        True
    """
    if not limit or limit <= 0 or "shared" not in text:
        return text, None
    lines = text.split("\n")
    source = mask_source(lines)
    code = _code_mask(lines, source.directive)
    scan = _scan(text, "\n".join(source.lines), code.directives)
    variables = [v for s in scan.statements for v in s.variables]
    declared = _declared_total(variables)
    if declared <= limit:
        return text, None
    largest = max(variables, key=lambda v: v.size).line if variables else 1

    def unchanged(reason: str) -> tuple[str, SharedSpill]:
        return text, SharedSpill(declared, limit, (), reason, largest)

    if not scan.complete:
        return unchanged("a `shared` declaration could not be sized")
    version = _VERSION.search(text)
    if version is None or int(version.group(1)) < 430:
        return unchanged("storage buffers need `#version 430`")
    skip = [(s.start, s.end) for s in scan.statements]
    arrays: dict[str, SharedVariable] = {}
    for v in variables:
        if v.dims and (v.name not in arrays or v.size > arrays[v.name].size):
            arrays[v.name] = v
    uses: dict[str, list[int]] = {}
    for name in arrays:
        found = _uses(code, name, skip)
        if found is not None:
            uses[name] = found
    chosen: list[SharedVariable] = []
    remaining = declared
    for v in sorted((arrays[n] for n in uses), key=lambda v: (-v.size, v.line, v.name)):
        if remaining <= limit:
            break
        chosen.append(v)
        remaining -= -(-v.size // 16) * 16
    if remaining > limit:
        why = "its scalars alone exceed the limit" if len(uses) == len(arrays) else \
            "an array shares its name with a local variable"
        return unchanged(why if arrays else "it declares no arrays")
    free = _free_bindings(code.text, scan.names)
    if len(free) < len(chosen):
        return unchanged(f"no free storage-buffer binding below {_BINDINGS}")
    bindings = {v.name: b for v, b in zip(chosen, free)}
    spilled = tuple(SpilledArray(v.name, bindings[v.name], v.size, v.line) for v in chosen)

    edits: list[tuple[int, int, str]] = []
    for s in scan.statements:
        moved = [(v, d) for v, d in zip(s.variables, s.declarators) if v.name in bindings]
        if not moved:
            continue
        kept = [d for v, d in zip(s.variables, s.declarators) if v.name not in bindings]
        parts = [f"{s.head} {', '.join(kept)};"] if kept else []
        for v, _ in moved:
            dims = "".join(f"[{d}]" for d in v.dims)
            parts.append(f"layout(std430, binding = {bindings[v.name]}) coherent buffer EnigmaShared_{v.name} "
                         f"{{ {v.type} enigma_shared_{v.name}[]{dims}; }};")
        edits.append((s.start, s.end, " ".join(parts) + "\n" * text.count("\n", s.start, s.end)))
    for name in bindings:
        edits.extend((p, p + len(name), f"enigma_shared_{name}[{_WORK_GROUP}]") for p in uses[name])
    for m in _words(_BARRIER, code.text):
        edits.append((m.start(), m.end(), "{ memoryBarrierBuffer(); barrier(); }"))
    for m in _words(_SHARED_BARRIER, code.text):
        edits.append((m.start(), m.end(), "{ memoryBarrierShared(); memoryBarrierBuffer(); }"))
    out, pos = [], 0
    for start, end, replacement in sorted(edits):
        out.append(text[pos:start])
        out.append(replacement)
        pos = end
    out.append(text[pos:])
    result = "".join(out)
    if result.count("\n") != text.count("\n"):
        raise RuntimeError("spill_shared changed the line count of the source")
    return result, SharedSpill(declared, limit, spilled, "", largest)
