"""The few OpenGL entry points moderngl does not wrap, called through the context's own loader:
sampler objects with every parameter (moderngl has no MIRRORED_REPEAT, no LOD bias and no
per-axis wrap) and the glIs* queries that prove released objects are really gone."""

from __future__ import annotations

import ctypes

from app.core.scene import Sampler

GL_TEXTURE_MAG_FILTER = 0x2800
GL_TEXTURE_MIN_FILTER = 0x2801
GL_TEXTURE_WRAP_S = 0x2802
GL_TEXTURE_WRAP_T = 0x2803
GL_TEXTURE_BORDER_COLOR = 0x1004
GL_TEXTURE_MIN_LOD = 0x813A
GL_TEXTURE_MAX_LOD = 0x813B
GL_TEXTURE_LOD_BIAS = 0x8501
GL_TEXTURE_MAX_ANISOTROPY = 0x84FE
GL_MAX_TEXTURE_SIZE = 0x0D33
GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_BASE_LEVEL = 0x813C
GL_TEXTURE_MAX_LEVEL = 0x813D
GL_TEXTURE0 = 0x84C0
GL_RGBA = 0x1908
GL_BGRA = 0x80E1
GL_UNSIGNED_INT_8_8_8_8_REV = 0x8367

GL_ENUMS = {
    "NEAREST": 0x2600,
    "LINEAR": 0x2601,
    "NEAREST_MIPMAP_NEAREST": 0x2700,
    "LINEAR_MIPMAP_NEAREST": 0x2701,
    "NEAREST_MIPMAP_LINEAR": 0x2702,
    "LINEAR_MIPMAP_LINEAR": 0x2703,
    "REPEAT": 0x2901,
    "CLAMP_TO_EDGE": 0x812F,
    "CLAMP_TO_BORDER": 0x812D,
    "MIRRORED_REPEAT": 0x8370,
}

_UINT, _INT, _FLOAT = ctypes.c_uint, ctypes.c_int, ctypes.c_float
_SIGNATURES = {
    "glGenSamplers": (None, _INT, ctypes.POINTER(_UINT)),
    "glDeleteSamplers": (None, _INT, ctypes.POINTER(_UINT)),
    "glBindSampler": (None, _UINT, _UINT),
    "glSamplerParameteri": (None, _UINT, _UINT, _INT),
    "glSamplerParameterf": (None, _UINT, _UINT, _FLOAT),
    "glSamplerParameterfv": (None, _UINT, _UINT, ctypes.POINTER(_FLOAT)),
    "glGetIntegerv": (None, _UINT, ctypes.POINTER(_INT)),
    "glUseProgram": (None, _UINT),
    "glActiveTexture": (None, _UINT),
    "glTexParameteri": (None, _UINT, _UINT, _INT),
    "glGenTextures": (None, _INT, ctypes.POINTER(_UINT)),
    "glDeleteTextures": (None, _INT, ctypes.POINTER(_UINT)),
    "glBindTexture": (None, _UINT, _UINT),
    "glTexImage2D": (None, _UINT, _INT, _INT, _INT, _INT, _INT, _UINT, _UINT, ctypes.c_void_p),
    "glIsTexture": (ctypes.c_ubyte, _UINT),
    "glIsBuffer": (ctypes.c_ubyte, _UINT),
    "glIsVertexArray": (ctypes.c_ubyte, _UINT),
    "glIsProgram": (ctypes.c_ubyte, _UINT),
    "glIsSampler": (ctypes.c_ubyte, _UINT),
    "glIsFramebuffer": (ctypes.c_ubyte, _UINT),
}


class RawGL:
    """Entry points resolved once from a loader with `load_opengl_function(name) -> address`."""

    def __init__(self, loader):
        for name, (restype, *argtypes) in _SIGNATURES.items():
            address = loader.load_opengl_function(name)
            if not address:
                raise RuntimeError(f"the OpenGL context has no {name}")
            setattr(self, name, ctypes.CFUNCTYPE(restype, *argtypes)(address))

    def create_sampler(self, state: Sampler, max_anisotropy: float) -> int:
        name = _UINT(0)
        self.glGenSamplers(1, ctypes.byref(name))
        glo = name.value
        self.glSamplerParameteri(glo, GL_TEXTURE_MIN_FILTER, GL_ENUMS[state.min_filter])
        self.glSamplerParameteri(glo, GL_TEXTURE_MAG_FILTER, GL_ENUMS[state.mag_filter])
        self.glSamplerParameteri(glo, GL_TEXTURE_WRAP_S, GL_ENUMS[state.wrap_s])
        self.glSamplerParameteri(glo, GL_TEXTURE_WRAP_T, GL_ENUMS[state.wrap_t])
        border = (_FLOAT * 4)(*state.border_color)
        self.glSamplerParameterfv(glo, GL_TEXTURE_BORDER_COLOR, border)
        self.glSamplerParameterf(glo, GL_TEXTURE_LOD_BIAS, state.lod_bias)
        self.glSamplerParameterf(glo, GL_TEXTURE_MIN_LOD, state.min_lod)
        self.glSamplerParameterf(glo, GL_TEXTURE_MAX_LOD, state.max_lod)
        if max_anisotropy > 1.0:
            anisotropy = min(state.max_anisotropy, max_anisotropy)
            self.glSamplerParameterf(glo, GL_TEXTURE_MAX_ANISOTROPY, anisotropy)
        return glo

    def set_texture_levels(self, unit: int, base_level: int, max_level: int) -> None:
        """GL_TEXTURE_BASE_LEVEL and GL_TEXTURE_MAX_LEVEL of the 2D texture bound to `unit`."""
        self.glActiveTexture(GL_TEXTURE0 + unit)
        self.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, base_level)
        self.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, max_level)

    def create_bgra_texture(self, size: tuple[int, int]) -> int:
        """A 2D texture of `size`, 8-bit RGBA stored in BGRA order, one level, no data.
        The unsized internal format GL_RGBA with BGRA data is what lets Mesa choose its
        B8G8R8A8 storage (moderngl asks for GL_RGBA8, which Mesa stores as R8G8B8A8); the
        values are the same 8-bit unorm either way."""
        name = _UINT()
        self.glGenTextures(1, ctypes.byref(name))
        self.glBindTexture(GL_TEXTURE_2D, name.value)
        self.glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA, size[0], size[1], 0, GL_BGRA,
                          GL_UNSIGNED_INT_8_8_8_8_REV, None)
        self.glBindTexture(GL_TEXTURE_2D, 0)
        return name.value

    def delete_texture(self, glo: int) -> None:
        self.glDeleteTextures(1, ctypes.byref(_UINT(glo)))

    def delete_sampler(self, glo: int) -> None:
        self.glDeleteSamplers(1, ctypes.byref(_UINT(glo)))

    def get_integer(self, pname: int) -> int:
        value = _INT(0)
        self.glGetIntegerv(pname, ctypes.byref(value))
        return value.value
