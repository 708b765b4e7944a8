"""Judging the gate: one render, its golden and what the run found turn into a case verdict
(:class:`Status`, a diagnostic code and a message), and the verdicts into the gate's result.

A case passes when the render is within the tolerance of its golden (:mod:`enigma_pack.app.imagediff`).
A golden is binding only on the GL renderer its sidecar (``<scene>.json``) names: drivers round and
approximate differently, so on another renderer the case is compared and reported but only warns
(RENDERER-DIFFERS). Nothing here reads or writes files.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path

import numpy as np

from ... import __version__
from ...core.diagnostics import Diagnostic, Diagnostics, Severity
from ..imagediff import METRIC, Comparison, Tolerance
from .config import DEFAULT_SIZE

__all__ = ["FAILING", "SCHEMA_VERSION", "STATUSES", "CaseResult", "CheckResult", "Evidence", "Status", "Verdict",
           "judge", "metrics_text", "summary_line", "written"]

#: ``schema_version`` of ``results.json``.
SCHEMA_VERSION = 1


class Status(str, Enum):
    """The verdict on one case (its value is what ``results.json`` and the report show)."""

    PASS = "PASS"
    WRITTEN = "WRITTEN"
    RENDERER_DIFFERS = "RENDERER-DIFFERS"
    FAIL = "FAIL"
    MISSING = "MISSING"
    NONFINITE = "NONFINITE"
    ERROR = "ERROR"

    def __str__(self) -> str:
        return self.value


#: Every status, from the best to the worst.
STATUSES = tuple(Status)
#: Statuses that fail the gate; RENDERER-DIFFERS only warns.
FAILING = frozenset({Status.FAIL, Status.MISSING, Status.NONFINITE, Status.ERROR})


# -- one case ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Evidence:
    """What is known about one rendered case when it is judged.

    Attributes:
        golden_file: The golden's PNG in the goldens folder.
        image_size: ``(width, height)`` of the render.
        golden: The golden, when it exists and could be read.
        unreadable: Why an existing golden cannot be read.
        comparison: The render against the golden, when both have the same size.
        sidecar: The golden's sidecar (``<scene>.json``), when readable.
        renderer: ``GL_RENDERER`` of this run.
        nonfinite: The EP444 message when the render held NaN or Inf.
    """

    golden_file: Path
    image_size: tuple[int, int]
    golden: np.ndarray | None = None
    unreadable: str | None = None
    comparison: Comparison | None = None
    sidecar: dict | None = None
    renderer: str | None = None
    nonfinite: str | None = None

    @property
    def golden_renderer(self) -> str | None:
        return self.sidecar.get("renderer") if self.sidecar else None


@dataclass(frozen=True, slots=True)
class Verdict:
    """Status, code (``enigma-pack explain CODE``) and message of one case."""

    status: Status
    code: str | None
    message: str
    golden_renderer: str | None = None


def metrics_text(c: Comparison, tol: Tolerance) -> str:
    text = (f"mean |Δ| {c.mean:.2f} (limit {tol.mean:g}), {c.share:.2%} of pixels over {tol.pixel} "
            f"(limit {tol.share:.2%}), max {c.max}")
    if c.flip is not None:
        text += f", FLIP {c.flip:.4f}" + (f" (limit {tol.flip:g})" if tol.flip is not None else "")
    return text


def judge(ev: Evidence, tol: Tolerance, diags: Diagnostics) -> Verdict:
    """The verdict on a case whose golden is not being rewritten (a golden without a sidecar adds an
    EP516 warning to ``diags``)."""
    png, cmp, golden_renderer = ev.golden_file, ev.comparison, ev.golden_renderer
    if ev.nonfinite is not None:
        return Verdict(Status.NONFINITE, "EP444", ev.nonfinite, golden_renderer)
    if ev.unreadable is not None:
        return Verdict(Status.ERROR, "EP513", ev.unreadable)
    if ev.golden is None:
        return Verdict(Status.MISSING, "EP509",
                       f"No golden `{png}`; review the render, then run with `--update-goldens`")
    if cmp is None:
        gh, gw = ev.golden.shape[:2]
        w, h = ev.image_size
        return Verdict(Status.FAIL, "EP511", f"Golden is {gw}x{gh}, render is {w}x{h}; render at {gw}x{gh} "
                       f"(`size:` or `--size`) or re-record with `--update-goldens`", golden_renderer)
    if ev.sidecar is None:
        diags.emit("EP516", None, f"Golden `{png}` has no readable sidecar `{png.with_suffix('.json').name}`; "
                   "compared as if recorded on this renderer", help="Re-record the golden with `--update-goldens`")
    if golden_renderer is not None and ev.renderer is not None and golden_renderer != ev.renderer:
        verdict = "within tolerance" if cmp.ok else "beyond tolerance"
        return Verdict(Status.RENDERER_DIFFERS, "EP512",
                       f"Golden recorded on `{golden_renderer}`, rendering on `{ev.renderer}`: {verdict}, "
                       f"{metrics_text(cmp, tol)}; only a warning, pixels differ across drivers", golden_renderer)
    if cmp.ok:
        return Verdict(Status.PASS, None, metrics_text(cmp, tol), golden_renderer)
    return Verdict(Status.FAIL, "EP510", f"Differs from the golden: {metrics_text(cmp, tol)}", golden_renderer)


def written(ev: Evidence, tol: Tolerance) -> Verdict:
    """The verdict on a case whose golden was just rewritten: what it replaced."""
    cmp = ev.comparison
    if cmp is not None:
        before = "unchanged" if cmp.max == 0 else f"replaced one with {metrics_text(cmp, tol)}"
    elif ev.golden is not None:
        gh, gw = ev.golden.shape[:2]
        before = f"replaced one of {gw}x{gh}"
    else:
        before = "new"
    return Verdict(Status.WRITTEN, "EP517", f"Golden written ({before})", ev.renderer)


# -- the gate ------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class CaseResult:
    """The verdict on one (profile, scene) case.

    Attributes:
        profile: Profile name, or ``default``.
        scene: Scene key.
        status: The verdict.
        message: What happened, for people.
        code: The diagnostic code explaining the status (``enigma-pack explain CODE``).
        mean: Mean per-pixel difference, when compared.
        share: Share of pixels over the tolerance, when compared.
        max: Largest per-pixel difference, when compared.
        flip: Mean LDR-FLIP error, when compared.
        golden_renderer: The renderer the golden's sidecar names.
        render: Report-relative path of the render PNG.
        golden: Report-relative path of the golden's copy.
        diff: Report-relative path of the difference heat map.
        flip_map: Report-relative path of the FLIP error map.
        golden_file: The golden in the goldens folder.
    """

    profile: str
    scene: str
    status: Status
    message: str = ""
    code: str | None = None
    mean: float | None = None
    share: float | None = None
    max: int | None = None
    flip: float | None = None
    golden_renderer: str | None = None
    render: str | None = None
    golden: str | None = None
    diff: str | None = None
    flip_map: str | None = None
    golden_file: str | None = None

    @property
    def failed(self) -> bool:
        return self.status in FAILING

    @property
    def name(self) -> str:
        return f"{self.profile}/{self.scene}"

    def to_json(self) -> dict:
        return {
            "profile": self.profile,
            "scene": self.scene,
            "status": self.status.value,
            "code": self.code,
            "mean": None if self.mean is None else round(self.mean, 4),
            "share": None if self.share is None else round(self.share, 6),
            "max": self.max,
            "flip": None if self.flip is None else round(self.flip, 6),
            "golden_renderer": self.golden_renderer,
            "paths": {"render": self.render, "golden": self.golden, "diff": self.diff, "flip": self.flip_map,
                      "golden_file": self.golden_file},
            "message": self.message,
        }


@dataclass
class CheckResult:
    """Everything one run found (:func:`run_check` fills it).

    Attributes:
        pack: The pack checked.
        cases: One verdict per (profile, scene), profiles outermost.
        diagnostics: Configuration, lint, build and runtime diagnostics, deduplicated, sorted.
        renderer: ``GL_RENDERER`` of the rendering context (None without one).
        gl_version: Its ``GL_VERSION``.
        size: Render size.
        goldens: The goldens folder.
        tolerance: The tolerance used.
        update_goldens: Whether goldens were rewritten.
        lint: ``ran``, ``profiles``, ``errors``, ``warnings`` of the lint step.
        report: The report folder once written, else None.
        config: The configuration file read, if any.
        shard: ``(K, N)`` of a ``--shard K/N`` run, else None.
    """

    pack: Path
    cases: list[CaseResult] = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    renderer: str | None = None
    gl_version: str | None = None
    size: tuple[int, int] = DEFAULT_SIZE
    goldens: Path | None = None
    tolerance: Tolerance = field(default_factory=Tolerance)
    update_goldens: bool = False
    lint: dict = field(default_factory=lambda: {"ran": False, "profiles": [], "errors": 0, "warnings": 0})
    report: Path | None = None
    config: Path | None = None
    shard: tuple[int, int] | None = None

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]

    @property
    def failed(self) -> list[CaseResult]:
        return [c for c in self.cases if c.failed]

    @property
    def warned(self) -> list[CaseResult]:
        return [c for c in self.cases if c.status == Status.RENDERER_DIFFERS]

    @property
    def ok(self) -> bool:
        """True when no case failed and no error was reported (warnings allowed)."""
        return not self.failed and not self.errors

    def totals(self) -> dict:
        by_status = {s.value: sum(1 for c in self.cases if c.status == s) for s in Status}
        return {"cases": len(self.cases), "failed": len(self.failed), "warnings": len(self.warned),
                "passed": len(self.cases) - len(self.failed), "by_status": by_status}

    def to_json(self) -> dict:
        """The content of ``results.json`` (schema version :data:`SCHEMA_VERSION`)."""
        return {
            "schema_version": SCHEMA_VERSION,
            "tool": f"enigma-pack {__version__}",
            "pack": str(self.pack),
            "config": str(self.config) if self.config else None,
            "ok": self.ok,
            "renderer": self.renderer,
            "gl_version": self.gl_version,
            "size": list(self.size),
            "goldens": str(self.goldens) if self.goldens else None,
            "update_goldens": self.update_goldens,
            "metric": METRIC,
            "tolerance": self.tolerance.to_json(),
            "totals": self.totals(),
            "lint": dict(self.lint),
            "shard": list(self.shard) if self.shard else None,
            "cases": [c.to_json() for c in self.cases],
            "diagnostics": [d.to_json() for d in self.diagnostics],
        }


def summary_line(result: CheckResult) -> str:
    """``check passed: N cases`` or ``check failed: K of N cases …`` (no markup)."""
    n = len(result.cases)
    cases = f"{n} case{'s' if n != 1 else ''}"
    warned = len(result.warned)
    warn = f", {warned} warning{'s' if warned != 1 else ''} (RENDERER-DIFFERS)" if warned else ""
    if result.ok:
        return f"check passed: {cases}{warn}"
    parts = []
    failed = result.failed
    if failed:
        counts = {s.value: sum(1 for c in failed if c.status == s) for s in Status if s in FAILING}
        parts.append(f"{len(failed)} of {cases} failed (" + ", ".join(f"{v} {k}" for k, v in counts.items() if v) + ")")
    else:
        parts.append(f"0 of {cases} failed")
    n_err = len(result.errors)
    if n_err:
        lint = result.lint.get("errors", 0)
        what = f"{n_err} error{'s' if n_err != 1 else ''}"
        parts.append(what + (f" ({lint} from lint)" if lint else ""))
    return "check failed: " + "; ".join(parts) + warn
