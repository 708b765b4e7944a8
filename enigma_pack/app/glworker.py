"""GL work under a time limit: a child process renders, the parent watches the clock and can end it.

A fragment shader with an endless loop never returns from the driver: no Python code in the process
that issued the draw runs again, and a CI job hangs until its own timeout kills it with nothing said.
So with a time limit (``render --timeout``, ``check``'s default) the frames are rendered by a
:class:`GLWorker`: a child process (started with ``spawn``, never ``fork``, so no GL or driver thread
state is copied into it) that holds its own context and renders the frames the parent sends.

- **Each step has the limit**: compiling the programs is one step, every pass another. The child
  finishes each pass (``glFinish``) before it says which pass comes next, so the parent always knows
  which pass the GPU is in; a step that runs past the limit ends the child (``SIGKILL``) and the
  result is EP448 naming that pass and its program, at the line of the program's ``main``.
- **A crash is a diagnostic**: a child that dies (a driver segfault, out of memory) is EP449 naming
  the pass it was in, where in-process it would have ended enigma-pack itself.
- **One child serves many renders** (``check`` renders every scene × profile through one), so the
  ~0.5 s a child takes to start (numpy, moderngl, a context) is paid once; a child that was ended is
  replaced at the next render.

- **Other GL work** (``bench --timeout``: builds and measurements of many variants) runs whole in a
  child with :func:`call_limited`; it arms the clock (:class:`ChildWatch`) for each GL step and
  disarms it for builds. A thread in the same process could not do this: a driver call that never
  returns holds the interpreter lock, so no Python code of that process runs again.

Finishing every pass costs little on a CPU rasteriser (the work is the same, only not overlapped); on
a GPU it adds a gap per pass to a frame's wall time, which is why it happens only under a limit. Messages are pickles over a pipe:
the request (manifest, scene, options without their callables), then ``("at", pass, program)``,
``("progress", …)`` and finally ``("result", RenderResult)``.
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import re
import shutil
import tempfile
import time
import traceback
from pathlib import Path

from ..core.diagnostics import Diagnostics, Span
from ..core.sourcemap import map_line
from ..core.manifest import ManifestError, load
from .render import DebugOptions, RenderFailure, RenderResult, open_context, quick_work, render_frame

__all__ = ["COMPILE_STEP", "ChildWatch", "GLWorker", "call_limited", "died_diagnostic", "render_limited",
           "render_manifest_limited", "stopped_diagnostic"]

#: The step before the first pass: compiling and linking every program (``at`` message pass id).
COMPILE_STEP = "<compile>"
#: How long a child may take to start and create its context (not the pack's time: no limit of its own).
START_LIMIT_S = 120.0
_MAIN = re.compile(r"\bvoid\s+main\s*\(")


class GLWorker:
    """A child process that renders frames for the parent, each step under a time limit.

    Attributes:
        info: The child's ``GL_*`` strings (None until started, or when it has no context).
        diagnostics: Why the child has no context (EP430), else empty.
    """

    def __init__(self, quick: bool = False) -> None:
        self.quick = quick
        self.info: dict | None = None
        self.diagnostics = Diagnostics()
        self._proc = None
        self._conn = None

    # -- life -------------------------------------------------------------------------------

    def start(self) -> bool:
        """Start the child (once; again after it was ended); False when it has no GL context."""
        if self._proc is not None and self._proc.is_alive():
            return self.info is not None
        mp = multiprocessing.get_context("spawn")
        parent, child = mp.Pipe()
        self._proc = mp.Process(target=_child_main, args=(child, self.quick), daemon=True,
                                name="enigma-pack GL worker")
        self._proc.start()
        child.close()
        self._conn = parent
        if not parent.poll(START_LIMIT_S):
            self._end()
            self.diagnostics.emit("EP430", None, f"The GL process did not start within {START_LIMIT_S:.0f} s")
            return False
        try:
            _kind, info, diags = parent.recv()
        except (EOFError, OSError):
            self._end()
            self.diagnostics.emit("EP430", None, "The GL process ended while it created its context")
            return False
        self.info = info
        self.diagnostics = diags
        if info is None:
            self._end()
        return info is not None

    def close(self) -> None:
        """Ask the child to stop, then make sure it has."""
        if self._proc is None:
            return
        try:
            self._conn.send(("stop",))
        except (OSError, EOFError, BrokenPipeError):
            pass
        self._proc.join(5)
        self._end()

    release = close  # as a GL context is released

    def _end(self) -> None:
        if self._proc is not None:
            if self._proc.is_alive():
                self._proc.kill()
            self._proc.join(5)
        if self._conn is not None:
            self._conn.close()
        self._proc = self._conn = None

    def __enter__(self) -> GLWorker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- work -------------------------------------------------------------------------------

    def render_frame(self, manifest: dict, root: Path, scene, size: tuple[int, int], timeout: float,
                     options: DebugOptions = DebugOptions(), fullscreen: str = "auto") -> RenderResult:
        """:func:`enigma_pack.app.render.render_frame` in the child, every step within ``timeout`` s.

        Past the limit the child is ended and the result is a :attr:`RenderFailure.TIMEOUT` with
        EP448; a child that dies gives :attr:`RenderFailure.PIPELINE` with EP449.
        """
        if not self.start():
            return RenderResult(diagnostics=self.diagnostics, failure=RenderFailure.NO_GL, scene=scene,
                                size=tuple(size))
        progress = options.progress
        plain = dataclasses.replace(options, progress=None, watch=None)
        self._conn.send(("render", manifest, str(root), scene, tuple(size), plain, fullscreen, progress is not None))
        outcome = _await(self._proc, self._conn, timeout, progress)
        if outcome[0] == "result":
            return outcome[1]
        code = self._proc.exitcode if outcome[0] == "died" else None
        self._end()
        if outcome[0] == "timeout":
            return _stopped(manifest, root, scene, size, outcome[1], timeout)
        return _died(manifest, root, scene, size, outcome[1], code)


def _await(proc, conn, timeout: float, on_progress=None):
    """Wait for the child's answer, each armed step within ``timeout`` s.

    Messages: ``("at", pass, program[, root])`` names the step now running and restarts its clock;
    ``("off",)`` stops the clock (the child is not doing GL work); ``("progress", …)`` goes to
    ``on_progress``; ``("result", value)`` ends the wait; ``("crash", traceback)`` raises.

    Returns:
        ``("result", value)``, ``("timeout", at)`` or ``("died", at)`` — ``at`` the last step named
        (its ``root`` at index 2 when the child sent one).
    """
    at: tuple = (COMPILE_STEP, None)
    deadline: float | None = time.monotonic() + timeout
    while True:
        left = None if deadline is None else deadline - time.monotonic()
        if left is not None and left <= 0:
            return "timeout", at
        try:
            ready = conn.poll(0.25 if left is None else min(left, 0.25))
            msg = conn.recv() if ready else None
        except (EOFError, OSError):
            msg = ("died",)
        if msg is None:
            if proc.is_alive():
                continue
            msg = ("died",)
        kind = msg[0]
        if kind == "at":
            at = tuple(msg[1:])
            deadline = time.monotonic() + timeout
        elif kind == "off":
            deadline = None
        elif kind == "progress":
            if on_progress is not None:
                on_progress(*msg[1:])
        elif kind == "result":
            return "result", msg[1]
        elif kind == "crash":
            raise RuntimeError(f"the GL process failed:\n{msg[1]}")
        else:  # died
            proc.join(1)
            return "died", at


class ChildWatch:
    """The child's side of a limit for work that is not one render (``bench --timeout``): the
    worker arms it for each GL step and disarms it between them; ``root`` is the build being run
    (the parent reads the program's ``main`` line from it). Sent as ``at``/``off`` messages."""

    def __init__(self, conn) -> None:
        self._conn = conn
        self.root: Path | None = None

    def arm(self, pass_id: str, program: str | None = None) -> None:
        self._conn.send(("at", pass_id, program, str(self.root) if self.root is not None else None))

    def disarm(self) -> None:
        self._conn.send(("off",))


def call_limited(target, args: tuple, timeout: float, on_progress=None):
    """``target(*args, watch, send)`` in a child process (``spawn``), each GL step it arms within
    ``timeout`` s; ``send(*message)`` reaches ``on_progress`` in the parent.

    The child's temporary files go into a folder this process owns and removes, so a child that is
    ended leaves none behind.

    Returns:
        ``("result", value)``, ``("timeout", at, span)`` or ``("died", at, span, exit code)``: ``at``
        the step that ran (``(pass, program)``), ``span`` its program's ``main`` (or None).
    """
    mp = multiprocessing.get_context("spawn")
    tmp = tempfile.mkdtemp(prefix="enigma-limited-")
    parent, child = mp.Pipe()
    proc = mp.Process(target=_call_main, args=(child, tmp, target, args), daemon=True,
                      name="enigma-pack GL worker")
    try:
        proc.start()
        child.close()
        outcome = _await(proc, parent, timeout, on_progress)
        if outcome[0] == "result":
            return outcome
        if proc.is_alive():
            proc.kill()
        proc.join(5)
        at = outcome[1]
        span = None
        if len(at) > 2 and at[2]:  # the child's build, still here until the folder goes below
            try:
                manifest = load(at[2])
            except (OSError, ManifestError):
                manifest = {}
            span = _where(manifest, Path(at[2]), at[1])
        if outcome[0] == "timeout":
            return "timeout", at[:2], span
        return "died", at[:2], span, proc.exitcode
    finally:
        if proc.is_alive():
            proc.kill()
        proc.join(5)
        parent.close()
        shutil.rmtree(tmp, ignore_errors=True)


def _call_main(conn, tmp: str, target, args: tuple) -> None:
    tempfile.tempdir = tmp
    watch = ChildWatch(conn)
    conn.send(("off",))  # starting up (imports, the context) is not the pack's time

    def send(*message) -> None:
        conn.send(("progress", *message))

    try:
        value = target(*args, watch, send)
    except Exception:  # noqa: BLE001 - a bug: its traceback goes to the parent, which raises
        conn.send(("crash", traceback.format_exc()))
        return
    conn.send(("result", value))


def render_limited(manifest: dict, root: Path, scene, size: tuple[int, int], timeout: float,
                   options: DebugOptions = DebugOptions(), fullscreen: str = "auto",
                   quick: bool = False) -> RenderResult:
    """One render in a child of its own."""
    with GLWorker(quick=quick) as worker:
        return worker.render_frame(manifest, root, scene, size, timeout, options, fullscreen)


def render_manifest_limited(root: Path, scene, size: tuple[int, int], debug: DebugOptions = DebugOptions(),
                            fullscreen: str = "auto", *, timeout: float) -> RenderResult:
    """:func:`enigma_pack.app.render.render_manifest` with each step within ``timeout`` seconds
    (``render --timeout``: ``render_pack(..., render=functools.partial(this, timeout=T))``)."""
    return render_limited(load(root), root, scene, size, timeout, debug, fullscreen, quick=quick_work(size, debug))


# -- the child -------------------------------------------------------------------------------


def _child_main(conn, quick: bool) -> None:
    # reason: the child alone renders; the parent (check, render --timeout) never loads moderngl.
    from enigma_runtime.precompile import CompileAhead

    diags = Diagnostics()
    ctx = open_context(diags, quick=quick)
    info = None
    if ctx is not None:
        info = {k: str(v) for k, v in ctx.info.items() if isinstance(k, str) and k.startswith("GL_")}
    conn.send(("ready", info, diags))
    if ctx is None:
        return
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg[0] != "render":
            return
        _, manifest, root, scene, size, options, fullscreen, want_progress = msg

        def watch(pass_id: str, program: str | None) -> None:
            conn.send(("at", pass_id, program))

        def progress(what: str, done: int, total: int) -> None:
            conn.send(("progress", what, done, total))

        options = dataclasses.replace(options, watch=watch, progress=progress if want_progress else None)
        # Helpers compiling ahead are this child's children: they die with it when a limit ends it.
        ahead = CompileAhead.start(ctx, Path(root), manifest, size, quick=quick, fullscreen=fullscreen)
        result = None
        try:
            result = render_frame(manifest, Path(root), ctx, scene, size, options, fullscreen, ahead=ahead)
        except Exception:  # noqa: BLE001 - a bug: its traceback goes to the parent, which raises
            conn.send(("crash", traceback.format_exc()))
            continue
        finally:
            if ahead is not None:
                ahead.stop(completed=result is not None and result.failure is None)
        if result.error is not None:  # runtime exceptions need not survive a pickle: their words do
            result.error = RuntimeError(str(result.error))
        conn.send(("result", result))


# -- what the parent says --------------------------------------------------------------------


def _where(manifest: dict, root: Path, program: str | None) -> Span | None:
    """The line of ``main`` in the program's fragment (or compute) stage, in pack terms."""
    entry = (manifest.get("programs") or {}).get(program or "")
    if not isinstance(entry, dict):
        return None
    stages = entry.get("stages") or {}
    for name in ("fragment", "compute", "geometry", "vertex"):
        stage = stages.get(name)
        if not isinstance(stage, dict) or not stage.get("path"):
            continue
        try:
            text = (Path(root) / stage["path"]).read_text(encoding="utf-8", errors="replace")
        except OSError:
            text = ""
        found = _MAIN.search(text)
        if found is not None:
            mapped = map_line(stage.get("source_map"), text.count("\n", 0, found.start()) + 1)
            if mapped is not None and not mapped[0].startswith("<"):
                return Span(mapped[0], mapped[1], 1)
        if stage.get("entry"):
            return Span(stage["entry"], 1, 1)
    return None


def _step(at: tuple[str, str | None]) -> str:
    pass_id, program = at
    if pass_id == COMPILE_STEP:
        return "Compiling the programs"
    return f"Pass `{pass_id}`" + (f" (program `{program}`)" if program and program != pass_id else "")


_LIMIT_HELP = ("An endless or very long loop? Bound it; if the pass is only slow at this size, "
               "raise the limit with `--timeout SECONDS` (0: no limit)")


def stopped_diagnostic(diags: Diagnostics, span: Span | None, at: tuple, timeout: float,
                       what: str = "the render") -> None:
    """Emit EP448 for step ``at`` (``(pass, program)``), which ran past ``timeout`` (every pass
    before it was finished on the GPU before it was named, so the pass named is the one that overran)."""
    diags.emit("EP448", span, f"{_step(at)} did not finish within {timeout:g} s; {what} was stopped",
               help=_LIMIT_HELP)


def died_diagnostic(diags: Diagnostics, span: Span | None, at: tuple, code: int | None) -> None:
    """Emit EP449: the child ended (``code``: its exit code, negative for a signal) during step ``at``."""
    how = f"signal {-code}" if code is not None and code < 0 else f"exit status {code}"
    step = _step(at)
    diags.emit("EP449", span, f"The GL process died ({how}) during {step[0].lower() + step[1:]}",
               help="A driver crash or out of memory: look at this program, or try another driver")


def _stopped(manifest, root, scene, size, at, timeout: float) -> RenderResult:
    diags = Diagnostics()
    stopped_diagnostic(diags, _where(manifest, root, at[1]), at, timeout)
    return RenderResult(diagnostics=diags, failure=RenderFailure.TIMEOUT, scene=scene, size=tuple(size))


def _died(manifest, root, scene, size, at, code: int | None) -> RenderResult:
    diags = Diagnostics()
    died_diagnostic(diags, _where(manifest, root, at[1]), at, code)
    return RenderResult(diagnostics=diags, failure=RenderFailure.PIPELINE, scene=scene, size=tuple(size))
