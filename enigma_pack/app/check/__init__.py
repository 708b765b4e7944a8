"""``enigma-pack check``, the CI gate: a pack, a scene set and golden images turn into per-case verdicts
and a report folder.

:mod:`.config` reads ``enigma-check.yaml``, :mod:`.run` lints, builds, renders and compares
(:func:`run_check`), :mod:`.verdict` judges each case, :mod:`.report` writes ``results.json``,
``index.html`` and the GitHub step summary. The metric is :mod:`enigma_pack.app.imagediff`'s.
moderngl loads only when :func:`run_check` renders.
"""

from __future__ import annotations

from ..imagediff import METRIC, Comparison, Tolerance, compare, heat_map
from .config import CONFIG_NAME, DEFAULT_SIZE, CheckConfig, CheckOptions, SceneRef, load_config, pack_root
from .report import github_summary, render_html
from .run import run_check
from .verdict import FAILING, SCHEMA_VERSION, STATUSES, CaseResult, CheckResult, Status, summary_line

__all__ = [
    "CONFIG_NAME",
    "DEFAULT_SIZE",
    "FAILING",
    "METRIC",
    "SCHEMA_VERSION",
    "STATUSES",
    "CaseResult",
    "CheckConfig",
    "CheckOptions",
    "CheckResult",
    "Comparison",
    "SceneRef",
    "Status",
    "Tolerance",
    "compare",
    "github_summary",
    "heat_map",
    "load_config",
    "pack_root",
    "render_html",
    "run_check",
    "summary_line",
]
