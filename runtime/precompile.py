"""Compile a pipeline's shader code ahead of its first frame, in helper processes (llvmpipe).

**Why.** llvmpipe compiles a program's machine code at the program's first draw, for the GL state
of that draw (attachment formats, blending, depth, the formats and filters of the bound textures),
and it does so on the thread that draws: most of a first preview is spent there (EnigmaDefault at
320×180 on two cores: ~4 s of compiles in a ~7 s render), on one core, while the others wait.

**How.** :meth:`CompileAhead.start` starts one helper per spare core (``python -m
enigma_runtime.precompile``) once the main process's context says the driver is llvmpipe with
Mesa's shader disk cache on. A helper creates its own context the same way (the same ``quick``
setting), builds the same :class:`~enigma_runtime.pipeline.Pipeline` from the same manifest (its
programs linked in the opposite order), and rehearses the passes from the last to the first
(:meth:`Pipeline.rehearse`: the passes before one apply their state without drawing, then the pass
draws a triangle into one pixel): the driver compiles each and writes it to the disk cache the two
processes share. The main process renders forward; before each pass (``pre_pass_hook``) it reads
what the helpers have reported (``start N`` / ``done N`` lines on their standard output): a pass a
helper is compiling is waited for, since the rest of a compile costs less than a whole one; a
helper working on passes the main process has already drawn is stopped, and every helper is
stopped when the first frame ends.

**Pixels cannot change.** A helper writes nothing but the driver's cache, whose entries are keyed by
the code and the whole state it was compiled for; the main process loads what matches and
compiles what does not (a helper that guessed the state wrong costs its core's time, nothing
else). Tests compare the pixels with and without helpers, and count the cache entries a render adds
after its helper has compiled everything (none).

**When not.** No helper starts on another driver, with the disk cache off, on one core, or when a
marker in enigma-pack's cache (``compiled`` namespace, keyed by the programs' sources, the driver
and the runtime's files) says this pipeline was compiled on this machine before: Mesa's cache has
it, and a helper would only take a core from the frame. Helpers die with the main process
(``PR_SET_PDEATHSIG`` on Linux) and are killed after its first frame.
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import os
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from enigma_pack.core.manifest import load
from enigma_pack.core.store import Store, cache_disabled, digest

from .context import create_context
from .mesh import GEOMETRIES
from .meshcache import runtime_fingerprint
from .pipeline import Pipeline
from .programs import PipelineError, compile_program
from .scene import load_scene
from .vertices import VERTEX_DTYPE, Mesh, Region

__all__ = ["HELPER_WAIT_S", "MAX_HELPERS", "CompileAhead", "main", "probe_meshes", "rehearsal_order"]

#: Helpers at most, whatever the core count (each holds a context and the pack's programs).
MAX_HELPERS = 3

#: The longest the main process waits for one pass a helper is compiling, in seconds.
HELPER_WAIT_S = 120.0

#: Pass kinds whose draws or dispatches compile code.
DRAWING_KINDS = ("geometry", "fullscreen", "compute")

_MARKER_VERSION = "1"

_HELPER_MAIN = "import sys; sys.path.pop(0); from enigma_runtime.precompile import main; sys.exit(main())"


def probe_meshes(geometries) -> dict:
    """One triangle per geometry name, in one region that every frustum keeps (a rehearsal's draws)."""
    v = np.zeros(3, VERTEX_DTYPE)
    v["vaPosition"] = [(0.0, 0.0, -1.0), (1.0, 0.0, -1.0), (0.0, 1.0, -1.0)]
    v["vaColor"] = 1.0
    region = Region(np.full(3, -1e9, np.float32), np.full(3, 1e9, np.float32), 0, 3)
    return {name: Mesh(v, np.arange(3, dtype=np.uint32), [region]) for name in geometries}


def rehearsal_order(passes: list[dict], worker: int = 0, workers: int = 1) -> list[int]:
    """The passes helper ``worker`` of ``workers`` compiles, in order: every drawing pass from the
    last to the first, dealt out in turn (the main process goes the other way, so they meet)."""
    order = [i for i in range(len(passes) - 1, -1, -1) if passes[i].get("kind") in DRAWING_KINDS]
    return order[worker::max(1, workers)]


def marker_key(manifest: dict, renderer: str, size: tuple[int, int], quick: bool, fullscreen: str) -> str:
    """What a compiled pipeline's machine code depends on: the stages' sources, the passes, the
    driver, the compile setting, the fullscreen mode and the runtime's own files."""
    stages = []
    for key, record in sorted((manifest.get("programs") or {}).items()):
        for stage, entry in sorted((record.get("stages") or {}).items()):
            stages.append(f"{key}:{stage}:{entry.get('sha256', '')}")
    passes = repr([(p.get("id"), p.get("kind"), p.get("program")) for p in manifest.get("passes") or []])
    return digest("compiled", _MARKER_VERSION, runtime_fingerprint(), renderer, repr(tuple(size)), repr(quick),
                  fullscreen, "\n".join(stages), passes)


def _renderer(ctx) -> str:
    info = getattr(ctx, "info", {}) or {}
    return f"{info.get('GL_RENDERER', '')} | {info.get('GL_VERSION', '')}"


def _disk_cache_on() -> bool:
    if cache_disabled():
        return False
    value = os.environ.get("MESA_SHADER_CACHE_DISABLE", os.environ.get("MESA_GLSL_CACHE_DISABLE", ""))
    return value.lower() not in ("1", "true", "yes")


class _Helper:
    """One helper process and what it has said so far (read from its pipe whenever asked: no thread,
    so nothing it said is missed while the main process's thread is inside a long driver call)."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc = proc
        self.current: int | None = None  # the pass it is compiling
        self.started: list[int] = []
        self.done: set[int] = set()
        self.ended = False
        self._pending = b""
        os.set_blocking(proc.stdout.fileno(), False)

    def poll(self, timeout: float = 0.0) -> None:
        """Take in everything the helper has said, waiting up to ``timeout`` s for a first word."""
        if self.ended:
            return
        fd = self.proc.stdout.fileno()
        while True:
            ready, _, _ = select.select([fd], [], [], timeout)
            if not ready:
                return
            try:
                chunk = os.read(fd, 65536)
            except BlockingIOError:
                return
            if not chunk:
                self.ended, self.current = True, None
                return
            *lines, self._pending = (self._pending + chunk).split(b"\n")
            for line in lines:
                word, _, value = line.decode("ascii", "replace").strip().partition(" ")
                if word == "start" and value.isdigit():
                    self.current = int(value)
                    self.started.append(self.current)
                elif word == "done" and value.isdigit():
                    self.done.add(int(value))
                    self.current = None
            timeout = 0.0

    def wait_done(self, index: int, limit: float) -> None:
        """Wait until the helper has finished pass ``index``, ended, or ``limit`` s have passed."""
        deadline = time.monotonic() + limit
        while index not in self.done and not self.ended:
            left = deadline - time.monotonic()
            if left <= 0:
                return
            self.poll(timeout=min(left, 1.0))

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.poll()
        self.ended, self.current = True, None
        if self.proc.stdout is not None:
            self.proc.stdout.close()


class CompileAhead:
    """Helper processes compiling a pipeline's passes while the main process renders it.

    Use :meth:`start` (None when helpers would not pay), install :meth:`before_pass` as the
    pipeline's ``pre_pass_hook``, and call :meth:`stop` when the render ends.

    Attributes:
        waited: Passes the main process waited for because a helper was compiling them.
        helpers_done: Passes the helpers finished (whether or not the main process drew them since).
    """

    def __init__(self, helpers: list[_Helper], marker: tuple[Store, str] | None):
        self._helpers = helpers
        self._marker = marker
        self._last = -1
        self._frame_done = False
        self.waited: list[int] = []
        self.helpers_done: set[int] = set()

    @classmethod
    def start(cls, ctx, root: Path, manifest: dict, size: tuple[int, int], *, quick: bool = False,
              fullscreen: str = "auto", workers: int | None = None, force: bool = False) -> CompileAhead | None:
        """Start helpers for the pipeline of ``manifest`` (built at ``root``) about to render on ``ctx``.

        Args:
            ctx: The main process's context (its renderer decides).
            root: The built manifest's folder (helpers read it; it must outlive them).
            manifest: The manifest data.
            size: The frame size the pipeline renders.
            quick: The context was created with ``quick`` (:func:`enigma_runtime.context.create_context`);
                helpers create theirs the same way, so their code is the code the frame loads.
            fullscreen: The pipeline's fullscreen mode.
            workers: Helpers to start (default: ``$ENIGMA_PACK_COMPILE_AHEAD`` when set, 0 turning them
                off; else one per core but one, at most :data:`MAX_HELPERS`).
            force: Start helpers even when the marker says the pipeline was compiled before.

        Returns:
            The running helpers, or None when none would pay (not llvmpipe, the disk cache off,
            one core, nothing to draw, or compiled before).
        """
        renderer = _renderer(ctx)
        if "llvmpipe" not in renderer.lower() or not _disk_cache_on():
            return None
        if workers is None:
            asked = os.environ.get("ENIGMA_PACK_COMPILE_AHEAD", "")
            workers = int(asked) if asked.isdigit() else min(MAX_HELPERS, (os.cpu_count() or 1) - 1)
        count = workers
        passes = list(manifest.get("passes") or [])
        if count <= 0 or not rehearsal_order(passes):
            return None
        store = Store("compiled", _MARKER_VERSION)
        key = marker_key(manifest, renderer, size, quick, fullscreen)
        if not force and store.get(key) is not None:
            return None
        helpers = []
        for worker in range(count):
            # `-c` with the current folder taken off the path: nothing there can stand in for a module.
            args = [sys.executable, "-c", _HELPER_MAIN, str(root), "--size", f"{size[0]}x{size[1]}",
                    "--fullscreen", fullscreen, "--worker", f"{worker}/{count}"]
            if quick:
                args.append("--quick")
            try:
                proc = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL)
            except OSError:
                break
            helpers.append(_Helper(proc))
        if not helpers:
            return None
        return cls(helpers, (store, key))

    def before_pass(self, index: int, spec: dict | None = None) -> None:
        """The main process is about to run pass ``index``: wait for a helper compiling it, stop
        helpers that are behind it, stop them all once a second frame begins."""
        if self._frame_done:
            return
        if index <= self._last:
            self._frame_done = True
            self.stop(completed=True)
            return
        self._last = index
        for helper in self._helpers:
            helper.poll()
            if helper.current == index:
                self.waited.append(index)
                helper.wait_done(index, HELPER_WAIT_S)
            self.helpers_done |= helper.done
            # Helpers go from the last pass to the first: one past the main process has nothing left.
            if not helper.ended and helper.started and helper.started[-1] < index:
                helper.stop()

    def stop(self, completed: bool = False) -> None:
        """Stop every helper; ``completed``: the main process drew a whole frame (the marker is
        written, so the next render of this pipeline starts none)."""
        for helper in self._helpers:
            helper.stop()
            self.helpers_done |= helper.done
        if completed and self._marker is not None:
            store, key = self._marker
            store.put(key, b"1")
            self._marker = None


# -- the helper process ------------------------------------------------------------------------------


def probe_size(size: tuple[int, int], factor: int) -> tuple[int, int]:
    """A render target's size in a helper: each side divided by ``factor`` (a power of two), a
    power of two staying one and any other size staying none, which is all of a size the driver's
    compiled code depends on; equal sizes stay equal.

    Examples:
        >>> probe_size((8192, 8192), 16), probe_size((320, 180), 16), probe_size((48, 24), 16)
        ((512, 512), (20, 12), (3, 3))
    """
    def side(d: int) -> int:
        if d & (d - 1) == 0:
            return max(1, d // factor)
        r = max(3, -(-d // factor))
        return r + 1 if r & (r - 1) == 0 else r

    return side(int(size[0])), side(int(size[1]))


#: What a helper divides its render targets' sides by (:func:`probe_size`): the code compiled
#: does not depend on sizes, and a helper holding a pack's 8192² shadow maps would double the
#: memory a render takes and rebuild their mip chains for every pass it rehearses.
PROBE_FACTOR = 16


class HelperPipeline(Pipeline):
    """The helper's pipeline: its programs linked in the opposite order to the main process's, so
    the two link different programs first (the driver's cache serves the other's), and its render
    targets small (:func:`probe_size`)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        specs = self.targets.specs
        for name, spec in list(specs.items()):
            specs[name] = dataclasses.replace(spec, size=probe_size(spec.size, PROBE_FACTOR))

    def _compile_all(self) -> None:
        for key, record in sorted((self.manifest.get("programs") or {}).items(), reverse=True):
            try:
                self.programs[key] = compile_program(self.ctx, self.root, key, record)[0]
            except PipelineError:
                continue


def _die_with_parent() -> None:
    """Ask Linux to kill this process when its parent dies (a no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() == 1:
        os._exit(0)


def main(argv: list[str] | None = None) -> int:
    """The helper: rehearse this worker's passes of the manifest at ROOT, reporting each."""
    ap = argparse.ArgumentParser(prog="python -m enigma_runtime.precompile", description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path)
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--fullscreen", default="auto")
    ap.add_argument("--worker", default="0/1")
    a = ap.parse_args(argv)
    _die_with_parent()

    worker, _, workers = a.worker.partition("/")
    w, _, h = a.size.partition("x")
    ctx = pipe = None
    try:
        ctx = create_context(quick=a.quick)
        manifest = load(a.root)
        pipe = HelperPipeline.from_manifest(manifest, a.root, ctx, (int(w), int(h)), fullscreen=a.fullscreen)
        scene = load_scene(None)
        meshes = probe_meshes(GEOMETRIES)
        for index in rehearsal_order(pipe.passes, int(worker), int(workers or 1)):
            print(f"start {index}", flush=True)
            pipe.rehearse(scene, index, meshes)
            print(f"done {index}", flush=True)
    except Exception:  # noqa: BLE001 - a helper that fails only leaves the compiling to the main process
        return 1
    finally:
        # Releasing the context lets the driver finish writing its disk cache before the exit.
        if pipe is not None:
            pipe.release()
        if ctx is not None:
            ctx.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())
