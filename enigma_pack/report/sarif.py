"""Turn diagnostics into a SARIF 2.1.0 log for GitHub code scanning and other SARIF consumers.

The log has one run. Its rules are the registered codes that occur (sorted, so ``ruleIndex`` is
stable for a given set of codes); its results are the diagnostics in :meth:`Diagnostic.sort_key`
order, so the output does not depend on the order in which stages collected them.
"""

from __future__ import annotations

import functools
import hashlib
import json
import re
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path, PurePosixPath, PureWindowsPath
from urllib.parse import quote, urlsplit

from rich.console import Console
from rich.text import Text

from .. import __version__
from ..core.codes import registry
from ..core.diagnostics import Diagnostic, Severity

PathFn = Callable[[str], str]
LineReader = Callable[[str, int], "str | None"]

SARIF_VERSION = "2.1.0"
SARIF_SCHEMA = "https://docs.oasis-open.org/sarif/sarif/v2.1.0/errata01/os/schemas/sarif-schema-2.1.0.json"
TOOL_NAME = "enigma-pack"
SRCROOT = "%SRCROOT%"
# Used only when the installed distribution declares no project URL of its own.
FALLBACK_INFORMATION_URI = "https://pypi.org/project/enigma-pack/"

# GitHub rejects a rule whose short description is longer than this.
_MAX_SHORT_DESCRIPTION = 1024

_LEVELS = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "note"}
# GitHub's `problem.severity` vocabulary for non-security alerts.
_PROBLEM_SEVERITY = {Severity.ERROR: "error", Severity.WARNING: "warning", Severity.INFO: "recommendation"}

# `path:line` or `path:line:col` inside a note, optionally in backticks. The path must carry a file
# extension and may not follow another path character, which keeps driver log excerpts such as
# `0:12(5)` and URLs with ports from being read as places.
_NOTE_PLACE = re.compile(
    r"(?P<tick>`?)(?<![\w./:\-])"
    r"(?P<path>(?:engine:)?[A-Za-z0-9_][\w.\-/]*\.[A-Za-z0-9]+)"
    r":(?P<line>[1-9][0-9]*)(?::(?P<col>[1-9][0-9]*))?(?P=tick)"
)
_WINDOWS_ABSOLUTE = re.compile(r"^[A-Za-z]:[\\/]")


def to_sarif(
    diagnostics: Sequence[Diagnostic],
    *,
    tool_version: str,
    uri_base: str | None,
    display: PathFn = str,
    read_line: LineReader | None = None,
    anchor: str | None = None,
) -> dict:
    """Build a SARIF 2.1.0 log (as plain JSON data) from diagnostics.

    Args:
        diagnostics: The diagnostics to report; their order does not matter.
        tool_version: The enigma-pack version, written to ``tool.driver.version``.
        uri_base: Absolute URI (or absolute path) of the folder the displayed paths are relative
            to. When given, every artifact location names it as ``%SRCROOT%`` and the run's
            ``originalUriBaseIds`` defines it; when None, locations carry bare relative URIs,
            which GitHub resolves against the repository root.
        display: Maps a pack-relative span path to the repository-relative path to report.
        read_line: Returns the text of ``(pack path, line)`` or None; when given, the text of the
            reported line goes into the fingerprint, which keeps identical messages on different
            lines of one file apart.
        anchor: Pack-relative path at which to report, on line 1, the diagnostics that have no
            place in a repository file (no span, or an `engine:` / `<...>` path). GitHub refuses
            a whole upload in which any result lacks a location. When None such results have no
            ``locations``, which SARIF allows.

    Returns:
        The log, ready for ``json.dumps``; building it twice from equal input gives equal output.
    """
    items = sorted(diagnostics, key=Diagnostic.sort_key)
    codes = sorted({d.code for d in items})
    rule_index = {code: i for i, code in enumerate(codes)}
    base_id = SRCROOT if uri_base is not None else None

    occurrences: dict[str, int] = {}
    results = []
    for d in items:
        result = _result(d, rule_index[d.code], display, base_id, read_line, anchor)
        # Two results with the same fingerprint hash are told apart by their rank, as GitHub's
        # own `upload-sarif` does, so that neither alert is closed as a duplicate of the other.
        digest = result["partialFingerprints"]["primaryLocationLineHash"]
        occurrences[digest] = occurrences.get(digest, 0) + 1
        result["partialFingerprints"]["primaryLocationLineHash"] = f"{digest}:{occurrences[digest]}"
        results.append(result)

    run: dict = {
        "tool": {
            "driver": {
                "name": TOOL_NAME,
                "informationUri": information_uri(),
                "version": tool_version,
                "rules": [_rule(code) for code in codes],
            }
        },
    }
    if uri_base is not None:
        run["originalUriBaseIds"] = {SRCROOT: {"uri": _base_uri(uri_base)}}
    # Spans count columns in Python string indices, that is code points.
    run["columnKind"] = "unicodeCodePoints"
    run["results"] = results
    return {"$schema": SARIF_SCHEMA, "version": SARIF_VERSION, "runs": [run]}


def render_sarif(
    diags: Iterable[Diagnostic],
    console: Console,
    display: PathFn = str,
    *,
    read_line: LineReader | None = None,
    uri_base: str | None = None,
    anchor: str | None = None,
) -> None:
    """Print diagnostics as one SARIF log (indented JSON) to the console.

    Args:
        diags: The diagnostics to print.
        console: Where to print; the JSON is printed without markup and never wrapped.
        display: Maps a pack-relative span path to the path to report.
        read_line: Source-line reader for fingerprints; see :func:`to_sarif`.
        uri_base: The ``%SRCROOT%`` base; see :func:`to_sarif`.
        anchor: Where location-less diagnostics are reported; see :func:`to_sarif`.
    """
    log = to_sarif(
        list(diags),
        tool_version=__version__,
        uri_base=uri_base,
        display=display,
        read_line=read_line,
        anchor=anchor,
    )
    console.print(Text(json.dumps(log, indent=2)), soft_wrap=True)


@functools.lru_cache(maxsize=1)
def information_uri() -> str:
    """The project's home page from the installed distribution's metadata, or a fallback."""
    try:
        from importlib import metadata  # slow to import; only SARIF output reads it

        meta = metadata.metadata(TOOL_NAME)
    except metadata.PackageNotFoundError:
        return FALLBACK_INFORMATION_URI
    for entry in meta.get_all("Project-URL") or ():
        label, _, url = entry.partition(",")
        if label.strip().lower() in ("homepage", "home", "repository", "source") and url.strip():
            return url.strip()
    home = meta.get("Home-page")
    return home.strip() if home and home.strip() and home.strip() != "UNKNOWN" else FALLBACK_INFORMATION_URI


def _rule(code: str) -> dict:
    info = registry().get(code)
    if info is None:
        # A diagnostic built by hand with an unregistered code is a bug elsewhere; the log stays
        # valid rather than losing every other result.
        return {
            "id": code,
            "shortDescription": {"text": code},
            "fullDescription": {"text": code},
            "help": {"text": f"Run `enigma-pack explain {code}` for details."},
        }
    summary = _truncate(info.summary or code, _MAX_SHORT_DESCRIPTION)
    explain = f"Run `enigma-pack explain {code}` for the full description."
    text_parts = [p for p in (info.what, info.why and f"Why: {info.why}", info.fix and f"Fix: {info.fix}") if p]
    md_parts = [p for p in (info.what, info.why and f"**Why:** {info.why}", info.fix and f"**Fix:** {info.fix}") if p]
    if info.example:
        md_parts.append("**Example:**\n\n```\n" + info.example + "\n```")
    return {
        "id": code,
        "name": info.name,
        "shortDescription": {"text": summary},
        "fullDescription": {"text": info.what or summary},
        "help": {
            "text": "\n\n".join([*text_parts, explain]),
            "markdown": "\n\n".join([*md_parts, explain]),
        },
        "defaultConfiguration": {"level": _LEVELS[info.severity]},
        "properties": {"tags": [info.area], "problem.severity": _PROBLEM_SEVERITY[info.severity]},
    }


def _result(
    d: Diagnostic,
    index: int,
    display: PathFn,
    base_id: str | None,
    read_line: LineReader | None,
    anchor: str | None,
) -> dict:
    related: list[dict] = []
    lines = [d.message or d.code]
    for note in d.notes:
        lines.append("note: " + _link_places(note, related, display, base_id))
    if d.help:
        lines.append("help: " + d.help)

    span = d.span
    location = None
    line_text = ""
    fingerprint_path = ""
    if span is not None and _in_repository(span.path):
        shown = display(span.path)
        fingerprint_path = shown
        location = _physical(shown, base_id, _region(span.line, span.column, span.end_line, span.end_column))
        if read_line is not None:
            line_text = (read_line(span.path, span.line) or "").strip()
    else:
        if span is not None:
            # The place is not a repository file (an engine file, a generated source), so say it.
            lines[0] += f" (at `{span}`)"
        if anchor is not None:
            location = _physical(display(anchor), base_id, {"startLine": 1})

    result: dict = {
        "ruleId": d.code,
        "ruleIndex": index,
        "level": _LEVELS[d.severity],
        "message": {"text": "\n".join(lines)},
    }
    if location is not None:
        result["locations"] = [{"physicalLocation": location}]
    if related:
        result["relatedLocations"] = related
    result["partialFingerprints"] = {
        "primaryLocationLineHash": _fingerprint(d.code, fingerprint_path, d.message, line_text)
    }
    return result


def _link_places(note: str, related: list[dict], display: PathFn, base_id: str | None) -> str:
    """Record each `path:line` of a note as a related location and link it in the note's text."""

    def link(m: re.Match) -> str:
        path = m["path"]
        if not _in_repository(path):
            return m.group(0)
        line = int(m["line"])
        col = int(m["col"]) if m["col"] else None
        ident = len(related) + 1
        shown = display(path)
        place = f"{shown}:{line}" + (f":{col}" if col else "")
        related.append(
            {
                "id": ident,
                "physicalLocation": _physical(shown, base_id, _region(line, col, None, None)),
                "message": {"text": note},
            }
        )
        # SARIF's embedded-link syntax: consumers render `[text](id)` as a link to relatedLocations[id].
        return f"[{place}]({ident})"

    return _NOTE_PLACE.sub(link, note)


def _in_repository(path: str) -> bool:
    return bool(path) and not path.startswith(("engine:", "<"))


def _physical(shown_path: str, base_id: str | None, region: dict) -> dict:
    uri = _path_uri(shown_path)
    artifact: dict = {"uri": uri}
    if base_id is not None and not _has_scheme(uri):
        artifact["uriBaseId"] = base_id
    return {"artifactLocation": artifact, "region": region}


def _region(line: int, column: int | None, end_line: int | None, end_column: int | None) -> dict:
    # SARIF lines and columns are 1-based like spans, and `endColumn` is exclusive like lark's.
    start_line = max(int(line), 1)
    region = {"startLine": start_line}
    if column is not None:
        region["startColumn"] = max(int(column), 1)
    if end_line is None and end_column is not None:
        end_line = start_line
    if end_line is not None and end_line >= start_line:
        region["endLine"] = int(end_line)
        if end_column is not None and end_column >= 1:
            if end_line > start_line or end_column >= region.get("startColumn", 1):
                region["endColumn"] = int(end_column)
    return region


def _path_uri(path: str) -> str:
    """A displayed path as a URI reference: relative paths stay relative, absolute ones become `file:`.

    Examples:
        >>> _path_uri("shaders/lib/my file.glsl")
        'shaders/lib/my%20file.glsl'
        >>> _path_uri("/repo/shaders/a.fsh")
        'file:///repo/shaders/a.fsh'
    """
    if _WINDOWS_ABSOLUTE.match(path):
        return PureWindowsPath(path).as_uri()
    posix = path.replace("\\", "/")
    if posix.startswith("/"):
        return PurePosixPath(posix).as_uri()
    # `:` stays encoded so that no first path segment reads as a URI scheme.
    return quote(posix, safe="/-._~!$&'()*+,;=@")


def _base_uri(uri_base: str) -> str:
    """The `%SRCROOT%` URI: an absolute URI ending in a slash, as SARIF asks of a base.

    Examples:
        >>> _base_uri("/home/ci/repo")
        'file:///home/ci/repo/'
        >>> _base_uri("file:///home/ci/repo/")
        'file:///home/ci/repo/'
    """
    if _has_scheme(uri_base):
        uri = uri_base
    elif _WINDOWS_ABSOLUTE.match(uri_base) or uri_base.startswith("/"):
        uri = _path_uri(uri_base)
    else:
        # A relative folder means one relative to the working directory; SARIF wants it absolute.
        uri = Path(uri_base).resolve().as_uri()
    return uri if uri.endswith("/") else uri + "/"


def _has_scheme(uri: str) -> bool:
    # A one-letter "scheme" is a Windows drive, not a URI scheme.
    return len(urlsplit(uri).scheme) > 1


def _fingerprint(code: str, path: str, message: str, line_text: str) -> str:
    # The line number stays out on purpose: an alert must survive edits that move its line.
    h = hashlib.sha256()
    for part in (code, path, message, line_text):
        h.update(part.encode("utf-8"))
        h.update(b"\0")
    return h.hexdigest()[:32]


def _truncate(text: str, limit: int) -> str:
    return text if len(text) <= limit else text[: limit - 1] + "…"


__all__ = ["SARIF_SCHEMA", "SARIF_VERSION", "information_uri", "render_sarif", "to_sarif"]
