"""Apply option values to source lines: each option line edited in place, line count unchanged.

Edits follow Iris: a boolean ``#define`` is commented or uncommented, a string ``#define`` is
rewritten with :data:`CHANGED_MARKER`, and a ``const`` has the value after its ``=`` replaced.
"""

from __future__ import annotations

from typing import Mapping, Sequence

from .records import OptionSet
from .scan import _is_java_whitespace, _java_trim, _LineOption, _scan_line, _strip_terminator

#: Comment written after a string `#define` whose value was changed. Iris writes its own marker text
#: there; ours names this tool instead, since no Iris prose goes into our output.
CHANGED_MARKER = "// enigma-pack: changed option"


def _bool_value(text: str | None) -> bool | None:
    if text is None:
        return None
    text = text.strip()
    if text in ("true", "1"):
        return True
    if text in ("false", "0"):
        return False
    return None


def _edit_const(line: str, old: str, new: str) -> str:
    # Only the part from the first `=` on is searched, and only its first match is replaced: this
    # is how Iris edits, so `= 128; // [64 128]` changes the value and not the list.
    equals = line.find("=")
    if equals < 0:
        return line
    return line[:equals] + line[equals:].replace(old, new, 1)


def _uncomment(line: str) -> str:
    # Mirrors Iris: a leading Java-whitespace char makes it trim both ends first; then the `//`
    # and any extra slashes go, and the rest (a space after `//` included) is kept verbatim.
    if line and _is_java_whitespace(line[0]):
        line = _java_trim(line)
    if line.startswith("//"):
        line = line[2:].lstrip("/")
    return line


def apply_options(
    path: str, lines: Sequence[str], options: OptionSet, values: Mapping[str, str]
) -> list[str]:
    """Edit one file's option lines to hold the selected values.

    Args:
        path: The file's pack-relative path. Edits depend only on each line's text (as in Iris),
            so a file outside the scanned set is edited the same way.
        lines: The raw lines; a trailing newline on a line is kept.
        options: The pack's options (ambiguous and unreferenced names keep their own defaults).
        values: Option values, e.g. :attr:`OptionValues.values` or :attr:`OptionValues.changed`;
            booleans as ``true``/``false`` (``1``/``0`` also read).

    Returns:
        The edited lines, exactly as many as given.
    """
    del path
    out: list[str] = []
    for raw in lines:
        text, terminator = _strip_terminator(raw)
        scan = _scan_line(text)
        opt = scan.option
        if opt is not None:
            text = _edit_line(text, opt, options, values)
        out.append(text + terminator)
    return out


def _edit_line(text: str, opt: _LineOption, options: OptionSet, values: Mapping[str, str]) -> str:
    if opt.is_bool:
        line_default = opt.default == "true"
        chosen = _bool_value(values.get(opt.name)) if opt.name in options.booleans else None
        effective = line_default if chosen is None else chosen
        if opt.kind == "const":
            if effective == line_default:
                return text
            return _edit_const(text, opt.default, "true" if effective else "false")
        # Evaluated for every boolean `#define` line, changed or not, exactly as Iris does: a line
        # that stays off gains another `//`, which is harmless and keeps output identical to Iris's.
        if _java_trim(text).startswith("//") and effective:
            return _uncomment(text)
        if not effective:
            return "//" + text
        return text
    option = options.strings.get(opt.name)
    value = values.get(opt.name)
    if option is None or value is None or value == option.default:
        return text
    if opt.kind == "define":
        # Indentation and the original comment are lost, as in Iris.
        return f"#define {opt.name} {value} {CHANGED_MARKER}"
    return _edit_const(text, opt.default, value)
