"""The scene description both renderers read: plain, immutable data.

A technique turns its state into a `Frame`; `app.gpu.renderer` draws it with moderngl and
`app.cpu.renderer` draws it with numpy from the OpenGL specification. Nothing here touches
OpenGL.

Conventions, decided once for the whole project:
- Images are numpy uint8 arrays, H x W x 4 (RGBA), row 0 = the top row as a person sees it
  (as Pillow gives them).
- Texture space: (u, v) = (0, 0) is the bottom-left corner of the image as a person sees it
  and v grows upwards, as in OpenGL. Rows cross between the two orders in one function,
  `gl_rows`, wherever they do (uploads, read-backs, the CPU reference's texels and picture).
- Colours are plain RGBA8 unorm values (no sRGB decode), so the fixed-function formulas apply
  to the stored values exactly as in classic OpenGL.
- Space is right-handed, y up, and the camera looks down -z. Both renderers take their
  matrices from the same `Camera` methods (pyglm), so they transform identically.
- Front faces wind counter-clockwise in window space (GL_CCW).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from functools import cached_property
from typing import Protocol

import numpy as np
from pyglm import glm

from app.core.meshmath import face_normals, tangents_from_uv
from app.imaging.mipmap import level_sizes

MIN_FILTERS = (
    "NEAREST",
    "LINEAR",
    "NEAREST_MIPMAP_NEAREST",
    "LINEAR_MIPMAP_NEAREST",
    "NEAREST_MIPMAP_LINEAR",
    "LINEAR_MIPMAP_LINEAR",
)
MAG_FILTERS = ("NEAREST", "LINEAR")
WRAP_MODES = ("REPEAT", "MIRRORED_REPEAT", "CLAMP_TO_EDGE", "CLAMP_TO_BORDER")
# The base internal formats of GL 2.1 table 3.15 (the components a texture stores) and
# table 3.20 (how the texture environment reads them).
BASE_FORMATS = ("ALPHA", "LUMINANCE", "LUMINANCE_ALPHA", "INTENSITY", "RGB", "RGBA")
TEXENV_MODES = ("REPLACE", "MODULATE", "DECAL", "BLEND", "ADD", "COMBINE")
COMBINE_RGB_FUNCTIONS = ("REPLACE", "MODULATE", "ADD", "ADD_SIGNED", "INTERPOLATE", "SUBTRACT",
                         "DOT3_RGB", "DOT3_RGBA")
COMBINE_ALPHA_FUNCTIONS = COMBINE_RGB_FUNCTIONS[:6]
# GL_TEXTURE is the stage's own unit; GL_TEXTUREn any unit's texel (ARB_texture_env_crossbar).
COMBINE_SOURCES = ("TEXTURE", "TEXTURE0", "TEXTURE1", "CONSTANT", "PRIMARY_COLOR", "PREVIOUS")
RGB_OPERANDS = ("SRC_COLOR", "ONE_MINUS_SRC_COLOR", "SRC_ALPHA", "ONE_MINUS_SRC_ALPHA")
ALPHA_OPERANDS = ("SRC_ALPHA", "ONE_MINUS_SRC_ALPHA")
SCALES = (1.0, 2.0, 4.0)
INTERPOLATIONS = ("perspective", "affine")
# Where a texture's mipmap levels come from: none (level 0 only), glGenerateMipmap on the GPU,
# or a chain built on the CPU (ImageTexture.levels) and uploaded level by level.
MIP_SOURCES = ("none", "hardware", "chain")
PROCEDURAL_PATTERNS = ("rings",)
# The rings pattern's data: rings from the centre to the edge, its dark and light wood
# (app.cpu.sampling.rings and shaders/include/procedural.glsl compute it each their own way).
RINGS_COUNT = 7.0
RINGS_DARK = (0.50, 0.24, 0.10)
RINGS_LIGHT = (0.96, 0.80, 0.46)
MAX_TEXTURE_UNITS = 2

Color = tuple[float, float, float, float]
Vec3 = tuple[float, float, float]



def gl_rows(image: np.ndarray) -> np.ndarray:
    """Image rows in OpenGL's order, or back (the flip is its own inverse): glTexImage2D's
    first row is t = 0, the bottom of the picture, window row 0 is the bottom one, and
    glReadPixels returns it first; a picture's first row (Pillow's, a PNG's) is the top.
    The project's one row flip (a contiguous copy)."""
    return np.ascontiguousarray(image[::-1])


def _frozen_array(values, dtype, columns: int, name: str) -> np.ndarray:
    array = np.ascontiguousarray(values, dtype=dtype)
    if array.ndim != 2 or array.shape[1] != columns:
        raise ValueError(f"{name} must have shape (n, {columns}), not {array.shape}")
    array.setflags(write=False)
    return array


def content_key(*parts) -> str:
    """The digest that names frozen data for every cache, GPU and CPU: arrays by dtype, shape
    and bytes, other parts by their repr. Equal data gives equal keys whoever built it, and
    different data different keys (a 128-bit BLAKE2b), so no one invents names by hand."""
    digest = hashlib.blake2b(digest_size=16)
    for part in parts:
        if isinstance(part, np.ndarray):
            digest.update(f"array {part.dtype.str} {part.shape}|".encode())
            digest.update(np.ascontiguousarray(part).data)
        else:
            digest.update(f"{type(part).__name__} {part!r}|".encode())
    return digest.hexdigest()


class _ByContent:
    """Equality and hashing by `key`, the digest of the object's frozen data: two meshes or
    textures holding the same data are one resource (one GPU object, one memo entry)."""

    __slots__ = ()

    def __eq__(self, other):
        return type(other) is type(self) and other.key == self.key

    def __hash__(self):
        return hash(self.key)


def _check(value: str, allowed: tuple[str, ...], what: str) -> None:
    if value not in allowed:
        raise ValueError(f"{what} {value!r} is not one of {', '.join(allowed)}")


@dataclass(frozen=True)
class Sampler:
    """Sampler object state (glSamplerParameter), with OpenGL's names and defaults."""

    min_filter: str = "LINEAR"
    mag_filter: str = "LINEAR"
    wrap_s: str = "REPEAT"
    wrap_t: str = "REPEAT"
    border_color: Color = (0.0, 0.0, 0.0, 0.0)
    lod_bias: float = 0.0
    min_lod: float = -1000.0
    max_lod: float = 1000.0
    max_anisotropy: float = 1.0

    def __post_init__(self):
        _check(self.min_filter, MIN_FILTERS, "min filter")
        _check(self.mag_filter, MAG_FILTERS, "mag filter")
        _check(self.wrap_s, WRAP_MODES, "wrap mode")
        _check(self.wrap_t, WRAP_MODES, "wrap mode")
        if self.max_anisotropy < 1.0:
            raise ValueError("max anisotropy must be at least 1")

    @property
    def uses_mipmaps(self) -> bool:
        return "MIPMAP" in self.min_filter


@dataclass(frozen=True, eq=False)
class ImageTexture(_ByContent):
    """A 2D RGBA8 texture image. `base_format` says which channels the texture holds for the
    texture environment (a LUMINANCE texture keeps L in its red channel). `mipmaps` says
    where levels 1..q come from; for "chain", `levels` holds them, each H x W x 4 uint8 of
    the sizes app.imaging.mipmap.level_sizes gives. `key` is the digest of all of that,
    computed once here: renderers cache uploads by it. `label` is for people only (the file
    names `texlab code` writes, error messages); it is not part of the identity."""

    pixels: np.ndarray
    base_format: str = "RGBA"
    mipmaps: str = "none"
    levels: tuple[np.ndarray, ...] = ()
    label: str = "texture"
    key: str = field(init=False, repr=False)

    def __post_init__(self):
        pixels = np.ascontiguousarray(self.pixels, dtype=np.uint8)
        if pixels.ndim != 3 or pixels.shape[2] != 4 or min(pixels.shape[:2]) < 1:
            raise ValueError(f"texture pixels must be H x W x 4 uint8, not {pixels.shape}")
        pixels.setflags(write=False)
        object.__setattr__(self, "pixels", pixels)
        _check(self.base_format, BASE_FORMATS, "base format")
        _check(self.mipmaps, MIP_SOURCES, "mipmap source")
        levels = tuple(np.ascontiguousarray(level, dtype=np.uint8) for level in self.levels)
        expected = level_sizes(*self.size)[1:] if self.mipmaps == "chain" else []
        if [(level.shape[1], level.shape[0]) for level in levels] != expected or \
                any(level.shape[2] != 4 for level in levels):
            raise ValueError(f"texture {self.label}: levels must be {expected} for a chain")
        for level in levels:
            level.setflags(write=False)
        object.__setattr__(self, "levels", levels)
        object.__setattr__(self, "key", content_key(pixels, self.base_format, self.mipmaps,
                                                    *levels))

    @property
    def size(self) -> tuple[int, int]:
        """(width, height) in texels."""
        return self.pixels.shape[1], self.pixels.shape[0]


@dataclass(frozen=True)
class ProceduralTexture:
    """A texture computed from (u, v) while shading instead of read from an image. The
    sampler's wrap modes still apply to (u, v) first; its filters do not (there are no texels)."""

    pattern: str = "rings"
    key: str = field(init=False, repr=False, compare=False)  # the digest of the parameters

    def __post_init__(self):
        _check(self.pattern, PROCEDURAL_PATTERNS, "procedural pattern")
        object.__setattr__(self, "key", content_key("procedural", self.pattern))

    @property
    def label(self) -> str:
        return f"procedural:{self.pattern}"


@dataclass(frozen=True)
class CombineArg:
    """One argument of a COMBINE function: GL_SRCn_RGB/ALPHA and GL_OPERANDn_RGB/ALPHA."""

    source: str
    operand: str

    def __post_init__(self):
        _check(self.source, COMBINE_SOURCES, "combine source")
        _check(self.operand, RGB_OPERANDS, "combine operand")


DEFAULT_RGB_ARGS = (CombineArg("TEXTURE", "SRC_COLOR"), CombineArg("PREVIOUS", "SRC_COLOR"),
                    CombineArg("CONSTANT", "SRC_ALPHA"))
DEFAULT_ALPHA_ARGS = (CombineArg("TEXTURE", "SRC_ALPHA"), CombineArg("PREVIOUS", "SRC_ALPHA"),
                      CombineArg("CONSTANT", "SRC_ALPHA"))


@dataclass(frozen=True)
class Combine:
    """GL_COMBINE's state, with OpenGL's defaults: GL_COMBINE_RGB/ALPHA, three arguments for
    each, GL_RGB_SCALE and GL_ALPHA_SCALE."""

    rgb: str = "MODULATE"
    alpha: str = "MODULATE"
    rgb_args: tuple[CombineArg, CombineArg, CombineArg] = DEFAULT_RGB_ARGS
    alpha_args: tuple[CombineArg, CombineArg, CombineArg] = DEFAULT_ALPHA_ARGS
    rgb_scale: float = 1.0
    alpha_scale: float = 1.0

    def __post_init__(self):
        _check(self.rgb, COMBINE_RGB_FUNCTIONS, "combine RGB function")
        _check(self.alpha, COMBINE_ALPHA_FUNCTIONS, "combine alpha function")
        if len(self.rgb_args) != 3 or len(self.alpha_args) != 3:
            raise ValueError("COMBINE takes three arguments for RGB and three for alpha")
        for arg in self.alpha_args:
            _check(arg.operand, ALPHA_OPERANDS, "combine alpha operand")
        if self.rgb_scale not in SCALES or self.alpha_scale not in SCALES:
            raise ValueError("GL_RGB_SCALE and GL_ALPHA_SCALE are 1, 2 or 4")


@dataclass(frozen=True)
class TexEnvStage:
    """One texture environment (glTexEnv): how a unit's texel combines with the incoming
    fragment colour. `color` is GL_TEXTURE_ENV_COLOR; `combine` applies in mode COMBINE."""

    mode: str = "MODULATE"
    color: Color = (0.0, 0.0, 0.0, 0.0)
    combine: Combine = field(default_factory=Combine)

    def __post_init__(self):
        _check(self.mode, TEXENV_MODES, "texture environment mode")


@dataclass(frozen=True)
class TextureUnit:
    """A texture bound to a unit with its sampler and environment. `uv_transform` is the
    texture matrix, (scale u, scale v, offset u, offset v): coords = uv * scale + offset,
    applied per vertex (affine maps commute with interpolation); `uv_skew` (b, c) completes
    it to any affine map, u' = su u + b v + ou, v' = c u + sv v + ov (a rotation). `base_level` and
    `max_level` are the texture's GL_TEXTURE_BASE_LEVEL and GL_TEXTURE_MAX_LEVEL (texture
    state, not sampler state: set on the texture object when it is bound)."""

    texture: ImageTexture | ProceduralTexture
    sampler: Sampler = field(default_factory=Sampler)
    env: TexEnvStage = field(default_factory=TexEnvStage)
    uv_set: int = 0
    uv_transform: tuple[float, float, float, float] = (1.0, 1.0, 0.0, 0.0)
    uv_skew: tuple[float, float] = (0.0, 0.0)
    base_level: int = 0
    max_level: int = 1000

    def __post_init__(self):
        if self.uv_set not in (0, 1):
            raise ValueError("uv_set is 0 (uv) or 1 (uv2)")
        if self.base_level < 0 or self.max_level < 0:
            raise ValueError("GL_TEXTURE_BASE_LEVEL and GL_TEXTURE_MAX_LEVEL are not negative")


class ShadingModel(Protocol):
    """How a material's fragments are shaded: the fixed-function texture environment, the
    LOD heat map, Blinn-Phong bump mapping (app.shading, one module each). Both renderers
    draw through the material's model and name none of them: the GPU compiles its
    `programs` (vertex and fragment file under shaders/) with its `defines` and `choices`
    (app.gpu.variants) and sets its `uniforms`; the reference runs its `varyings` (the
    vertex stage) and its fragment stage, `shade` (one picture and its ties) or `span` (the
    conformance model's intervals; `bounded` says whether those constrain the material)."""

    name: str
    programs: tuple[str, str]
    defines: str
    choices: tuple

    def choice_values(self, material: Material) -> tuple[tuple[str, object], ...]: ...
    def unit_columns(self, units: tuple[TextureUnit, ...]) -> tuple[tuple[str, list], ...]: ...
    def uniforms(self, frame: Frame, draw: Draw) -> dict: ...
    def varyings(self, frame: Frame, draw: Draw) -> dict[str, np.ndarray]: ...
    def shade(self, material: Material, fragments, device, textures, frame: Frame): ...
    def span(self, material: Material, fragments, device, textures, frame: Frame): ...
    def bounded(self, material: Material) -> bool: ...


# A shading model by the type of the parameters a Material holds, registered once by the
# model's module (app.shading imports all of them).
_SHADING_MODELS: dict[type, ShadingModel] = {}


def register_shading(parameters: type, model: ShadingModel) -> None:
    """Make `model` the one that draws every material whose `shading` is a `parameters`."""
    if parameters in _SHADING_MODELS:
        raise ValueError(f"{parameters.__name__} already has a shading model")
    _SHADING_MODELS[parameters] = model


def shading_model(parameters) -> ShadingModel:
    """The model that draws a material with these parameters."""
    try:
        return _SHADING_MODELS[type(parameters)]
    except KeyError:
        raise LookupError(f"no shading model draws {type(parameters).__name__} (the models "
                          "register when app.shading is imported)") from None


@dataclass(frozen=True)
class TextureEnvironment:
    """The fixed-function shading model's parameters: none beyond the material's units,
    whose environments (TexEnvStage) say how each texel combines (GL 2.1 section 3.8.13).
    Drawn by app.shading.texture_environment."""


@dataclass(frozen=True)
class Material:
    """How a draw is shaded. With no units the fragment colour is the primary colour.
    `alpha_test` discards fragments whose alpha is below it (GL_ALPHA_TEST, GL_GEQUAL).
    `blend` draws it over what the framebuffer holds, glBlendFunc(GL_SRC_ALPHA,
    GL_ONE_MINUS_SRC_ALPHA): after the fragment stage, outside glTexEnv (GL 4.6 core
    section 17.3.6, GL 2.1 section 4.1.8); a frame's blended draws come after its opaque
    ones (`Frame.drawing_order`). `shading` holds the parameters of the shading model that
    draws it (`model`): the fixed-function texture environment unless told otherwise
    (app.shading)."""

    units: tuple[TextureUnit, ...] = ()
    interpolation: str = "perspective"
    alpha_test: float | None = None
    cull_back_faces: bool = False
    shading: object = TextureEnvironment()
    blend: bool = False

    def __post_init__(self):
        _check(self.interpolation, INTERPOLATIONS, "interpolation")
        if len(self.units) > MAX_TEXTURE_UNITS:
            raise ValueError(f"at most {MAX_TEXTURE_UNITS} texture units")

    @property
    def model(self) -> ShadingModel:
        return shading_model(self.shading)


@dataclass(frozen=True, eq=False)
class Mesh(_ByContent):
    """Indexed triangles. Per vertex: position, normal, uv, uv2, primary colour (RGBA float)
    and tangent (xyz, w = handedness of the bitangent). `key` is the digest of those arrays,
    computed once here: caches hold the geometry by it. `label` is for people only (the
    probe's trace, the comments of `texlab code`); it is not part of the identity.

    Tangents are the mesh's own where it brings them (`given_tangents`), and otherwise
    derived from positions, normals and UVs (meshmath.tangents_from_uv) the first time
    something reads `tangents`: only bump-mapping and DOT3 do, and a million-triangle
    model's take half a second. Derived ones are a function of the other arrays, so the key
    names them by the word "derived" beside those arrays, without computing them."""

    positions: np.ndarray
    indices: np.ndarray
    normals: np.ndarray
    uv: np.ndarray
    uv2: np.ndarray
    colors: np.ndarray
    given_tangents: np.ndarray | None = None
    label: str = "mesh"
    key: str = field(init=False, repr=False)

    def __post_init__(self):
        tangents = "derived" if self.given_tangents is None else self.given_tangents
        uv2 = "uv" if self.uv2 is self.uv else self.uv2  # one array, digested once
        object.__setattr__(self, "key", content_key(self.positions, self.indices, self.normals,
                                                    self.uv, uv2, self.colors, tangents))

    @cached_property
    def tangents(self) -> np.ndarray:
        if self.given_tangents is not None:
            return self.given_tangents
        return _frozen_array(tangents_from_uv(self.positions, self.normals, self.uv,
                                              self.indices), np.float32, 4, "tangents")

    @classmethod
    def build(cls, positions, indices, uv, normals=None, colors=None, uv2=None,
              label: str = "mesh", tangents=None) -> Mesh:
        """A mesh from the arrays a technique has; normals (per face, averaged), white
        colours, uv2 = uv and (when first read) tangents are derived when not given."""
        positions = _frozen_array(positions, np.float32, 3, "positions")
        indices = _frozen_array(indices, np.uint32, 3, "indices")
        uv = _frozen_array(uv, np.float32, 2, "uv")
        count = len(positions)
        if indices.size and indices.max() >= count:
            raise ValueError("an index points past the last vertex")
        if len(uv) != count:
            raise ValueError(f"uv has {len(uv)} rows for {count} vertices")
        if normals is None:
            normals = face_normals(positions, indices)
        normals = _frozen_array(normals, np.float32, 3, "normals")
        colors = _frozen_array(np.ones((count, 4), np.float32) if colors is None else colors,
                               np.float32, 4, "colors")
        uv2 = uv if uv2 is None else _frozen_array(uv2, np.float32, 2, "uv2")
        if tangents is not None:
            tangents = _frozen_array(tangents, np.float32, 4, "tangents")
        for name, array in (("normals", normals), ("uv", uv), ("uv2", uv2), ("colors", colors),
                            ("tangents", uv if tangents is None else tangents)):
            if len(array) != count:
                raise ValueError(f"{name} has {len(array)} rows for {count} vertices")
        return cls(positions, indices, normals, uv, uv2, colors, tangents, label)


@dataclass(frozen=True)
class Camera:
    """A look-at camera with a perspective projection, or an orthographic one when `ortho`
    gives (left, right, bottom, top) in view space."""

    eye: Vec3 = (0.0, 0.0, 3.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y_degrees: float = 45.0
    near: float = 0.1
    far: float = 100.0
    ortho: tuple[float, float, float, float] | None = None

    def view_matrix(self) -> glm.mat4:
        return glm.lookAt(glm.vec3(self.eye), glm.vec3(self.target), glm.vec3(self.up))

    def projection_matrix(self, aspect: float) -> glm.mat4:
        if self.ortho is not None:
            return glm.ortho(*self.ortho, self.near, self.far)
        return glm.perspective(glm.radians(self.fov_y_degrees), aspect, self.near, self.far)


@dataclass(frozen=True)
class Light:
    """A point light (w = 1) or directional light (w = 0) in world space."""

    position: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 0.0)
    color: Vec3 = (1.0, 1.0, 1.0)
    ambient: Vec3 = (0.0, 0.0, 0.0)


IDENTITY: tuple[float, ...] = tuple(float(x) for x in np.eye(4).flatten())


@dataclass(frozen=True)
class Draw:
    """One mesh drawn with one material; `model` is the model matrix, 16 floats column-major."""

    mesh: Mesh
    material: Material = field(default_factory=Material)
    model: tuple[float, ...] = IDENTITY

    def model_matrix(self) -> glm.mat4:
        return glm.mat4(*self.model)


@dataclass(frozen=True)
class Frame:
    """Everything needed to draw one picture: the same Frame drawn by the GPU and by the
    CPU reference must give the same pixels within the technique's declared tolerance.
    `insets` are frames drawn afterwards into rectangles of this one (a magnifier)."""

    camera: Camera
    draws: tuple[Draw, ...]
    lights: tuple[Light, ...] = ()
    clear_color: Color = (0.0, 0.0, 0.0, 1.0)
    insets: tuple[Inset, ...] = ()

    @cached_property  # read at every frame by the GPU renderer: computed once per Frame
    def drawing_order(self) -> tuple[tuple[int, Draw], ...]:
        """(index, draw) in the order both renderers draw them: the opaque draws, then the
        blended ones, each in the order given. Blending is the last step of a fragment
        (over what lies beneath), so what is beneath must be drawn first; the depth test stays
        on (GL_LESS, depth written) for both, so a blended surface hides what is behind it
        that comes later, as it would on any GL drawing in this order."""
        numbered = tuple(enumerate(self.draws))
        blended = [item for item in numbered if item[1].material.blend]
        if not blended:  # most frames: the order given
            return numbered
        return tuple(item for item in numbered if not item[1].material.blend) + tuple(blended)

    def light_vector(self) -> tuple[float, float, float, float]:
        """The first light: (direction towards it, unit length, 0) or (position, 1)."""
        x, y, z, w = self.lights[0].position if self.lights else (0.0, 0.0, 1.0, 0.0)
        if w == 0.0:
            return (*glm.normalize(glm.vec3(x, y, z)), 0.0)
        return (x / w, y / w, z / w, 1.0)

    def normal_matrix(self, draw: Draw) -> glm.mat3:
        """The inverse transpose of the model matrix's 3 x 3 part: it carries normals and
        tangents to world space when the model is scaled unevenly."""
        return glm.transpose(glm.inverse(glm.mat3(draw.model_matrix())))

    def mvp(self, draw: Draw, size: tuple[int, int]) -> glm.mat4:
        """Projection x view x model for a draw on a viewport of `size` (width, height)."""
        camera = self.camera
        return camera.projection_matrix(size[0] / size[1]) * camera.view_matrix() * \
            draw.model_matrix()


@dataclass(frozen=True)
class Inset:
    """A frame drawn into the pixel rectangle (x, y, width, height) of the picture, x and y
    from the bottom-left. x and y must be even: GPUs take derivatives over 2 x 2 quads
    aligned to even pixels, and the inset's quads must be the quads of its own picture."""

    frame: Frame
    rect: tuple[int, int, int, int]

    def __post_init__(self):
        x, y, width, height = self.rect
        if x % 2 or y % 2 or width < 1 or height < 1:
            raise ValueError(f"inset rectangle {self.rect}: x and y even, sizes positive")


def model_tuple(matrix: glm.mat4) -> tuple[float, ...]:
    """A pyglm matrix as the 16-float column-major tuple a Draw holds."""
    return tuple(float(x) for column in matrix.to_tuple() for x in column)
