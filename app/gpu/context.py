"""OpenGL contexts: headless EGL (the default), OSMesa, X11/GLX, and a glfw window.

Every backend yields a *loader*, an object with `load_opengl_function(name)` and `release()`,
handed to moderngl; texlab keeps it too, for the entry points moderngl does not wrap
(app.gpu.glraw). `--backend` or the TEXLAB_BACKEND environment variable picks a headless
backend; `auto` tries EGL, then OSMesa, then X11 where a display is set.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
from dataclasses import dataclass

import moderngl

from app.errors import NoContextError, UsageError
from app.gpu.glraw import RawGL

HEADLESS_BACKENDS = ("egl", "osmesa", "x11")
BACKEND_CHOICES = ("auto", *HEADLESS_BACKENDS)
BACKEND_VARIABLE = "TEXLAB_BACKEND"
OSMESA_VARIABLE = "TEXLAB_OSMESA_LIBRARY"
REQUIRED_GL = 330
PACKAGES_HINT = (
    "install Mesa's EGL and llvmpipe (Debian/Ubuntu: apt-get install libegl1 libgl1-mesa-dri) "
    "or OSMesa (apt-get install libosmesa6)"
)


@dataclass
class GLContext:
    """A moderngl context with the loader it was made from and the backend's name."""

    ctx: moderngl.Context
    loader: object
    backend: str

    def __post_init__(self):
        self.gl = RawGL(self.loader)

    @property
    def renderer(self) -> str:
        return f"{self.ctx.info['GL_RENDERER']} / OpenGL {self.ctx.info['GL_VERSION']}"

    def release(self) -> None:
        self.ctx.release()  # moderngl calls the loader's release() itself


def chosen_backend(requested: str | None) -> str:
    name = (requested or os.environ.get(BACKEND_VARIABLE) or "auto").lower()
    if name not in BACKEND_CHOICES:
        source = "--backend" if requested else BACKEND_VARIABLE
        choices = ", ".join(BACKEND_CHOICES)
        raise UsageError(f"{source}: unknown backend {name!r} (choose {choices})")
    return name


def create_headless(requested: str | None = None) -> GLContext:
    """A standalone context for offscreen rendering, or NoContextError naming what to install."""
    name = chosen_backend(requested)
    candidates = HEADLESS_BACKENDS if name == "auto" else (name,)
    failures = []
    for candidate in candidates:
        if candidate == "x11" and name == "auto" and not os.environ.get("DISPLAY"):
            continue
        try:
            loader = _LOADERS[candidate]()
        except Exception as error:  # each backend fails in its own words; report them all
            failures.append(f"{candidate}: {_one_line(error)}")
            continue
        try:
            ctx = moderngl.create_context(require=REQUIRED_GL, standalone=True, context=loader)
        except Exception as error:
            loader.release()
            failures.append(f"{candidate}: {_one_line(error)}")
            continue
        return GLContext(ctx, loader, candidate)
    raise NoContextError(f"no OpenGL {REQUIRED_GL // 100}.{REQUIRED_GL % 100 // 10} context "
                         f"({'; '.join(failures)}); {PACKAGES_HINT}")


def _one_line(error: Exception) -> str:
    text = " ".join(str(error).split()) or type(error).__name__
    return text[:160]


def _glcontext_loader(backend: str):
    import glcontext

    def create():
        if backend == "egl":
            factory = glcontext.get_backend_by_name("egl")
        else:  # glcontext's default on Linux is X11/GLX: a hidden window on the display
            if not os.environ.get("DISPLAY"):
                raise RuntimeError("DISPLAY is not set")
            factory = glcontext.default_backend()
        return factory(mode="standalone", glversion=REQUIRED_GL)

    return create


class OSMesaLoader:
    """A core-profile OSMesa context made current on a 1 x 1 buffer (texlab renders into its
    own framebuffer objects), with OSMesaGetProcAddress as the function loader."""

    _FORMAT, _RGBA, _DEPTH_BITS, _PROFILE, _CORE = 0x22, 0x1908, 0x30, 0x33, 0x34
    _MAJOR, _MINOR = 0x36, 0x37

    def __init__(self):
        self.lib = self._library()
        self.lib.OSMesaCreateContextAttribs.restype = ctypes.c_void_p
        self.lib.OSMesaCreateContextAttribs.argtypes = [ctypes.POINTER(ctypes.c_int),
                                                        ctypes.c_void_p]
        self.lib.OSMesaMakeCurrent.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_uint,
                                               ctypes.c_int, ctypes.c_int]
        self.lib.OSMesaGetProcAddress.restype = ctypes.c_void_p
        self.lib.OSMesaGetProcAddress.argtypes = [ctypes.c_char_p]
        self.lib.OSMesaDestroyContext.argtypes = [ctypes.c_void_p]
        attributes = (ctypes.c_int * 11)(self._FORMAT, self._RGBA, self._DEPTH_BITS, 24,
                                         self._PROFILE, self._CORE, self._MAJOR, 3,
                                         self._MINOR, 3, 0)
        self.handle = self.lib.OSMesaCreateContextAttribs(attributes, None)
        if not self.handle:
            raise RuntimeError("OSMesaCreateContextAttribs gave no core-profile context")
        self.buffer = (ctypes.c_ubyte * 4)()
        if not self.lib.OSMesaMakeCurrent(self.handle, self.buffer, 0x1401, 1, 1):
            self.release()
            raise RuntimeError("OSMesaMakeCurrent failed")

    @staticmethod
    def _library():
        names = [os.environ.get(OSMESA_VARIABLE)] if os.environ.get(OSMESA_VARIABLE) else [
            "libOSMesa.so.8", "libOSMesa.so.6", ctypes.util.find_library("OSMesa")]
        for name in filter(None, names):
            try:
                return ctypes.CDLL(name)
            except OSError:
                continue
        raise RuntimeError("libOSMesa not found")

    def load_opengl_function(self, name: str) -> int:
        return self.lib.OSMesaGetProcAddress(name.encode()) or 0

    def release(self) -> None:
        if self.handle:
            self.lib.OSMesaDestroyContext(self.handle)
            self.handle = None


_LOADERS = {
    "egl": _glcontext_loader("egl"),
    "x11": _glcontext_loader("x11"),
    "osmesa": OSMesaLoader,
}


class GlfwLoader:
    """The current glfw window's context: the window owns it, so release() does nothing."""

    def load_opengl_function(self, name: str) -> int:
        import glfw

        return glfw.get_proc_address(name) or 0

    def release(self) -> None:
        pass


def window_context() -> GLContext:
    """Wrap the context of the glfw window that is current on this thread."""
    loader = GlfwLoader()
    ctx = moderngl.create_context(require=REQUIRED_GL, context=loader)
    return GLContext(ctx, loader, "window")
