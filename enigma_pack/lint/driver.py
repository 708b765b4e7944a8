"""Compile and link flattened program stages through the real GL driver, keeping every info log.

moderngl only provides the headless EGL context; shaders go through raw GL entry points (ctypes), so
the logs of *successful* compiles — the warnings — are kept, which moderngl would drop. Mesa's knobs are
environment variables read once per process when the first EGL display comes up:
``MESA_GL_VERSION_OVERRIDE=4.6COMPAT`` / ``MESA_GLSL_VERSION_OVERRIDE=460`` for a compatibility
context, and ``MESA_SHADER_CACHE_DISABLE=true`` because a shader-cache hit skips the compile and
returns an empty log (warnings vanish on every compile after the first). When this process already
has GL state made without them, the driver runs in a child process that sets them first.

The driver also reports its ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` (:attr:`Driver.shared_limit`):
stages are prepared with it, as the runtime prepares them on its context, so a compute program
whose ``shared`` arrays exceed it is compiled with them in storage buffers, exactly as it renders.

moderngl is imported inside functions only, so importing this module never loads GL.
"""

from __future__ import annotations

import collections
import contextlib
import ctypes
import json
import os
import subprocess
import sys
import tempfile
import queue
import threading
import uuid
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Mapping

from ..core.driverlog import DriverInfo, LogEntry, parse_log
from ..core.glsl.prepare import prepare_stage

__all__ = [
    "Driver",
    "DriverInfo",
    "DriverUnavailable",
    "ProgramResult",
    "StageResult",
]

INSTALL_FIX = (
    "Install Mesa's EGL and software GL driver (`apt-get install libegl1 libgl1-mesa-dri`), "
    "or pass `--no-driver` to lint without compiling"
)

# GL enums (gl.h); named here so the ctypes calls read like the C API.
_GL_VENDOR, _GL_RENDERER, _GL_VERSION = 0x1F00, 0x1F01, 0x1F02
_GL_SHADING_LANGUAGE_VERSION = 0x8B8C
_GL_COMPILE_STATUS, _GL_LINK_STATUS, _GL_INFO_LOG_LENGTH = 0x8B81, 0x8B82, 0x8B84
_GL_MAX_COMPUTE_SHARED_MEMORY_SIZE = 0x8262
_STAGE_ENUMS = {
    "vertex": 0x8B31,
    "tess_control": 0x8E88,
    "tess_eval": 0x8E87,
    "geometry": 0x8DD9,
    "fragment": 0x8B30,
    "compute": 0x91B9,
}
_STAGE_ALIASES = {"tess_evaluation": "tess_eval"}


class DriverUnavailable(Exception):
    """No GL driver could be started; ``str()`` says why, ``fix`` what to install.

    Attributes:
        reason: Why the driver could not be started.
        fix: What to do about it (install Mesa's EGL, or lint with ``--no-driver``).
    """

    def __init__(self, reason: str, fix: str = INSTALL_FIX) -> None:
        super().__init__(reason)
        self.reason = reason
        self.fix = fix


@dataclass(frozen=True, slots=True)
class StageResult:
    """One stage's compile: status, the driver's log as returned, and its parsed entries."""

    stage: str
    ok: bool
    log: str
    entries: tuple[LogEntry, ...]


@dataclass(frozen=True, slots=True)
class ProgramResult:
    """A program's compiles and link. ``ok`` is true only if every stage compiled and the link succeeded.

    When a stage fails to compile the link is not attempted (``link_log`` is empty): a driver's link
    log of an uncompiled shader only repeats that fact.
    """

    ok: bool
    stages: tuple[StageResult, ...]
    link_log: str
    link_entries: tuple[LogEntry, ...]


# --------------------------------------------------------------------------------------------------
# The GL side

_PROBE_WARNING = "#version 110\nvoid main() {{ int probe_{0}; gl_FragColor = vec4(float(probe_{0})); }}\n"


@contextlib.contextmanager
def _mesa_environment(compat: bool) -> Iterator[None]:
    """Set Mesa's knobs for the duration of context creation, leaving values the user set alone."""
    wanted = {"MESA_SHADER_CACHE_DISABLE": "true"}
    if compat:
        wanted |= {"MESA_GL_VERSION_OVERRIDE": "4.6COMPAT", "MESA_GLSL_VERSION_OVERRIDE": "460"}
    else:
        wanted |= {"MESA_GL_VERSION_OVERRIDE": "4.6", "MESA_GLSL_VERSION_OVERRIDE": "460"}
    added = [k for k in wanted if k not in os.environ]
    for k in added:
        os.environ[k] = wanted[k]
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


def _create_context(compat: bool):
    """The context factory: a standalone moderngl context on EGL (tests replace this to simulate no GL)."""
    import moderngl

    with _mesa_environment(compat):
        return moderngl.create_standalone_context(backend="egl")


def _proc_loader() -> Callable[[str], int]:
    """A name -> address lookup for GL entry points of the current context."""
    try:
        egl = ctypes.CDLL("libEGL.so.1")
        get = egl.eglGetProcAddress
        get.restype = ctypes.c_void_p
        get.argtypes = [ctypes.c_char_p]
        return lambda name: get(name.encode("ascii")) or 0
    except (OSError, AttributeError):
        pass
    gl = ctypes.CDLL("libOpenGL.so.0")  # GLVND's dispatch library exports the core entry points

    def lookup(name: str) -> int:
        try:
            return ctypes.cast(getattr(gl, name), ctypes.c_void_p).value or 0
        except AttributeError:
            return 0

    return lookup


class _GL:
    """The dozen raw GL calls this module needs, bound to the context current at construction."""

    def __init__(self) -> None:
        lookup = _proc_loader()
        u, e, i, p = ctypes.c_uint, ctypes.c_uint, ctypes.c_int, ctypes.POINTER

        def fn(name, restype, *argtypes):
            addr = lookup(name)
            if not addr:
                raise DriverUnavailable(f"the GL driver has no `{name}` entry point")
            return ctypes.CFUNCTYPE(restype, *argtypes)(addr)

        self.get_string = fn("glGetString", ctypes.c_char_p, e)
        self.get_integer = fn("glGetIntegerv", None, e, p(i))
        self.create_shader = fn("glCreateShader", u, e)
        self.shader_source = fn("glShaderSource", None, u, i, p(ctypes.c_char_p), p(i))
        self.compile_shader = fn("glCompileShader", None, u)
        self.get_shader_iv = fn("glGetShaderiv", None, u, e, p(i))
        self.get_shader_info_log = fn("glGetShaderInfoLog", None, u, i, p(i), ctypes.c_char_p)
        self.delete_shader = fn("glDeleteShader", None, u)
        self.create_program = fn("glCreateProgram", u)
        self.attach_shader = fn("glAttachShader", None, u, u)
        self.detach_shader = fn("glDetachShader", None, u, u)
        self.link_program = fn("glLinkProgram", None, u)
        self.get_program_iv = fn("glGetProgramiv", None, u, e, p(i))
        self.get_program_info_log = fn("glGetProgramInfoLog", None, u, i, p(i), ctypes.c_char_p)
        self.delete_program = fn("glDeleteProgram", None, u)

    def info(self) -> DriverInfo:
        def s(name: int) -> str:
            value = self.get_string(name)
            return value.decode("utf-8", "replace") if value else ""

        return DriverInfo(s(_GL_VENDOR), s(_GL_RENDERER), s(_GL_VERSION), s(_GL_SHADING_LANGUAGE_VERSION))

    def shared_limit(self) -> int | None:
        """``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` (None when the driver gives none)."""
        value = ctypes.c_int(0)
        self.get_integer(_GL_MAX_COMPUTE_SHARED_MEMORY_SIZE, ctypes.byref(value))
        return value.value if value.value > 0 else None

    def _log(self, get_iv, get_log, obj: int) -> str:
        n = ctypes.c_int(0)
        get_iv(obj, _GL_INFO_LOG_LENGTH, ctypes.byref(n))
        if n.value <= 1:
            return ""
        buf = ctypes.create_string_buffer(n.value)
        get_log(obj, n.value, None, buf)
        return buf.value.decode("utf-8", "replace")

    def compile(self, kind: int, text: str) -> tuple[int, bool, str]:
        shader = self.create_shader(kind)
        if not shader:
            return 0, False, "error: the driver cannot create a shader of this stage\n"
        data = text.encode("utf-8")
        self.shader_source(shader, 1, (ctypes.c_char_p * 1)(data), (ctypes.c_int * 1)(len(data)))
        self.compile_shader(shader)
        status = ctypes.c_int(0)
        self.get_shader_iv(shader, _GL_COMPILE_STATUS, ctypes.byref(status))
        return shader, bool(status.value), self._log(self.get_shader_iv, self.get_shader_info_log, shader)

    def run(self, stages: list[tuple[str, str]], link: bool = True) -> dict:
        """Compile each (stage, text), link them if all compiled (and ``link``); delete every object
        made. Without ``link``, ``linked`` is whether every stage compiled."""
        results, shaders = [], []
        try:
            for stage, text in stages:
                shader, ok, log = self.compile(_STAGE_ENUMS[stage], text)
                if shader:
                    shaders.append(shader)
                results.append([stage, ok, log])
            if not all(ok for _, ok, _ in results) or not results:
                return {"stages": results, "linked": False, "link_log": ""}
            if not link:
                return {"stages": results, "linked": True, "link_log": ""}
            program = self.create_program()
            try:
                for shader in shaders:
                    self.attach_shader(program, shader)
                self.link_program(program)
                status = ctypes.c_int(0)
                self.get_program_iv(program, _GL_LINK_STATUS, ctypes.byref(status))
                link_log = self._log(self.get_program_iv, self.get_program_info_log, program)
                for shader in shaders:
                    self.detach_shader(program, shader)
            finally:
                self.delete_program(program)
            return {"stages": results, "linked": bool(status.value), "link_log": link_log}
        finally:
            for shader in shaders:
                self.delete_shader(shader)

    def shader_cache_active(self) -> bool:
        """Whether a repeated compile is served from Mesa's shader cache (and so loses its log)."""
        text = _PROBE_WARNING.format(uuid.uuid4().hex)
        first = self.run([("fragment", text)])["stages"][0]
        second = self.run([("fragment", text)])["stages"][0]
        return first[1] and bool(first[2]) and not second[2]


class _InProcess:
    """The GL context lives in this process."""

    def __init__(self, ctx) -> None:
        self.ctx = ctx
        with ctx:
            self.gl = _GL()
            self.info = self.gl.info()
            self.shared_limit = self.gl.shared_limit()

    def run(self, stages: list[tuple[str, str]], link: bool = True) -> dict:
        with self.ctx:
            return self.gl.run(stages, link)

    def cache_active(self) -> bool:
        with self.ctx:
            return self.gl.shader_cache_active()

    def close(self) -> None:
        self.ctx.release()


class _Worker:
    """The GL context lives in a child process that set Mesa's environment before any GL was loaded.

    Protocol: one JSON object per line each way. The child's first line is
    ``{"info": …, "shared_limit": …}`` or ``{"error": …}``; then each request
    ``{"stages": [[stage, text], …]}`` (with ``"prepare"`` options: the child prepares them;
    ``"link": false``: compile only) gets one reply.
    """

    def __init__(self, compat: bool) -> None:
        env = dict(os.environ)
        env["ENIGMA_DRIVER_COMPAT"] = "1" if compat else "0"
        # The child must import this package even when it is not installed (a plain checkout).
        root = str(Path(__file__).resolve().parents[2])
        env["PYTHONPATH"] = os.pathsep.join(p for p in (root, env.get("PYTHONPATH")) if p)
        self._stderr = tempfile.TemporaryFile()
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-c", "from enigma_pack.lint.driver import _worker_main; _worker_main()"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
                stderr=self._stderr,
                env=env,
                text=True,
                encoding="utf-8",
            )
        except OSError as exc:
            raise DriverUnavailable(f"cannot start the driver process: {exc}") from None
        self._lock = threading.Lock()
        self._reader: threading.Thread | None = None
        self._writer: threading.Thread | None = None
        self._dead: DriverUnavailable | None = None
        hello = self._receive()
        if "error" in hello:
            self.close()
            raise DriverUnavailable(hello["error"])
        self.info = DriverInfo(**hello["info"])
        limit = hello.get("shared_limit")
        self.shared_limit: int | None = int(limit) if limit else None

    def _receive(self) -> dict:
        line = self.proc.stdout.readline() if self.proc.stdout else ""
        if not line:
            code = self.proc.wait()
            self._stderr.seek(0)
            tail = self._stderr.read().decode("utf-8", "replace").strip().splitlines()[-3:]
            detail = f": {' / '.join(tail)}" if tail else ""
            raise DriverUnavailable(f"the driver process exited with status {code}{detail}")
        return json.loads(line)

    def run(self, stages: list[tuple[str, str]], link: bool = True) -> dict:
        return self.submit(stages, None, link).result()

    def submit(self, stages: list[tuple[str, str]], prepare: dict | None = None, link: bool = True) -> Future:
        """Send a request without waiting; replies come back in order on a reader thread."""
        future: Future = Future()
        with self._lock:
            if self._reader is None:
                self._pending: collections.deque = collections.deque()
                self._reader = threading.Thread(target=self._read_replies, name="enigma-driver-replies", daemon=True)
                self._reader.start()
            if self._dead is not None:
                future.set_exception(self._dead)
                return future
            self._pending.append(future)
            request: dict = {"stages": stages}
            if prepare is not None:
                request["prepare"] = prepare
            if not link:
                request["link"] = False
            if self._writer is None:
                # Requests go through a writer thread: a write to a full pipe (the child busy
                # compiling) must not stall the front end that submits them.
                self._outbox: queue.SimpleQueue = queue.SimpleQueue()
                self._writer = threading.Thread(target=self._write_requests, name="enigma-driver-requests", daemon=True)
                self._writer.start()
            self._outbox.put(json.dumps(request) + "\n")
        return future

    def _write_requests(self) -> None:
        while True:
            line = self._outbox.get()
            if line is None:
                return
            try:
                assert self.proc.stdin is not None
                self.proc.stdin.write(line)
                self.proc.stdin.flush()
            except (BrokenPipeError, OSError, ValueError):
                return  # the child is gone (or closed); the reader reports how it ended

    def _read_replies(self) -> None:
        while True:
            try:
                reply = self._receive()
            except DriverUnavailable as exc:
                with self._lock:
                    self._dead = exc
                    while self._pending:
                        self._pending.popleft().set_exception(exc)
                return
            with self._lock:
                future = self._pending.popleft() if self._pending else None
            if future is not None:
                future.set_result(reply)

    def cache_active(self) -> bool:
        return False  # the child disabled the cache before its first context

    def close(self) -> None:
        if self._writer is not None:
            self._outbox.put(None)  # the requests already queued are written first
            self._writer.join(timeout=30)
            self._writer = None
        if self.proc.poll() is None:
            with contextlib.suppress(OSError):
                if self.proc.stdin:
                    self.proc.stdin.close()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        if self.proc.stdout:
            self.proc.stdout.close()
        self._stderr.close()


def _worker_main() -> None:
    """Entry point of the driver child process (see :class:`_Worker`)."""
    # Keep the protocol channel clean of anything a driver prints to stdout at the C level.
    proto = os.fdopen(os.dup(1), "w", encoding="utf-8")
    os.dup2(2, 1)

    def send(obj: dict) -> None:
        proto.write(json.dumps(obj) + "\n")
        proto.flush()

    try:
        backend = _InProcess(_create_context(os.environ.get("ENIGMA_DRIVER_COMPAT") == "1"))
    except Exception as exc:  # any failure to bring GL up is reported, not raised, to the parent
        send({"error": _reason(exc)})
        return
    send({"info": backend.info.to_json(), "shared_limit": backend.shared_limit})
    for line in sys.stdin:
        if line.strip():
            request = json.loads(line)
            stages = [tuple(s) for s in request["stages"]]
            prep = request.get("prepare")
            if prep is not None:
                # Preparing here (not in the parent) lets the parent go on preprocessing the next
                # program while this process prepares and compiles: two cores, one pipeline.
                stages = [(st, prepare_stage(text, st, remove_unused=bool(prep.get("remove_unused")),
                                             shared_limit=prep.get("shared_limit"),
                                             core=bool(prep.get("core", True))).text)
                          for st, text in stages]
            send(backend.run(stages, bool(request.get("link", True))))
    backend.close()


def _reason(exc: BaseException) -> str:
    if isinstance(exc, DriverUnavailable):
        return exc.reason
    if isinstance(exc, ImportError):
        return f"moderngl cannot be imported ({exc})"
    text = " ".join(str(exc).split()) or type(exc).__name__
    return f"cannot create an EGL context ({text})"


class Driver:
    """A headless GL driver that compiles and links program stages and returns their logs.

    Args:
        compat: Ask for a compatibility-profile context (Mesa: 4.6 compatibility), which Iris/OptiFine
            programs (``#version 120``, ``… compatibility``) need.
        isolated: Run the driver in a child process. ``None`` (default) decides: in this process when
            the context comes up as asked (compatibility when requested, shader cache off), else in a
            child. A child also keeps a driver crash from taking the caller down.

    Raises:
        DriverUnavailable: No context could be created (no EGL, no Mesa DRI driver, no moderngl).

    Attributes:
        info: The driver's vendor, renderer, version and GLSL version.
        isolated: Whether the driver runs in a child process.
        shared_limit: Its ``GL_MAX_COMPUTE_SHARED_MEMORY_SIZE`` in bytes (None when it gives none).
    """

    def __init__(self, *, compat: bool = True, isolated: bool | None = None) -> None:
        self.compat = compat
        self._backend: _InProcess | _Worker | None = None
        if isolated:
            self._backend = _Worker(compat)
        else:
            try:
                backend = _InProcess(_create_context(compat))
            except Exception as exc:  # EGL/driver failures surface as many exception types
                raise DriverUnavailable(_reason(exc)) from None
            wrong_profile = compat and not backend.info.compat_profile and backend.info.family == "mesa"
            if isolated is None and (wrong_profile or backend.cache_active()):
                # Mesa read its environment when this process first brought up EGL, before we could
                # set it; only a fresh process gets the context asked for.
                backend.close()
                self._backend = _Worker(compat)
            else:
                self._backend = backend
        self.isolated = isinstance(self._backend, _Worker)
        self.info: DriverInfo = self._backend.info
        self.shared_limit: int | None = self._backend.shared_limit

    def compile_program(self, stages: Mapping[str, str]) -> ProgramResult:
        """Compile every stage, then link them into one program if all compiled.

        Args:
            stages: Stage name (``vertex``, ``tess_control``, ``tess_eval``, ``geometry``,
                ``fragment``, ``compute``) -> GLSL text, as prepared by
                :func:`~enigma_pack.core.glsl.prepare.prepare_stage`.

        Returns:
            Per-stage status and logs (in pipeline order) and the link log, parsed in this driver's
            dialect.

        Raises:
            ValueError: An unknown stage name (a programming error).
            DriverUnavailable: The driver was closed, or its process died while compiling.
        """
        if self._backend is None:
            raise DriverUnavailable("the driver was closed")
        return self._result(self._backend.run(self._named(stages)))

    @staticmethod
    def _named(stages: Mapping[str, str]) -> list[tuple[str, str]]:
        order = list(_STAGE_ENUMS)
        named = []
        for stage, text in stages.items():
            canonical = _STAGE_ALIASES.get(stage, stage)
            if canonical not in _STAGE_ENUMS:
                raise ValueError(f"unknown shader stage {stage!r}; expected one of {order}")
            named.append((canonical, text))
        named.sort(key=lambda st: order.index(st[0]))
        return named

    def _result(self, raw: dict) -> ProgramResult:
        dialect = self.info.family
        results = tuple(
            StageResult(stage, bool(ok), log, tuple(parse_log(log, dialect)))
            for stage, ok, log in raw["stages"]
        )
        link_log = raw["link_log"]
        ok = bool(results) and all(r.ok for r in results) and bool(raw["linked"])
        return ProgramResult(ok, results, link_log, tuple(parse_log(link_log, dialect)))

    def submit(self, stages: Mapping[str, str], *, prepare: bool = False, remove_unused: bool = False,
               core: bool = True, link: bool = True) -> Future:
        """Like :meth:`compile_program` but returns at once with a future of the
        :class:`ProgramResult`. With a child-process driver the caller keeps working while the child
        prepares (``prepare=True``: :func:`~enigma_pack.core.glsl.prepare.prepare_stage` there, with
        this driver's :attr:`shared_limit`; ``core=False`` keeps compatibility-profile text as
        written, for the portable verdict) and compiles; in process it runs now. ``link=False``
        compiles the stages only (the result is ok when each compiled): the portable verdict reads
        compile logs, and llvmpipe spends two thirds of a program's time in the link.
        """
        if self._backend is None:
            raise DriverUnavailable("the driver was closed")
        named = self._named(stages)
        outer: Future = Future()
        if isinstance(self._backend, _Worker):
            options = {"remove_unused": remove_unused, "shared_limit": self.shared_limit, "core": core}
            inner = self._backend.submit(named, options if prepare else None, link)

            def done(f: Future) -> None:
                try:
                    outer.set_result(self._result(f.result()))
                except BaseException as exc:  # noqa: BLE001 - handed to the waiting caller
                    outer.set_exception(exc)

            inner.add_done_callback(done)
            return outer
        if prepare:
            named = [(st, prepare_stage(text, st, remove_unused=remove_unused, shared_limit=self.shared_limit,
                                        core=core).text)
                     for st, text in named]
        outer.set_result(self._result(self._backend.run(named, link)))
        return outer

    def close(self) -> None:
        """Release the context (or end the child process). Safe to call twice."""
        if self._backend is not None:
            self._backend.close()
            self._backend = None

    def __enter__(self) -> "Driver":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
