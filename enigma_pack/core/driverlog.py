"""Parse GL driver info logs (Mesa, NVIDIA, glslang/3Dlabs, AMD) into located log entries.

Pure Python, no GL. Each dialect is one anchored regex over one log line; a log is read line by line,
known noise (``N compilation errors.  No code generated.``, NVIDIA's ``Vertex info`` headers, a lone
``.``) is dropped and continuation lines are folded into the entry they continue. Shapes are those of
published descriptions of driver logs; the Mesa ones were captured from llvmpipe (see ``tests/fixtures/driver_logs/``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Callable, Iterable, Mapping

from .diagnostics import Diagnostic, Diagnostics, Span

from .glsl.prepare import block_comment_starts
from .sourcemap import map_line

__all__ = ["LIMIT_MESSAGES", "MISSING_EXTENSION", "VENDORS", "DriverInfo", "LogEntry", "log_diagnostics",
           "map_entry", "parse_log", "source_column"]


@dataclass(frozen=True, slots=True)
class LogEntry:
    """One message of a driver info log.

    Attributes:
        severity: ``"error"``, ``"warning"`` or ``"info"``.
        source: The GLSL source-string number, if the format prints one (a file name printed in its
            place, as glslang does for ``#line N "file"``, gives ``None``).
        line: 1-based line as the driver counts it; ``None`` for link messages and for line 0, which
            drivers print when they have no position.
        column: 1-based column where the format has one (Mesa, glslang ``--error-column``).
        code: The vendor's message code: ``"C1008"`` (NVIDIA), ``"#132"`` (AMD); else ``None``.
        message: The text without the location prefix; continuation lines joined with ``\\n``.
        raw: The original log line(s).
    """

    severity: str
    source: int | None
    line: int | None
    column: int | None
    code: str | None
    message: str
    raw: str


# `0:5(12): error: …` — Mesa's front end (llvmpipe, radeonsi, iris, …). The source slot holds a quoted
# name after `#line N "path"` with ARB_shading_language_include.
_MESA = re.compile(
    r'^(?P<src>\d+|"[^"]*"):(?P<line>\d+)\((?P<col>\d+)\): '
    r"(?P<sev>(?:preprocessor )?(?:error|warning)|info|debug): ?(?P<msg>.*)$"
)
# `0(12) : error C1008: …` — NVIDIA; the source number may be missing: `(0) : error C0000: …`.
_NVIDIA = re.compile(
    r"^(?P<src>\d*)\((?P<line>\d+)\) ?: (?P<sev>fatal error|error|warning|info)"
    r"(?: (?P<code>[A-Z]\d+))?: ?(?P<msg>.*)$"
)
# `ERROR: 0:57: error(#132) …` — AMD's Windows driver; checked before the glslang shape it resembles.
_AMD = re.compile(
    r"^(?:ERROR|WARNING): (?P<src>\d+):(?P<line>\d+): (?P<sev>error|warning)\((?P<code>#\d+)\) ?(?P<msg>.*)$"
)
_AMD_UNLOCATED = re.compile(r"^(?:ERROR|WARNING): (?P<sev>error|warning)\((?P<code>#\d+)\) ?(?P<msg>.*)$")
# `ERROR: 0:5: 'x' : …`, `ERROR: 0:5:12: …` (`--error-column`), `ERROR: lib/a.glsl:4: …` — glslang,
# and the 3Dlabs-derived front ends of older Intel/AMD/Apple drivers. The source is matched lazily so
# a Windows path with a drive colon still splits at the first `:<digits>:`.
_GLSLANG = re.compile(
    r"^(?P<sev>ERROR|WARNING|NOTE|INFO|UNIMPLEMENTED): "
    r"(?P<src>\S.*?):(?P<line>\d+):(?:(?P<col>\d+):)? ?(?P<msg>.*)$"
)
# A message without a location: link logs of every driver (`error: fragment shader lacks `main'`,
# glslang's `ERROR: Linking fragment stage: …`). Mesa's linker separates repeated messages with `.`.
_UNLOCATED = re.compile(
    r"^\.?(?P<sev>fatal error|error|warning|info|note|ERROR|WARNING|INFO|NOTE)"
    r"(?: (?P<code>[A-Z]\d{4}))?: ?(?P<msg>.*)$"
)

_TRAILER = re.compile(r"\d+ compilation errors?\.\s+No code generated\.?\s*$")
_TERMINATED = re.compile(r"^(?:'[^']*'\s*:\s*)?compilation terminated\.?\s*$")
_NOISE = re.compile(
    r"^(?:\.|-+|stdin|(?:Vertex|Fragment|Geometry|Compute|Tessellation control|Tessellation evaluation) info"
    r"|\S+\.(?:vert|frag|geom|comp|tesc|tese|glsl|vsh|fsh|gsh|csh))\s*$"
)

_SEVERITY = {
    "error": "error",
    "fatal error": "error",
    "preprocessor error": "error",
    "unimplemented": "error",
    "warning": "warning",
    "preprocessor warning": "warning",
    "info": "info",
    "note": "info",
    "debug": "info",
}

#: Dialect name -> the located patterns tried, in order. The unlocated pattern is always tried last.
VENDORS: dict[str, tuple[tuple[str, re.Pattern[str]], ...]] = {
    "mesa": (("mesa", _MESA),),
    "nvidia": (("nvidia", _NVIDIA),),
    "amd": (("amd", _AMD), ("amd", _AMD_UNLOCATED), ("glslang", _GLSLANG)),
    "glslang": (("glslang", _GLSLANG),),
}
# Autodetection: every dialect per line. Their prefixes do not overlap except AMD inside glslang's
# shape, hence AMD first.
_ALL = (("mesa", _MESA), ("nvidia", _NVIDIA), ("amd", _AMD), ("amd", _AMD_UNLOCATED), ("glslang", _GLSLANG))


def _number(text: str | None) -> int | None:
    return int(text) if text and text.isdigit() else None


def _line(text: str | None) -> int | None:
    n = _number(text)
    # Lines are 1-based; 0 is what drivers print when they have no position (`(0) : error C0000`).
    return n if n else None


def _match(line: str, patterns) -> tuple[str, re.Match[str]] | None:
    for dialect, pattern in patterns:
        m = pattern.match(line)
        if m:
            return dialect, m
    m = _UNLOCATED.match(line)
    return ("unlocated", m) if m else None


def parse_log(text: str, vendor: str | None = None) -> list[LogEntry]:
    """Parse a compile or link info log into entries, in log order.

    Args:
        text: The info log as the driver returned it (any line endings).
        vendor: ``"mesa"``, ``"nvidia"``, ``"glslang"`` or ``"amd"`` to read only that dialect (plus
            unlocated messages); ``None`` or ``"other"`` to detect the dialect line by line.

    Returns:
        The entries. Trailers and headers are dropped; a line that fits no dialect becomes an entry
        without a location (``"error"`` if it says so, else ``"info"``), or continues the previous
        entry when it is indented.

    Raises:
        ValueError: ``vendor`` is not a known dialect (a programming error, not a log problem).

    Examples:
        >>> parse_log("0:5(12): error: `x' undeclared\\n")[0].line
        5
        >>> e = parse_log("0(12) : error C1008: undefined variable \\"x\\"", "nvidia")[0]
        >>> e.code, e.line, e.message
        ('C1008', 12, 'undefined variable "x"')
    """
    if vendor is None or vendor == "other":
        patterns = _ALL
    elif vendor in VENDORS:
        patterns = VENDORS[vendor]
    else:
        raise ValueError(f"unknown log dialect {vendor!r}; expected one of {sorted(VENDORS)} or None")

    entries: list[LogEntry] = []
    for raw in text.splitlines():
        line = raw.rstrip()
        if not line.strip() or _NOISE.match(line.strip()):
            continue
        found = _match(line, patterns)
        if found is None:
            # An indented line continues the entry before it; so does any line after an entry
            # whose message is empty: Mesa's preprocessor prints `0:13(47): preprocessor error: `
            # and its message on the next line.
            if entries and (raw[:1].isspace() or not entries[-1].message):
                entries[-1] = _continue(entries[-1], line.strip(), raw)
                continue
            sev = "error" if re.search(r"\berror\b", line, re.IGNORECASE) else "info"
            entries.append(LogEntry(sev, None, None, None, None, line.strip(), raw))
            continue
        dialect, m = found
        groups = m.groupdict()
        msg = groups.get("msg") or ""
        if _TRAILER.search(msg) or _TRAILER.match(line) or _TERMINATED.match(msg.strip()):
            continue
        severity = _SEVERITY[groups["sev"].lower()]
        source = _number(groups.get("src"))
        lineno = _line(groups.get("line"))
        column = _number(groups.get("col"))
        code = groups.get("code")
        # Mesa prints the candidate list of a failed overload resolution as further `error:` lines
        # at the same place, indented: they belong to the message before them.
        if (
            dialect == "mesa"
            and msg.startswith("  ")
            and entries
            and (entries[-1].source, entries[-1].line, entries[-1].column, entries[-1].severity)
            == (source, lineno, column, severity)
        ):
            entries[-1] = _continue(entries[-1], msg.strip(), raw)
            continue
        entries.append(LogEntry(severity, source, lineno, column, code, msg.strip(), raw))
    return entries


def _continue(entry: LogEntry, text: str, raw: str) -> LogEntry:
    message = f"{entry.message}\n{text}" if entry.message else text
    return replace(entry, message=message, raw=f"{entry.raw}\n{raw}")


@dataclass(frozen=True, slots=True)
class DriverInfo:
    """What the driver says it is (``glGetString``)."""

    vendor: str
    renderer: str
    version: str
    glsl: str

    def identity(self) -> str:
        """A stable string naming this driver build, for cache keys.

        Examples:
            >>> DriverInfo("Mesa", "llvmpipe (LLVM 15.0.6, 256 bits)",
            ...            "4.6 (Compatibility Profile) Mesa 22.3.6", "4.60").identity()
            'Mesa|llvmpipe (LLVM 15.0.6, 256 bits)|4.6 (Compatibility Profile) Mesa 22.3.6|4.60'
        """
        return "|".join((self.vendor, self.renderer, self.version, self.glsl))

    @property
    def family(self) -> str:
        """The log dialect: ``"mesa"``, ``"nvidia"``, ``"amd"`` or ``"other"``.

        Mesa is checked first: radeonsi says vendor ``AMD`` but speaks Mesa's log format.

        Examples:
            >>> DriverInfo("AMD", "AMD Radeon RX 6600 (radeonsi, navi23)",
            ...            "4.6 (Compatibility Profile) Mesa 23.1", "4.60").family
            'mesa'
            >>> DriverInfo("NVIDIA Corporation", "NVIDIA GeForce RTX 3070/PCIe/SSE2",
            ...            "4.6.0 NVIDIA 535", "4.60").family
            'nvidia'
        """
        text = " ".join((self.vendor, self.renderer, self.version))
        if "Mesa" in text or "llvmpipe" in text or "softpipe" in text:
            return "mesa"
        if "NVIDIA" in self.vendor:
            return "nvidia"
        if self.vendor.startswith(("ATI", "AMD", "Advanced Micro Devices")):
            return "amd"
        return "other"

    @property
    def compat_profile(self) -> bool:
        """Whether the context is a compatibility-profile context (desktop GL < 3.2 counts as one)."""
        if "Compatibility" in self.version:
            return True
        if "Core" in self.version:
            return False
        m = re.match(r"(\d+)\.(\d+)", self.version)
        return bool(m) and (int(m.group(1)), int(m.group(2))) < (3, 2)

    def to_json(self) -> dict:
        return {"vendor": self.vendor, "renderer": self.renderer, "version": self.version, "glsl": self.glsl}


def map_entry(entry: LogEntry, source_map: Mapping, *, prepared: bool = True) -> tuple[str, int] | None:
    """Map a log entry of one stage back to (pack path, line).

    Args:
        entry: A parsed log entry of that stage.
        source_map: The stage's source map from the manifest (``files`` + ``segments``).
        prepared: Whether the stage was compiled through :func:`~enigma_pack.core.glsl.prepare.prepare_stage` (``#line`` lines
            blanked): then the driver's line is the flattened file's line, mapped through the source
            map. Otherwise the driver's own numbers are taken: source ``S`` names ``files[S]`` — which
            is only right on drivers that honour ``#line N S`` for every message.

    Returns:
        ``(path, line)``, where ``path`` is ``"<generated>"`` for lines the compiler wrote itself
        (``#version``, injected macros); ``None`` when the entry has no line or falls outside the map.

    Examples:
        >>> sm = {"files": ["<generated>", "shaders/a.fsh", "shaders/lib/b.glsl"],
        ...       "segments": [[1, 1, 1], [3, 2, 1], [9, 1, 2]]}
        >>> map_entry(LogEntry("error", 0, 5, 3, None, "x", "x"), sm)
        ('shaders/lib/b.glsl', 3)
        >>> map_entry(LogEntry("error", 2, 5, 3, None, "x", "x"), sm, prepared=False)
        ('shaders/lib/b.glsl', 5)
    """
    if entry.line is None:
        return None
    if prepared:
        return map_line(source_map, entry.line)
    files = source_map["files"]
    if entry.source is None or not 0 <= entry.source < len(files):
        return None
    return files[entry.source], entry.line


def _collapsed_origins(line: str, starts_in_comment: bool) -> list[int]:
    """For each character of ``line`` as Mesa's preprocessor re-prints it, its index in ``line``.

    Mesa's glcpp turns every run of blanks and comments into one space before the compiler counts
    columns (measured on llvmpipe 22.3: ``    c = vec4(x)`` reports ``x`` at 11, not 14).
    """
    origins: list[int] = []
    i, n = 0, len(line)
    gap_start = 0 if starts_in_comment else None
    in_comment = starts_in_comment
    while i < n:
        if in_comment:
            end = line.find("*/", i)
            if end < 0:
                i = n
                break
            in_comment, i = False, end + 2
        elif line[i] in " \t\f\v":
            gap_start = i if gap_start is None else gap_start
            i += 1
        elif line.startswith("//", i):
            gap_start = i if gap_start is None else gap_start
            i = n
        elif line.startswith("/*", i):
            gap_start = i if gap_start is None else gap_start
            in_comment, i = True, i + 2
        else:
            if gap_start is not None:
                origins.append(gap_start)
                gap_start = None
            origins.append(i)
            i += 1
    return origins


def source_column(entry: LogEntry, text: str, family: str) -> int | None:
    """The column of ``entry`` in the compiled ``text``, undoing the driver's re-spacing of the line.

    Mesa reports columns of its preprocessed line, where indentation and every run of blanks or
    comments is one space; this maps such a column back onto the source line. Other dialects'
    columns are returned as they are. Macro expansions before the token on the same line still shift
    Mesa's column (the flattened file keeps macros for the driver to expand), so that case stays
    approximate.

    Args:
        entry: A log entry of the stage compiled from ``text``.
        text: The stage text exactly as compiled (after :func:`~enigma_pack.core.glsl.prepare.prepare_stage`), which has the same
            lines as the flattened file.
        family: :attr:`DriverInfo.family` of the driver that wrote the log.

    Examples:
        >>> e = LogEntry("error", 0, 2, 11, None, "`x' undeclared", "")
        >>> source_column(e, "void main() {\\n    c = vec4(x);\\n}", "mesa")
        14
    """
    if entry.column is None or entry.line is None or family != "mesa":
        return entry.column
    lines = text.split("\n")
    if not 1 <= entry.line <= len(lines):
        return entry.column
    starts = block_comment_starts(lines[: entry.line])
    origins = _collapsed_origins(lines[entry.line - 1], starts[entry.line - 1])
    if not 1 <= entry.column <= len(origins):
        return entry.column
    return origins[entry.column - 1] + 1


#: Driver messages about resource limits of the machine (a software rasteriser has smaller limits
#: than the GPUs packs target), which callers may report under their own code.
LIMIT_MESSAGES = re.compile(
    r"too much shared memory|too many (?:uniform|sampler|varying|input|output|texture|image)|"
    r"exceeds? (?:the )?(?:maximum|limit)|not enough (?:registers|memory)",
    re.I,
)


#: A driver's refusal of an ``#extension … : require`` it does not offer (Mesa: "extension
#: `GL_KHR_shader_subgroup_quad' unsupported in compute shader"; NVIDIA: "extension X is not
#: supported"); group 1 is the extension. Reported under the limit code: the machine lacks a feature.
MISSING_EXTENSION = re.compile(r"extension [`'\"]?(GL_\w+)['`\"]? (?:is )?(?:unsupported|not supported)", re.I)


def log_diagnostics(
    entries: Iterable[LogEntry],
    *,
    subject: str,
    error_code: str,
    warning_code: str | None = None,
    limit_code: str | None = None,
    source_map: Mapping | None = None,
    text: str = "",
    family: str = "other",
    fallback: Span | None = None,
    renderer: str = "driver",
    help_for: Callable[[LogEntry], str | None] | None = None,
) -> list[Diagnostic]:
    """Coded diagnostics of one stage's (or one link's) log entries, at the pack lines they came from.

    The one path from a driver log to diagnostics, used by lint and by the runtime.

    Args:
        entries: Parsed log entries (:func:`parse_log`), in log order.
        subject: What failed, opening each message (``fragment shader of `composite```).
        error_code: The code of error entries.
        warning_code: The code of warning entries; ``None`` leaves warnings out.
        limit_code: The code of messages about the machine's resource limits (:data:`LIMIT_MESSAGES`)
            and of every error of a stage that asks for an extension the driver lacks
            (:data:`MISSING_EXTENSION`), or ``None`` to report them like any other; either way the
            errors of such a stage get a note saying they may follow from the missing extension.
        source_map: The stage's source map; without one (link logs) every entry lands on ``fallback``.
        text: The stage text exactly as compiled, for Mesa's column fix-up (:func:`source_column`).
        family: :attr:`DriverInfo.family` of the driver that wrote the log.
        fallback: Where entries without a pack line go (the program's entry file).
        renderer: Names the driver in each diagnostic's note.
        help_for: A help line for an entry, or ``None``.

    Examples:
        >>> sm = {"files": ["<generated>", "shaders/a.fsh"], "segments": [[1, 0, 1], [2, 1, 1]]}
        >>> [d.concise() for d in log_diagnostics(parse_log("0:3(1): error: `x' undeclared"),
        ...     subject="fragment shader of `final`", error_code="EP401", source_map=sm, family="mesa")]
        ["shaders/a.fsh:2:1: EP401 fragment shader of `final`: `x' undeclared"]
    """
    diags = Diagnostics()
    entries = list(entries)
    # A stage that asks for an extension this driver lacks cannot compile here whatever its code; its
    # other errors (undeclared `gl_Subgroup*` built-ins, unknown functions) follow from that.
    # (Asked with `: enable`, Mesa only warns about the extension, then fails on what it would declare.)
    asks = [MISSING_EXTENSION.search(e.message) if e.severity != "info" else None for e in entries]
    missing = [m.group(1) for m in asks if m]
    for e, asked in zip(entries, asks):
        if e.severity == "info" or (e.severity == "warning" and warning_code is None):
            continue
        code = error_code if e.severity == "error" else warning_code
        notes_extra: list[str] = []
        if limit_code is not None and (asked or LIMIT_MESSAGES.search(e.message)):
            code = limit_code
        elif missing and e.severity == "error":
            code = limit_code or code  # without a limit code (a render that failed) still an error
            notes_extra.append(f"this driver lacks `{missing[0]}`, which the stage asks for: the error may "
                               "follow from that; lint on a driver that has it to tell")
        where = map_entry(e, source_map) if source_map is not None and e.line is not None else None
        if where is None or where[0].startswith("<"):
            span = fallback
        else:
            span = Span(where[0], where[1], source_column(e, text, family) or e.column or 1)
        diags.emit(code, span, f"{subject}: {e.message}", notes=[f"{renderer}: `{e.raw.strip()}`", *notes_extra],
                   help=help_for(e) if help_for else None)
    return list(diags)
