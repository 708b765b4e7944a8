"""The check report: a :class:`~enigma_pack.app.check.verdict.CheckResult` turns into ``results.json``,
an ``index.html`` that needs nothing outside the report folder, and a GitHub step summary, written into a staging folder beside the
report folder that replaces it only once complete (:func:`enigma_pack.core.atomic.replace_dir`).

The report folder holds ``results.json``, ``index.html`` and ``<profile>/<scene>.{render,golden,diff,flip}.png``;
the page shows those files, each stored once.
"""

from __future__ import annotations

import html
import json
import os
from pathlib import Path

from ... import __version__
from ...core.atomic import recover_dir
from ...core.atomic import staging_dir as atomic_staging_dir
from ...core.diagnostics import Diagnostics
from ..imagediff import METRIC
from .verdict import CheckResult, Status, summary_line

__all__ = ["github_summary", "render_html", "staging_dir", "write_report"]


# -- the report folder ---------------------------------------------------------------------------


def _refusal(report: Path, pack: Path) -> str | None:
    """Why ``report`` must not be replaced, or None: the swap deletes the old folder, so it must be
    an earlier report (or empty), and neither hold the current folder nor the pack."""
    if not report.exists():
        return None
    if not report.is_dir():
        return f"`{report}` is a file"
    real = Path(os.path.realpath(report))
    for inside, what in ((Path.cwd(), "the current folder"), (Path(os.path.realpath(pack)), "the pack")):
        if inside == real or real in inside.parents:
            return f"`{report}` holds {what}"
    if any(report.iterdir()) and not (report / "results.json").is_file():
        return f"`{report}` exists and is not a check report (no `results.json`)"
    return None


def staging_dir(report: Path, pack: Path, diags: Diagnostics) -> Path | None:
    """A new empty folder beside ``report`` to write the report into, or None after EP515 (the report
    folder must not be replaced, or cannot be written)."""
    refusal = _refusal(report, pack)
    if refusal is not None:
        diags.emit("EP515", None, f"Refusing to replace the report folder: {refusal}",
                   help="Pass a new or earlier report folder to `--report`")
        return None
    try:
        parent = report.absolute().parent
        parent.mkdir(parents=True, exist_ok=True)
        recover_dir(report)  # what a check killed mid-write or mid-swap left beside it
        return atomic_staging_dir(report)
    except OSError as exc:
        diags.emit("EP515", None, f"Cannot write the report `{report}`: {getattr(exc, 'strerror', None) or exc}",
                   help="Pass a writable folder to `--report`")
        return None


# -- index.html ----------------------------------------------------------------------------------


_CSS = """
body{font:14px/1.4 system-ui,sans-serif;margin:24px;color:#1d1d1f;background:#fafafa}
h1{font-size:20px;margin:0 0 4px} .meta{color:#555;margin-bottom:16px}
.summary{font-size:16px;font-weight:600;padding:8px 12px;border-radius:6px;display:inline-block}
.ok{background:#dff5e1;color:#15631f} .bad{background:#fde2e1;color:#8a1c17}
table{border-collapse:collapse;margin-top:16px;background:#fff}
th,td{border:1px solid #ddd;padding:6px 8px;vertical-align:top;text-align:left}
th{background:#f0f0f2} td.num{text-align:right;font-variant-numeric:tabular-nums}
.st{font-weight:700;white-space:nowrap}
.st-PASS,.st-WRITTEN{color:#15631f;background:#e7f7e9} .st-RENDERER-DIFFERS{color:#7a5300;background:#fff4d6}
.st-FAIL,.st-MISSING,.st-NONFINITE,.st-ERROR{color:#8a1c17;background:#fde2e1}
figure{display:inline-block;margin:0 6px 0 0;text-align:center;font-size:12px;color:#555}
tr.images td{border-top:none;padding-top:0} td.msg{min-width:18em}
img.thumb{width:192px;height:auto;image-rendering:pixelated;border:1px solid #ccc;display:block;background:#000}
.none{width:192px;height:108px;border:1px dashed #ccc;display:flex;align-items:center;justify-content:center}
ul.diags{font-family:ui-monospace,monospace;font-size:12px} .sev-error{color:#8a1c17} .sev-warning{color:#7a5300}
.note{background:#fff4d6;padding:8px 12px;border-radius:6px;margin-top:12px}
"""


def _figure(root: Path, rel: str | None, caption: str) -> str:
    # The image is the report folder's own file, referenced, not inlined: each is stored once, and
    # the folder (an artifact) stays viewable offline. The CSS scales large renders down.
    if not rel or not (root / rel).is_file():
        return f'<figure><div class="none">no {html.escape(caption)}</div>{html.escape(caption)}</figure>'
    src = html.escape(rel)
    return (f'<figure><a href="{src}"><img class="thumb" src="{src}" alt="{html.escape(caption)}" loading="lazy"></a>'
            f"{html.escape(caption)}</figure>")


def _num(value, fmt: str) -> str:
    return "–" if value is None else format(value, fmt)


def render_html(result: CheckResult, root: Path) -> str:
    """``index.html``: nothing outside the report folder (its images referenced by relative path, no
    external assets or scripts)."""
    e = html.escape
    ok = result.ok
    rows = []
    for c in result.cases:
        golden_caption = "previous golden" if c.status == Status.WRITTEN else "golden"
        thumbs = (_figure(root, c.golden, golden_caption) + _figure(root, c.render, "render")
                  + _figure(root, c.diff, "diff ×8") + _figure(root, c.flip_map, "FLIP"))
        code = f" <code>{e(c.code)}</code>" if c.code else ""
        rows.append(
            f"<tr><td>{e(c.profile)}</td><td>{e(c.scene)}</td><td class=\"st st-{e(c.status)}\">{e(c.status)}</td>"
            f"<td class=\"num\">{_num(c.mean, '.2f')}</td><td class=\"num\">{_num(c.share, '.2%')}</td>"
            f"<td class=\"num\">{_num(c.max, 'd')}</td><td class=\"num\">{_num(c.flip, '.4f')}</td>"
            f"<td class=\"msg\">{e(c.message)}{code}</td></tr>"
            # The images get a row of their own, as wide as the table: golden | render | diff | FLIP.
            f"<tr class=\"images\"><td></td><td colspan=\"7\">{thumbs}</td></tr>"
        )
    diag_items = "".join(
        f"<li class=\"sev-{e(d.severity.value)}\">{e(str(d.span) if d.span else '<pack>')}: {e(d.severity.value)} "
        f"<b>{e(d.code)}</b> {e(d.message)}</li>"
        for d in result.diagnostics
    )
    lint = result.lint
    lint_line = (f"lint ({', '.join(lint.get('profiles') or [])}): {lint.get('errors', 0)} errors, "
                 f"{lint.get('warnings', 0)} warnings" if lint.get("ran") else "lint: not run (--no-lint)")
    note = ""
    if result.warned:
        note = ('<p class="note"><b>RENDERER-DIFFERS</b> cases compare against goldens recorded on another GL '
                "renderer. They are compared and their numbers shown, but they only warn: drivers round, approximate "
                "transcendental functions and hash noise differently, so pixels differ across drivers even when the "
                "pack did not change. Record goldens on the renderer CI uses to make them binding.</p>")
    tol = result.tolerance
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>enigma-pack check: {e(result.pack.name)}</title>
<style>{_CSS}</style></head><body>
<h1>enigma-pack check — {e(str(result.pack))}</h1>
<div class="meta">renderer {e(result.renderer or 'none')} · {result.size[0]}x{result.size[1]} ·
goldens {e(str(result.goldens))} · tolerance: mean ≤ {tol.mean:g}, ≤ {tol.share:.2%} of pixels over {tol.pixel}{f", FLIP ≤ {tol.flip:g}" if tol.flip is not None else ""}
{' · goldens updated' if result.update_goldens else ''} · {e(lint_line)}</div>
<div class="summary {'ok' if ok else 'bad'}">{e(summary_line(result))}</div>
{note}
<table><thead><tr><th>profile</th><th>scene</th><th>status</th><th>mean |Δ|</th><th>share &gt; {tol.pixel}</th>
<th>max</th><th>FLIP</th><th>message</th></tr></thead>
<tbody>
{''.join(rows) or '<tr><td colspan="8">no case ran</td></tr>'}
</tbody></table>
<h2>Diagnostics ({len(result.diagnostics)})</h2>
<ul class="diags">{diag_items or '<li>none</li>'}</ul>
<p class="meta">metric: {e(METRIC)} · {e(f'enigma-pack {__version__}')}</p>
</body></html>
"""


def write_report(result: CheckResult, staging: Path) -> None:
    """``results.json`` and ``index.html`` into the staging folder (its case images are there already)."""
    (staging / "results.json").write_text(json.dumps(result.to_json(), indent=2) + "\n", encoding="utf-8")
    (staging / "index.html").write_text(render_html(result, staging), encoding="utf-8")


def github_summary(result: CheckResult) -> str:
    """A markdown table for ``$GITHUB_STEP_SUMMARY``."""
    def cell(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    icon = {Status.PASS: "✅", Status.WRITTEN: "📝", Status.RENDERER_DIFFERS: "⚠️"}
    lines = [f"### enigma-pack check `{cell(result.pack.name)}`: {cell(summary_line(result))}", "",
             f"Renderer `{cell(result.renderer or 'none')}`, {result.size[0]}x{result.size[1]}.", "",
             f"| profile | scene | status | mean \\|Δ\\| | share > {result.tolerance.pixel} | message |",
             "|---|---|---|---:|---:|---|"]
    for c in result.cases:
        lines.append(f"| {cell(c.profile)} | {cell(c.scene)} | {icon.get(c.status, '❌')} {c.status} | "
                     f"{_num(c.mean, '.2f')} | {_num(c.share, '.2%')} | {cell(c.message)} |")
    return "\n".join(lines) + "\n\n"
