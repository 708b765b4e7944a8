"""`enigma-pack lint`: the whole front end in collect mode, pack rules, and a compile + link of every
resolved program through the real GL driver, for one selection or many (profiles, option combinations).

Driver line numbers are never trusted on their own: sources are compiled with their ``#line`` lines
blanked (:func:`enigma_pack.core.glsl.prepare.prepare_stage`, the same preparation the runtime compiles), so every driver reports lines of the flattened file, which the
manifest's source map turns into pack file:line — the same on Mesa, NVIDIA and AMD.

Stages are prepared with the driver's ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE``, as the runtime prepares
them: a compute program whose ``shared`` arrays exceed it is compiled with the largest of them in
storage buffers (:mod:`enigma_pack.core.glsl.shared`), and EP406 tells, for every compute program over
the GL minimum of 32768 bytes, how much it declares, what this driver and NVIDIA allow, and what moved.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..build import open_source
from ..core.diagnostics import Diagnostic, Diagnostics, Severity, Span
from ..core.driverlog import log_diagnostics, parse_log
from ..core.glsl.compat import needs_core_rewrite
from ..core.glsl.prepare import preparation_fingerprint, prepare_stage
from ..core.glsl.shared import GL_MINIMUM_SHARED, NVIDIA_SHARED
from ..core.sourcemap import map_line
from ..resolve.cache import BuildCache, BuildStore, cache_disabled
from ..resolve.resolver import Selection, resolve_pack
from .cache import DriverCache
from .combos import changed_from_default, combinations, describe
from .portability import PORTABILITY_CODES, rule_portability
from .driver import Driver, DriverUnavailable, ProgramResult, StageResult
from .rules import run_rules

#: Diagnostic codes of driver results (registered in ``codes/gl.yaml``).
GL_CODES = {
    "compile_error": "EP401",
    "compile_warning": "EP402",
    "link_error": "EP403",
    "link_warning": "EP404",
    "unavailable": "EP400",
    "shared_memory": "EP406",
}


@dataclass
class LintOptions:
    selection: Selection = field(default_factory=Selection)
    driver: bool = True
    all_profiles: bool = False
    options: str = "default"  # default | pairwise | exhaustive
    cache_dir: Path | None = None
    use_cache: bool = True
    iris_unused: bool = True  # remove unused functions before compiling, as Iris does
    portability: str = "warn"  # NVIDIA-only constructs (EP316–EP319): off | warn | error


@dataclass
class LintResult:
    diagnostics: list[Diagnostic]
    variants: list[str]
    programs: int = 0
    compiled: int = 0
    cached: int = 0
    driver: str | None = None
    timings: dict[str, float] = field(default_factory=dict)  # seconds: front_end, rules, driver

    @property
    def errors(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.severity is Severity.ERROR]


def _variants(base_resolved, opts: LintOptions) -> list[tuple[str, Selection]]:
    out: list[tuple[str, Selection]] = [("default", opts.selection)]
    if opts.all_profiles:
        for prof in base_resolved.options["profiles"]:
            if prof != opts.selection.profile:
                out.append((f"--profile {prof}", dataclasses.replace(opts.selection, profile=prof)))
    if opts.options != "default" and base_resolved.option_set is not None:
        values = base_resolved.options["values"]
        booleans = {n: values.get(n) == "true" for n in base_resolved.option_set.booleans}
        mode = opts.options
        try:
            rows = combinations(booleans, mode)
        except ValueError:
            rows = combinations(booleans, "pairwise")
        for row in rows:
            changed = changed_from_default(row, booleans)
            if not changed:
                continue
            defines = dict(opts.selection.defines)
            defines.update({k: "true" if v else "false" for k, v in changed.items()})
            out.append((describe(changed), dataclasses.replace(opts.selection, defines=defines)))
    return out


def _driver_diagnostics(program_key: str, pb, result, prepared: dict, family: str, diags: Diagnostics, renderer: str) -> None:
    entry = next(iter(pb.entry_files.values()), None)
    program_span = Span(entry, 1, 1) if entry else None
    for st in result.stages:
        fs = pb.stages.get(st.stage)
        stage_entry = pb.entry_files.get(st.stage)
        diags.extend(log_diagnostics(
            st.entries, subject=f"{st.stage} shader of `{program_key}`",
            error_code=GL_CODES["compile_error"], warning_code=GL_CODES["compile_warning"], limit_code="EP405",
            source_map=fs.source_map() if fs is not None else None, text=prepared.get(st.stage, ""),
            family=family, fallback=Span(stage_entry, 1, 1) if stage_entry else program_span, renderer=renderer))
    diags.extend(log_diagnostics(
        result.link_entries, subject=f"Linking `{program_key}`", error_code=GL_CODES["link_error"],
        warning_code=GL_CODES["link_warning"], limit_code="EP405", fallback=program_span, renderer=renderer))
    if not result.ok and not any(True for st in result.stages for _ in st.entries) and not result.link_entries:
        diags.emit(GL_CODES["link_error"], program_span, f"`{program_key}` failed to compile or link without a log")


def _shared_memory_diagnostic(program_key: str, pb, limit: int | None, remove_unused: bool,
                              diags: Diagnostics) -> None:
    """EP406 for a compute program declaring more ``shared`` data than the GL minimum guarantees (or
    than this driver's ``limit``): how much, what the drivers allow, and which arrays move where."""
    fs = pb.stages.get("compute")
    if fs is None or "shared" not in fs.text:
        return
    spill = prepare_stage(fs.text, "compute", remove_unused=remove_unused,
                          shared_limit=limit or GL_MINIMUM_SHARED).shared
    here = limit is not None and spill is not None  # the runtime moves arrays on this driver
    if spill is None and limit is not None and limit > GL_MINIMUM_SHARED:
        # Fits this driver (NVIDIA's 48 KiB): still over what every driver offers?
        spill = prepare_stage(fs.text, "compute", remove_unused=remove_unused,
                              shared_limit=GL_MINIMUM_SHARED).shared
    if spill is None:
        return
    allows = f"this driver allows {limit}, " if limit else ""
    message = (f"Compute program `{program_key}` declares {spill.declared} bytes of shared memory; {allows}"
               f"NVIDIA {NVIDIA_SHARED}, the GL minimum {GL_MINIMUM_SHARED}")
    names = ", ".join(f"`{a.name}`" for a in spill.arrays)
    arrays = f"{'arrays' if len(spill.arrays) > 1 else 'array'} {names}"
    if here and spill.arrays:
        message += f"; enigma-pack moves {arrays} to a storage buffer to render it here"
    elif here:
        message += f"; enigma-pack cannot move its arrays to a storage buffer ({spill.reason}), so it does not link here"
    elif spill.arrays:
        message += f"; where a driver allows less, enigma-pack moves {arrays} to a storage buffer"
    else:
        message += f"; drivers with the minimum cannot link it (enigma-pack cannot move its arrays: {spill.reason})"
    where = map_line(fs.source_map(), spill.line)
    entry = pb.entry_files.get("compute")
    span = Span(where[0], where[1], 1) if where is not None else Span(entry, 1, 1) if entry else None
    diags.emit(GL_CODES["shared_memory"], span, message,
               help=f"Keep `shared` data within {GL_MINIMUM_SHARED} bytes to link on every GL 4.3 driver "
                    "(move large arrays to a `bufferObject` or an image)")


def _portable_diagnostics(program_key: str, pb, result, prepared: dict, family: str, diags: Diagnostics,
                          renderer: str, mode: str) -> None:
    """EP407 for each error of the as-written compile on the driver's compatibility profile, except at
    lines a portability rule (EP316–EP319) already explains."""
    explained = {(d.span.path, d.span.line) for d in diags if d.code in PORTABILITY_CODES and d.span}
    severity = Severity.ERROR if mode == "error" else None
    for st in result.stages:
        fs = pb.stages.get(st.stage)
        entry = pb.entry_files.get(st.stage)
        found = log_diagnostics(
            st.entries, subject=f"{st.stage} shader of `{program_key}` as written", error_code="EP407",
            source_map=fs.source_map() if fs is not None else None, text=prepared.get(st.stage, ""),
            family=family, fallback=Span(entry, 1, 1) if entry else None, renderer=renderer)
        for d in found:
            if d.span is not None and (d.span.path, d.span.line) in explained:
                continue
            diags.emit(d.code, d.span, d.message, notes=d.notes, severity=severity,
                       help="Iris on NVIDIA compiles it; Mesa and AMD do not. enigma-pack renders its core-profile "
                            "rewrite; see the EP316–EP319 diagnostics or port the program to a core profile")


class _Compiler:
    """Compiles resolved programs once per distinct source (memory + disk cache), pipelined: a program
    is handed to the driver's child process as soon as it is flattened, so llvmpipe compiles on one
    core while the front end preprocesses the next program on the other."""

    def __init__(self, opts: LintOptions) -> None:
        self.opts = opts
        self.cache = DriverCache(opts.cache_dir, enabled=opts.use_cache and not cache_disabled())
        self.driver = None
        self._as_written = None  # the second driver process, for the portable verdict's compiles
        self.compiled = 0
        self.unavailable: str | None = None
        self._jobs: dict[str, tuple[str, object]] = {}  # cache key -> ("hit", data) | ("future", Future)

    def start(self) -> bool:
        try:
            self.driver = Driver(compat=True, isolated=True)
        except DriverUnavailable as exc:
            self.unavailable = f"{exc}. {getattr(exc, 'fix', '')}".strip()
            return False
        return True

    def _key(self, pb, core: bool = True) -> str:
        raw = {stage: fs.text for stage, fs in pb.stages.items()}
        kind = "prepared-core" if core else "prepared-as-written;compile-only"
        # The driver compiles the prepared text: the preparation's code is part of what a result says.
        return DriverCache.key(self.driver.info.identity(), raw,
                               f"{kind};unused={self.opts.iris_unused};shared={self.driver.shared_limit};"
                               f"prepare={preparation_fingerprint()}")

    def portable_check(self, pb) -> bool:
        """Whether ``pb`` also gets the portable verdict: some stage is compatibility-profile GLSL,
        which the render verdict compiles only as rewritten for the core context."""
        return self.opts.portability != "off" and any(needs_core_rewrite(fs.text) for fs in pb.stages.values())

    def submit(self, pb) -> None:
        """Start compiling ``pb`` (and its as-written text, see :meth:`portable_check`) without waiting."""
        if not pb.stages:
            return
        self._submit(pb, True)
        if self.portable_check(pb):
            self._submit(pb, False)

    def _submit(self, pb, core: bool) -> None:
        key = self._key(pb, core)
        if key in self._jobs:
            return
        hit = self.cache.get(key)
        if hit is not None:
            self.cache.hits += 1
            self._jobs[key] = ("hit", hit)
            return
        self.cache.misses += 1
        self.compiled += 1
        raw = {stage: fs.text for stage, fs in pb.stages.items()}
        driver = self.driver if core else self._portable_driver()
        # The portable verdict reads the compile logs only (EP407): its link is not run.
        self._jobs[key] = ("future", driver.submit(raw, prepare=True, remove_unused=self.opts.iris_unused,
                                                   core=core, link=core))

    def _portable_driver(self):
        """A second driver process for the as-written compiles: the two verdicts' compiles run on
        two cores at once (and beside the front end) instead of queueing behind one another."""
        if self._as_written is None:
            try:
                self._as_written = Driver(compat=True, isolated=True)
            except DriverUnavailable:
                self._as_written = self.driver
        return self._as_written

    def result(self, pb, core: bool = True):
        """(texts to read columns from, ProgramResult) for ``pb``, waiting for the driver if needed;
        ``core=False``: the as-written compile of the portable verdict."""
        self._submit(pb, core)
        key = self._key(pb, core)
        kind, value = self._jobs[key]
        fam = self.driver.info.family
        if kind == "future":
            result = value.result()
            data = {
                "ok": result.ok,
                "stages": [{"stage": st.stage, "ok": st.ok, "log": st.log} for st in result.stages],
                "link_log": result.link_log,
            }
            self.cache.put(key, data)
            self._jobs[key] = ("hit", data)
        else:
            data = value
            result = ProgramResult(
                ok=data["ok"],
                stages=tuple(
                    StageResult(s["stage"], s["ok"], s["log"], tuple(parse_log(s["log"], fam))) for s in data["stages"]
                ),
                link_log=data["link_log"],
                link_entries=tuple(parse_log(data["link_log"], fam)),
            )
        # Columns are read from the line exactly as compiled (the same preparation the driver ran).
        texts = {stage: prepare_stage(fs.text, stage, remove_unused=self.opts.iris_unused,
                                      shared_limit=self.driver.shared_limit, core=core).numbered()
                 for stage, fs in pb.stages.items()} if not result.ok or any(st.entries for st in result.stages) else {}
        return texts, result

    def close(self) -> None:
        if self._as_written is not None and self._as_written is not self.driver:
            self._as_written.close()
        if self.driver is not None:
            self.driver.close()


def lint_pack(pack, opts: LintOptions | None = None, progress: Callable[[str, int, int], None] | None = None) -> LintResult:
    """Lint ``pack`` (path or PackSource). Never raises for problems in the pack."""
    opts = opts or LintOptions()
    diags = Diagnostics()
    # driver: waiting for compile results after the front end (the compiles overlap the front end)
    timings = {"front_end": 0.0, "rules": 0.0, "driver": 0.0}
    t0 = time.perf_counter()
    source = open_source(pack, diags) if not hasattr(pack, "files") else pack
    if source is None:
        return LintResult(diags.sorted(), [])
    compiler = _Compiler(opts) if opts.driver else None
    driver_name = None
    if compiler is not None and not compiler.start():
        diags.emit(GL_CODES["unavailable"], None, f"No GL driver: {compiler.unavailable}",
                   help="Install Mesa's EGL and llvmpipe (`apt-get install libegl1 libgl1-mesa-dri`) or pass `--no-driver`")
        compiler = None
    if compiler is not None:
        driver_name = f"{compiler.driver.info.vendor} {compiler.driver.info.renderer}"
    timings["driver_start"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    hook = compiler.submit if compiler is not None else None
    # The build cache's stage tier: an unchanged stage is not preprocessed again (nor, in option
    # combinations, once per combination that leaves its closure's macros alone).
    lint_cache = BuildCache(store=BuildStore.default().stages) if opts.use_cache and not cache_disabled() else None
    try:
        base = resolve_pack(source, opts.selection, diags, lint_cache, on_program=hook)
        if lint_cache is not None:
            lint_cache.flush()
    except BaseException:
        if compiler is not None:
            compiler.close()
        raise
    if base is None:
        if compiler is not None:
            compiler.close()
        return LintResult(diags.sorted(), [])
    t1 = time.perf_counter()
    timings["front_end"] += t1 - t0
    run_rules(base, diags)
    rule_portability(base, diags, opts.portability)
    if lint_cache is not None:
        lint_cache.flush()  # the stages' rule verdicts (facts) go with them into the cache
    timings["rules"] += time.perf_counter() - t1
    variants = _variants(base, opts)
    base_keys = set()
    programs_total = 0
    try:
        for vi, (label, sel) in enumerate(variants):
            if vi == 0:
                resolved, vdiags = base, diags
            else:
                vdiags = Diagnostics()
                tv = time.perf_counter()
                resolved = resolve_pack(source, sel, vdiags, lint_cache, on_program=hook)
                if lint_cache is not None:
                    lint_cache.flush()
                timings["front_end"] += time.perf_counter() - tv
            td = time.perf_counter()
            if resolved is not None:
                limit = compiler.driver.shared_limit if compiler is not None else None
                for key in sorted(resolved.programs):
                    _shared_memory_diagnostic(key, resolved.programs[key], limit, opts.iris_unused, vdiags)
            if resolved is not None and compiler is not None:
                keys = sorted(resolved.programs)
                for i, key in enumerate(keys):
                    if progress:
                        progress(f"{label}: {key}", i + 1, len(keys))
                    pb = resolved.programs[key]
                    prepared, result = compiler.result(pb)
                    _driver_diagnostics(key, pb, result, prepared, compiler.driver.info.family, vdiags, driver_name or "driver")
                    if compiler.portable_check(pb):
                        prepared, result = compiler.result(pb, core=False)
                        _portable_diagnostics(key, pb, result, prepared, compiler.driver.info.family, vdiags,
                                              driver_name or "driver", opts.portability)
                programs_total += len(keys)
            timings["driver"] += time.perf_counter() - td
            if vi == 0:
                base_keys = {(d.code, d.span, d.message) for d in diags}
                continue
            for d in vdiags:
                if (d.code, d.span, d.message) in base_keys:
                    continue
                base_keys.add((d.code, d.span, d.message))
                diags.add(dataclasses.replace(d, notes=d.notes + (f"only with `{label}`",)))
    finally:
        if compiler is not None:
            compiler.close()
    return LintResult(
        diagnostics=diags.sorted(),
        variants=[v[0] for v in variants],
        programs=programs_total,
        compiled=compiler.compiled if compiler else 0,
        cached=compiler.cache.hits if compiler else 0,
        driver=driver_name,
        timings=timings,
    )
