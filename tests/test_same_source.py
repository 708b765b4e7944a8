"""Lint's verdict is about the program the runtime runs: for every program of the test packs and of
EnigmaDefault, the GLSL lint hands the driver is byte-for-byte the GLSL the runtime hands it.

Both texts are captured where they reach GL, not recomputed here:

* runtime: the pack is built (default selection) and :meth:`enigma_runtime.pipeline.Pipeline.from_manifest`
  gets a proxy of the test's moderngl context that records the stage texts of every ``program(...)``
  and ``compute_shader(...)`` call and delegates everything else. A recorded call is tied to its
  manifest program by the object it returned (``pipeline.programs[key].program``); a pack the
  pipeline refuses (a program fails to compile) has compiled every manifest program first, in key
  order, so there the calls are tied to the keys in that order, checked against each record's stages.
* lint: :func:`enigma_pack.lint.run.lint_pack` (default selection, no cache) with its driver in this
  process, recording the ``(stage, text)`` list the driver's GL side is given for each program.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from enigma_runtime.pipeline import Pipeline, ProgramError

from enigma_pack.build import build_pack
from enigma_pack.lint import driver as lint_driver
from enigma_pack.lint import run as lint_run
from enigma_pack.lint.run import LintOptions, lint_pack
from enigma_pack.core.manifest import load

REPO = Path(__file__).resolve().parent.parent
PACKS = (
    sorted(p for p in (REPO / "tests" / "packs").iterdir() if p.is_dir())
    + sorted(p for p in (REPO / "tests" / "runtime_packs").iterdir() if p.is_dir())
    + [REPO / "packs" / "EnigmaDefault"]
)

pytestmark = pytest.mark.gl

# moderngl's keyword for each stage -> the stage name both sides use.
_PROGRAM_ARGS = {
    "vertex_shader": "vertex",
    "fragment_shader": "fragment",
    "geometry_shader": "geometry",
    "tess_control_shader": "tess_control",
    "tess_evaluation_shader": "tess_eval",
}
_STAGE_ALIASES = {"tess_evaluation": "tess_eval"}


class RecordingContext:
    """A moderngl context that records the shader texts it is given and delegates everything else.

    ``calls`` holds ``(stages, returned object or None)`` per ``program``/``compute_shader`` call, in
    call order; ``stages`` maps stage name -> text.
    """

    def __init__(self, ctx) -> None:
        object.__setattr__(self, "_ctx", ctx)
        object.__setattr__(self, "calls", [])

    def program(self, *args, **kwargs):
        stages = dict(zip(_PROGRAM_ARGS.values(), args))
        stages.update({_PROGRAM_ARGS[k]: v for k, v in kwargs.items() if k in _PROGRAM_ARGS and v is not None})
        call = [stages, None]
        self.calls.append(call)
        call[1] = self._ctx.program(*args, **kwargs)
        return call[1]

    def compute_shader(self, source, *args, **kwargs):
        call = [{"compute": source}, None]
        self.calls.append(call)
        call[1] = self._ctx.compute_shader(source, *args, **kwargs)
        return call[1]

    def __getattr__(self, name):
        return getattr(self._ctx, name)

    def __setattr__(self, name, value):
        setattr(self._ctx, name, value)

    def __enter__(self):
        return self._ctx.__enter__()

    def __exit__(self, *exc):
        return self._ctx.__exit__(*exc)


def runtime_sources(gl, pack: Path, out: Path) -> dict[str, dict[str, str]]:
    """Program key -> stage -> the text the runtime compiles for ``pack`` (default selection)."""
    result = build_pack(pack, out)
    assert result.ok, [d.concise() for d in result.errors]
    manifest = load(out)
    records = manifest.get("programs") or {}
    ctx = RecordingContext(gl)
    try:
        pipe = Pipeline.from_manifest(manifest, out, ctx, (32, 18))
    except ProgramError:
        keys = sorted(records)
        calls = ctx.calls[: len(keys)]
        assert len(calls) == len(keys), f"{pack.name}: {len(calls)} compiles for {len(keys)} programs"
        for key, (stages, _) in zip(keys, calls):
            want = {_STAGE_ALIASES.get(s, s) for s in records[key].get("stages") or {}}
            assert set(stages) == want, f"{pack.name}: compile order is not key order at `{key}`"
        return {key: stages for key, (stages, _) in zip(keys, calls)}
    try:
        by_object = {id(obj): stages for stages, obj in ctx.calls if obj is not None}
        out_texts = {}
        for key, compiled in pipe.programs.items():
            assert id(compiled.program) in by_object, f"{pack.name}: `{key}` was not compiled through the context"
            out_texts[key] = by_object[id(compiled.program)]
        assert set(out_texts) == set(records), (sorted(out_texts), sorted(records))
        return out_texts
    finally:
        pipe.release()


def lint_sources(monkeypatch, pack: Path) -> dict[str, dict[str, str]]:
    """Program key -> stage -> the text lint's driver compiles for ``pack`` (default selection)."""
    raw: dict[str, dict[str, str]] = {}  # program key -> the flattened stages lint submitted
    compiled: dict[str, dict[str, str]] = {}  # program key -> what reached the driver's GL side
    current: list[str] = []

    def start(self) -> bool:
        # In this process, so the GL side can be watched (the child process would hide it).
        self.driver = lint_driver.Driver(compat=True, isolated=False)
        return True

    submit = lint_run._Compiler.submit

    def recording_submit(self, pb) -> None:
        raw.setdefault(pb.key, {_STAGE_ALIASES.get(s, s): fs.text for s, fs in pb.stages.items()})
        current.append(pb.key)
        try:
            submit(self, pb)
        finally:
            current.pop()

    run = lint_driver._InProcess.run

    def recording_run(self, stages, link=True):
        if current:
            compiled.setdefault(current[-1], dict(stages))
        return run(self, stages, link)

    monkeypatch.setattr(lint_run._Compiler, "start", start)
    monkeypatch.setattr(lint_run._Compiler, "submit", recording_submit)
    monkeypatch.setattr(lint_driver._InProcess, "run", recording_run)
    result = lint_pack(pack, LintOptions(use_cache=False))
    assert result.driver is not None, [d.concise() for d in result.diagnostics]
    # A program whose flattened text equals an earlier one's is compiled once (the same prepared text).
    for key, stages in raw.items():
        if key not in compiled and stages:
            twin = next((k for k, s in raw.items() if s == stages and k in compiled), None)
            assert twin is not None, f"{pack.name}: lint never compiled `{key}`"
            compiled[key] = compiled[twin]
    return compiled


def first_difference(a: str, b: str) -> str:
    la, lb = a.split("\n"), b.split("\n")
    for number, (x, y) in enumerate(zip(la, lb), 1):
        if x != y:
            return f"line {number}: lint {x!r} / runtime {y!r}"
    return f"lint has {len(la)} lines, runtime {len(lb)}"


@pytest.mark.parametrize("pack", PACKS, ids=[p.name for p in PACKS])
def test_lint_compiles_the_source_the_runtime_compiles(gl, monkeypatch, tmp_path, pack):
    lint = lint_sources(monkeypatch, pack)
    runtime = runtime_sources(gl, pack, tmp_path / pack.name)
    assert runtime, f"{pack.name}: the runtime compiled nothing"
    assert sorted(lint) == sorted(runtime), f"{pack.name}: lint compiles {sorted(lint)}, the runtime {sorted(runtime)}"
    problems = []
    for key in sorted(runtime):
        if sorted(lint[key]) != sorted(runtime[key]):
            problems.append(f"{pack.name} `{key}`: lint stages {sorted(lint[key])}, runtime {sorted(runtime[key])}")
            continue
        for stage, text in sorted(runtime[key].items()):
            if lint[key][stage] != text:
                problems.append(f"{pack.name} `{key}` {stage}: {first_difference(lint[key][stage], text)}")
    more = f"\n… and {len(problems) - 20} more" if len(problems) > 20 else ""
    assert not problems, "lint and the runtime compile different text:\n" + "\n".join(problems[:20]) + more
