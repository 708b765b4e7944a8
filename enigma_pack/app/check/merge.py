"""Shards of one check joined into one report: `enigma-pack check --merge SHARD_DIR …`.

A large scene × profile grid is spread over CI runners with ``check --shard K/N`` (each writes its
own report folder with ``results.json`` and the case images); :func:`merge_reports` reads those
folders, copies every case's images into one new report and writes its ``results.json`` and
``index.html`` as a single run would have: the cases of every shard in profile-major order, the
diagnostics deduplicated, the lint step from the shard that ran it, the verdict over all of them.
The report folder is replaced only by a complete new one.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from ...core.atomic import replace_dir
from ...core.diagnostics import Diagnostic, Diagnostics, Severity, Span
from ..imagediff import Tolerance
from .report import staging_dir, write_report
from .verdict import CaseResult, CheckResult, Status

__all__ = ["merge_reports"]


def _diagnostic(d: dict) -> Diagnostic:
    span = Span(**d["span"]) if d.get("span") else None
    return Diagnostic(d["code"], Severity(d["severity"]), d["message"], span, d.get("help"), tuple(d.get("notes") or ()))


def _case(c: dict) -> CaseResult:
    paths = c.get("paths") or {}
    return CaseResult(c["profile"], c["scene"], Status(c["status"]), c.get("message") or "", c.get("code"),
                      c.get("mean"), c.get("share"), c.get("max"), c.get("flip"), c.get("golden_renderer"),
                      paths.get("render"), paths.get("golden"), paths.get("diff"), paths.get("flip"),
                      paths.get("golden_file"))


def merge_reports(shards: list[Path], report: Path, pack: Path) -> CheckResult:
    """Join the report folders ``shards`` into ``report``; the merged result (its ``diagnostics``
    hold EP518 for a shard that cannot be read)."""
    diags = Diagnostics()
    loaded = []
    for folder in shards:
        try:
            loaded.append((folder, json.loads((folder / "results.json").read_text(encoding="utf-8"))))
        except (OSError, ValueError) as exc:
            diags.emit("EP518", None, f"Cannot read the shard report `{folder / 'results.json'}`: "
                                      f"{getattr(exc, 'strerror', None) or exc}",
                       help="Pass the report folders `check --shard K/N --report DIR` wrote")
    first = loaded[0][1] if loaded else {}
    tol = first.get("tolerance") or {}
    result = CheckResult(pack=Path(first.get("pack") or pack), renderer=first.get("renderer"),
                         gl_version=first.get("gl_version"), size=tuple(first.get("size") or (0, 0)),
                         goldens=Path(first["goldens"]) if first.get("goldens") else None,
                         tolerance=Tolerance(**tol) if tol else Tolerance(),
                         update_goldens=bool(first.get("update_goldens")),
                         config=Path(first["config"]) if first.get("config") else None)
    seen: set = set()
    found: list[Diagnostic] = list(diags)
    # Shard K holds the cases K-1, K-1+N, … of the grid in order: dealing them out again by K
    # restores the order one run would have had.
    loaded.sort(key=lambda fd: (fd[1].get("shard") or [0])[0])
    ordered: list[tuple[Path, dict]] = []
    queues = [[(folder, c) for c in data.get("cases") or []] for folder, data in loaded]
    while any(queues):
        for q in queues:
            if q:
                ordered.append(q.pop(0))
    staging = staging_dir(report, pack, diags)
    try:
        for folder, data in loaded:
            if (data.get("lint") or {}).get("ran"):
                result.lint = dict(data["lint"])
            for d in data.get("diagnostics") or []:
                diag = _diagnostic(d)
                if diag not in seen:
                    seen.add(diag)
                    found.append(diag)
        for folder, c in ordered:
            case = _case(c)
            result.cases.append(case)
            if staging is None:
                continue
            for rel in (case.render, case.golden, case.diff, case.flip_map):
                if rel and (folder / rel).is_file():
                    target = staging / rel
                    target.parent.mkdir(parents=True, exist_ok=True)
                    shutil.copyfile(folder / rel, target)
        result.diagnostics = sorted(found + [d for d in diags if d not in found], key=lambda d: d.sort_key())
        if staging is not None:
            write_report(result, staging)
            try:
                replace_dir(staging, report)
            except OSError as exc:
                diags.emit("EP515", None, f"Cannot replace the report `{report}`: {exc.strerror or exc}")
                result.diagnostics = sorted({*result.diagnostics, *diags}, key=lambda d: d.sort_key())
            else:
                result.report = report
                staging = None
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    return result
