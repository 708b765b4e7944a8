"""Turn "give me a GPU" into a headless moderngl context, plus the few GL calls moderngl lacks.

The runtime needs OpenGL 4.3 core (compute shaders, image load/store, per-draw-buffer blending).
Headless means EGL: Mesa's llvmpipe in CI, the vendor driver on a GPU machine. moderngl has no API
for per-attachment blend state, so :class:`IndexedGL` fetches ``glEnablei`` and friends through the
window system's ``GetProcAddress`` and calls them with ctypes.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
import os

__all__ = ["ContextError", "create_context", "IndexedGL", "REQUIRED_GL", "TexLevels", "proc_address_loader",
           "use_shader_cache"]

#: OpenGL version the runtime needs, as moderngl's ``version_code``.
REQUIRED_GL = 430

_INSTALL_HINT = "install Mesa's EGL and GL drivers (`apt-get install libegl1 libgl1-mesa-dri`)"


class ContextError(RuntimeError):
    """No usable OpenGL context: no EGL library, no driver, or a GL older than 4.3."""

    fix = _INSTALL_HINT


def use_shader_cache() -> None:
    """Point Mesa's shader disk cache into enigma-pack's cache folder (``…/enigma-pack/mesa``), so one
    ``$ENIGMA_PACK_CACHE`` (a CI cache, a test session) holds every cache and a second render of
    the same programs skips the compiles; with ``$ENIGMA_PACK_NO_CACHE`` Mesa's cache is off too.
    A folder the user chose (``MESA_SHADER_CACHE_DIR``) or a disabled cache is left as it is. Mesa
    reads this when the driver loads, so it is set before the first context of the process.
    """
    # reason: context.py stays importable with nothing but the standard library (ContextError is
    # caught by callers that may lack GL); the cache folder is only needed when a context is made.
    from enigma_pack.core.store import cache_disabled, default_cache_dir

    if cache_disabled():
        os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
        return
    if "MESA_SHADER_CACHE_DIR" in os.environ or "MESA_GLSL_CACHE_DIR" in os.environ:
        return
    folder = str(default_cache_dir() / "mesa")
    try:
        # Mesa creates the last folder only: without its parent it turns the cache off.
        os.makedirs(folder, exist_ok=True)
    except OSError:
        pass
    os.environ["MESA_SHADER_CACHE_DIR"] = folder
    os.environ["MESA_GLSL_CACHE_DIR"] = folder  # the name Mesa before 19.3 reads


#: Pixels × frames up to which a render counts as a quick preview (:func:`create_context`'s
#: ``quick``): 320×180 at 4 frames, measured below.
QUICK_WORK = 320 * 180 * 4


def create_context(require: int = REQUIRED_GL, backend: str = "egl", *, quick: bool = False):
    """Create a standalone (headless) moderngl context.

    Args:
        require: Minimum OpenGL version as moderngl's version code (430 = 4.3).
        backend: moderngl standalone backend; ``"egl"`` works without a display.
        quick: The context renders little (a preview: a few small frames). On llvmpipe its shaders
            are then compiled without LLVM's optimisation passes (``GALLIVM_PERF=nopt``, unless
            the user set ``GALLIVM_PERF``): most of a first preview is llvmpipe compiling shader
            variants at their first draw, and measured on EnigmaDefault (2-core VM) a first 320×180
            render went 6.9 → 5.3 s with the same pixels (max |Δ| 0), while a 1280×720 frame ran
            ~10 % slower. Mesa reads the variable when the driver loads: it is set only around the
            creation of the process's first context and restored after, so nothing else inherits it.

    Returns:
        A ``moderngl.Context`` of at least version ``require``.

    Raises:
        ContextError: The context cannot be created; the message says what to install.
    """
    try:
        import moderngl  # reason: a missing moderngl becomes a ContextError, and ContextError imports without GL
    except ImportError as exc:  # pragma: no cover - moderngl is a hard dependency
        raise ContextError(f"moderngl is not importable ({exc}); reinstall enigma-pack") from None
    major, minor = divmod(require, 100)
    minor //= 10
    use_shader_cache()
    # Mesa (llvmpipe: OpenGL 4.5) refuses `#version 460`, which packs declare and GPU drivers take;
    # lint's driver compiles with the same override, so both accept what Iris would compile. Mesa
    # reads these when the context is made; they are set only around that, as GALLIVM_PERF is.
    overrides = {"MESA_GL_VERSION_OVERRIDE": "4.6", "MESA_GLSL_VERSION_OVERRIDE": "460"}
    if quick:
        overrides["GALLIVM_PERF"] = "nopt"
    added = [k for k in overrides if k not in os.environ]
    for k in added:
        os.environ[k] = overrides[k]
    try:
        ctx = moderngl.create_standalone_context(backend=backend, require=require)
    except Exception as exc:  # noqa: BLE001 - glcontext raises bare Exceptions for missing libraries
        reason = str(exc).strip() or type(exc).__name__
        raise ContextError(
            f"cannot create a headless OpenGL {major}.{minor} core context through {backend.upper()} "
            f"({reason}); {_INSTALL_HINT}"
        ) from None
    finally:
        for k in added:
            os.environ.pop(k, None)
    if ctx.version_code < require:
        found = ctx.version_code
        ctx.release()
        raise ContextError(
            f"the driver offers OpenGL {found // 100}.{found % 100 // 10}, the runtime needs {major}.{minor}; "
            f"{_INSTALL_HINT}"
        )
    return ctx


@functools.cache
def proc_address_loader():
    """Return ``name -> address`` for GL entry points of the current context, or None.

    Found once per process: ``ctypes.util.find_library`` runs ``ldconfig`` (~5 ms), and every
    helper of the runtime (image copies, texture clears, indexed blending, …) asks for it; the
    loader itself looks each name up in whatever context is current.
    """
    for lib, fn in (("EGL", "eglGetProcAddress"), ("GL", "glXGetProcAddressARB")):
        path = ctypes.util.find_library(lib)
        if path is None:
            continue
        try:
            handle = ctypes.CDLL(path)
            get = getattr(handle, fn)
        except (OSError, AttributeError):
            continue
        get.restype = ctypes.c_void_p
        get.argtypes = [ctypes.c_char_p]
        return lambda name, get=get: get(name.encode("ascii"))
    return None


_GL_BLEND = 0x0BE2
_FACTORS = {
    "ZERO": 0,
    "ONE": 1,
    "SRC_COLOR": 0x0300,
    "ONE_MINUS_SRC_COLOR": 0x0301,
    "SRC_ALPHA": 0x0302,
    "ONE_MINUS_SRC_ALPHA": 0x0303,
    "DST_ALPHA": 0x0304,
    "ONE_MINUS_DST_ALPHA": 0x0305,
    "DST_COLOR": 0x0306,
    "ONE_MINUS_DST_COLOR": 0x0307,
    "SRC_ALPHA_SATURATE": 0x0308,
}


def blend_factor(name: str) -> int:
    """GL enum of a manifest blend factor name (``SRC_ALPHA`` -> 0x0302)."""
    return _FACTORS[name]


class IndexedGL:
    """Per-draw-buffer blend state (GL 4.0 ``glEnablei``/``glBlendFuncSeparatei``) through ctypes.

    ``available`` is False when the entry points cannot be found (an unusual window system); the
    pipeline then blends every attachment like the first and reports it.
    """

    def __init__(self) -> None:
        self.available = False
        loader = proc_address_loader()
        if loader is None:
            return
        two = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint)
        five = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint, ctypes.c_uint)
        addresses = {n: loader(n) for n in ("glEnablei", "glDisablei", "glBlendFuncSeparatei")}
        if not all(addresses.values()):
            return
        self._enable = two(addresses["glEnablei"])
        self._disable = two(addresses["glDisablei"])
        self._func = five(addresses["glBlendFuncSeparatei"])
        self.available = True

    def set_blend(self, index: int, blend) -> None:
        """Set draw buffer ``index`` to a manifest blend value (``"off"`` or a factor mapping)."""
        if blend == "off" or blend is None:
            self._disable(_GL_BLEND, index)
            return
        self._enable(_GL_BLEND, index)
        self._func(
            index,
            _FACTORS[blend["src"]],
            _FACTORS[blend["dst"]],
            _FACTORS[blend["src_alpha"]],
            _FACTORS[blend["dst_alpha"]],
        )


class ImageCopy:
    """Exact texture-to-texture copies (GL 4.3 ``glCopyImageSubData``) through ctypes.

    Depth snapshots (depthtex1/2, shadowtex1) must be bit-exact copies: redrawing depth through
    ``gl_FragDepth`` rounds 24-bit depth on Mesa, so ``depthtex0 != depthtex1`` where nothing
    translucent was drawn. ``available`` is False when the entry point is missing.
    """

    _GL_TEXTURE_2D = 0x0DE1

    def __init__(self) -> None:
        self.available = False
        loader = proc_address_loader()
        if loader is None:
            return
        address = loader("glCopyImageSubData")
        if not address:
            return
        u, i = ctypes.c_uint, ctypes.c_int
        self._copy = ctypes.CFUNCTYPE(None, u, u, i, i, i, i, u, u, i, i, i, i, i, i, i)(address)
        self.available = True

    def copy_2d(self, src_glo: int, dst_glo: int, width: int, height: int) -> None:
        t = self._GL_TEXTURE_2D
        self._copy(src_glo, t, 0, 0, 0, 0, dst_glo, t, 0, 0, 0, 0, width, height, 1)


class TexLevels:
    """Define the mip levels of a 2D texture with ``glTexImage2D`` through ctypes (moderngl defines level 0 only).

    ``Texture.build_mipmaps`` (``glGenerateMipmap``) both defines the levels and fills them; on
    llvmpipe its first use for each format compiles a blit shader that no disk cache keeps (~0.1 s a
    format, every process). Where the runtime fills the levels itself (the compute mip chain, the
    atlas's levels made on the CPU), it defines them here instead. ``available`` is False when an
    entry point is missing; callers then fall back to ``build_mipmaps``.
    """

    _TEXTURE_2D, _INTERNAL_FORMAT, _UNPACK_ALIGNMENT = 0x0DE1, 0x1003, 0x0CF5
    _RGBA, _UNSIGNED_BYTE, _FLOAT = 0x1908, 0x1401, 0x1406

    def __init__(self) -> None:
        self.available = False
        loader = proc_address_loader()
        names = ("glTexImage2D", "glGetTexLevelParameteriv", "glPixelStorei")
        addresses = [loader(n) if loader is not None else None for n in names]
        if not all(addresses):
            return
        u, i, p = ctypes.c_uint, ctypes.c_int, ctypes.c_void_p
        self._image = ctypes.CFUNCTYPE(None, u, i, i, i, i, i, u, u, p)(addresses[0])
        self._level_param = ctypes.CFUNCTYPE(None, u, i, u, ctypes.POINTER(i))(addresses[1])
        self._store = ctypes.CFUNCTYPE(None, u, i)(addresses[2])
        self.available = True

    def define(self, ctx, texture, sizes, data=None) -> None:
        """Define levels ``1 … len(sizes) - 1`` of ``texture`` at ``sizes`` (level 0's size first).

        Args:
            ctx: The moderngl context (its spare texture unit is used for the binding).
            texture: A moderngl 2D colour texture with level 0 defined.
            sizes: ``(width, height)`` of every level, level 0 first.
            data: Optional ``(height, width, 4)`` uint8 arrays for levels 1…, uploaded as RGBA8;
                without them the levels are defined empty (their contents undefined until written).
        """
        texture.use(location=ctx.default_texture_unit)
        internal = ctypes.c_int(0)
        self._level_param(self._TEXTURE_2D, 0, self._INTERNAL_FORMAT, ctypes.byref(internal))
        self._store(self._UNPACK_ALIGNMENT, 1)
        for level, (w, h) in enumerate(sizes[1:], start=1):
            if data is not None:
                import numpy as np  # reason: only the levels uploaded from arrays need it

                pixels = np.ascontiguousarray(data[level - 1], dtype=np.uint8)
                self._image(self._TEXTURE_2D, level, internal.value, w, h, 0, self._RGBA, self._UNSIGNED_BYTE,
                            pixels.ctypes.data)
            else:
                self._image(self._TEXTURE_2D, level, internal.value, w, h, 0, self._RGBA, self._FLOAT, None)


class TexClear:
    """Clear a whole texture level without a framebuffer (GL 4.4 ``glClearTexImage``) through ctypes.

    Colour is passed as four floats (``GL_RGBA``/``GL_FLOAT``, converted to the texture's format as
    an upload would be), integer textures as four ints or uints (``GL_RGBA_INTEGER``), depth as one
    float. ``available`` is False when the entry point is missing.
    """

    _RGBA, _RGBA_INTEGER, _DEPTH = 0x1908, 0x8D99, 0x1902
    _FLOAT, _INT, _UINT = 0x1406, 0x1404, 0x1405

    def __init__(self) -> None:
        self.available = False
        loader = proc_address_loader()
        address = loader("glClearTexImage") if loader is not None else None
        if not address:
            return
        self._clear = ctypes.CFUNCTYPE(None, ctypes.c_uint, ctypes.c_int, ctypes.c_uint, ctypes.c_uint,
                                       ctypes.c_void_p)(address)
        self.available = True

    def color(self, glo: int, rgba, integer: str | None = None) -> None:
        """Clear level 0 of texture ``glo`` to ``rgba``; ``integer`` is ``"i"`` or ``"u"`` for
        integer textures."""
        if integer == "i":
            value = (ctypes.c_int32 * 4)(*(int(v) for v in rgba))
            fmt, typ = self._RGBA_INTEGER, self._INT
        elif integer == "u":
            value = (ctypes.c_uint32 * 4)(*(max(0, int(v)) for v in rgba))
            fmt, typ = self._RGBA_INTEGER, self._UINT
        else:
            value = (ctypes.c_float * 4)(*(float(v) for v in rgba))
            fmt, typ = self._RGBA, self._FLOAT
        self._clear(glo, 0, fmt, typ, ctypes.cast(value, ctypes.c_void_p))

    def depth(self, glo: int, value: float = 1.0) -> None:
        """Clear level 0 of depth texture ``glo`` to ``value``."""
        v = ctypes.c_float(value)
        self._clear(glo, 0, self._DEPTH, self._FLOAT, ctypes.cast(ctypes.byref(v), ctypes.c_void_p))


class LayeredImageBind:
    """``glBindImageTexture`` with ``layered = GL_TRUE`` (GL 4.2) through ctypes.

    moderngl binds a 3D texture to an image unit non-layered, which exposes only its first slice;
    a ``image3D`` uniform needs every slice. ``available`` is False when the entry point is missing.
    """

    _READ_WRITE = 0x88BA

    def __init__(self) -> None:
        self.available = False
        loader = proc_address_loader()
        if loader is None:
            return
        address = loader("glBindImageTexture")
        if not address:
            return
        u, i, b = ctypes.c_uint, ctypes.c_int, ctypes.c_ubyte
        self._bind = ctypes.CFUNCTYPE(None, u, u, i, b, i, u, u)(address)
        self.available = True

    def bind(self, unit: int, glo: int, gl_format: int, level: int = 0) -> None:
        self._bind(unit, glo, level, 1, 0, self._READ_WRITE, gl_format)
