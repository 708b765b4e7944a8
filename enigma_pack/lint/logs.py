"""Parse GL driver info logs (Mesa, NVIDIA, glslang/3Dlabs, AMD) into located log entries.

Pure Python, no GL. Each dialect is one anchored regex over one log line; a log is read line by line,
known noise (``N compilation errors.  No code generated.``, NVIDIA's ``Vertex info`` headers, a lone
``.``) is dropped and continuation lines are folded into the entry they continue. Shapes are those of
TOOLING-NOTES §3; the Mesa ones were captured from llvmpipe (see ``tests/fixtures/driver_logs/``).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

__all__ = ["LogEntry", "VENDORS", "parse_log"]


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
            if entries and raw[:1].isspace():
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
    return replace(entry, message=f"{entry.message}\n{text}", raw=f"{entry.raw}\n{raw}")
