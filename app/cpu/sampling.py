"""Texture sampling from the OpenGL 4.6 specification, section 8.14, in numpy.

One texture() call (`sample_image`) reads as the specification does: the fragments'
`Footprint` (coordinates and their derivatives) gives lambda (8.14.1, `level_of_detail`),
lambda the magnification or minification filter (8.15, 8.14) and the level or levels
(8.14.3, `_mipmapped`), each level its texels and their filter (8.14.2, `nearest`,
`bilinear`), and an incomplete texture its fixed value (8.17). The levels come from a
`TextureStore`, built once per texture.

Texel space: u = s * width, v = t * height at the level sampled; texel (i, j) covers
[i, i+1) x [j, j+1) and row j = 0 is the bottom row of the picture (the image's last row):
`Levels` takes the images through app.core.scene.gl_rows, the project's one row flip.

Every function takes arrays of N sample positions and returns N results, so one call samples
a whole draw. Sampling also reports *ties*: samples so close to a decision boundary (a texel
edge under NEAREST, a level boundary under *_MIPMAP_NEAREST, a weight step of fixed-point
hardware) that float32 hardware and this reference may rightly disagree. How close is close
comes with each sample: `error`, the bound on how far the GPU's coordinates may lie from
these (app.cpu.raster's interpolation error model).

Two precision models:
- SPEC: the specification's arithmetic: lambda = log2(rho) in float64, float weights (the
  filters' lerps on the 8-bit texels in FILTER_FLOAT, float32, which is exact enough).
- LLVMPIPE: what Mesa 22.3's llvmpipe was measured to do (docs in README): lambda =
  0.5 * fast_log2(rho^2) with fast_log2(x) = exponent + mantissa - 1; under REPEAT and
  CLAMP_TO_EDGE bilinear weights rounded to 8 bits and each lerp rounded to 8 bits; the
  weight between two mip levels truncated to 8 bits. (With a border colour that is not a
  whole 8-bit step, its bilinear blends were seen up to 1 LSB from both models: texlab's
  scenes use whole steps.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.scene import (
    RINGS_COUNT,
    RINGS_DARK,
    RINGS_LIGHT,
    ImageTexture,
    ProceduralTexture,
    Sampler,
    TextureUnit,
    gl_rows,
)
from app.cpu import trace

# llvmpipe and the spec: GL_MAX_TEXTURE_LOD_BIAS is at least 2; Mesa reports 16.
MAX_TEXTURE_LOD_BIAS = 16.0
# A filtered sample is a tie when the coordinates' error bound, times how fast the colour
# changes there, could move it by more than this (in 8-bit steps).
SENSITIVITY_TIE_LSB = 0.5
FIXED_POINT_WRAPS = ("REPEAT", "CLAMP_TO_EDGE")
# The filters' arithmetic on 0..255 texel values. float32 carries 24 bits: 8-bit texels,
# their differences and lerps keep at least 14 bits below the last 8-bit step (error under
# 1e-4 step, far inside ROUNDING_TIE_LSB), and lerps between equal texels stay exact.
FILTER_FLOAT = np.float32
# Samples filtered at once: a chunk's temporaries stay in the processor's cache and their
# memory is reused, where whole-draw temporaries would each be fresh pages to fault in.
CHUNK = 16384
# Anisotropic probes set up at once: fewer than CHUNK, as each probe has several arrays of
# its own (position, level, weight) besides its filtering.
PROBE_CHUNK = 4096


@dataclass(frozen=True)
class PrecisionModel:
    name: str
    fast_log2: bool  # lambda = 0.5 * fast_log2(rho^2) rather than log2(rho)
    fixed_point: bool  # 8-bit filter weights and rounded lerps, as measured on llvmpipe
    log2_allowance: float  # how far the GPU's lambda may be from this model's, beyond what
    # the coordinates' error explains
    doc: str


SPEC = PrecisionModel(
    "spec", fast_log2=False, fixed_point=False, log2_allowance=0.045,
    doc="the specification in float64 (float32 lerps of 8-bit texels); the spec lets lambda "
        "be approximated, and llvmpipe's differs from log2 by up to 0.043, so level choices "
        "that close to a boundary are ties")
LLVMPIPE = PrecisionModel(
    "llvmpipe", fast_log2=True, fixed_point=True, log2_allowance=1e-6,
    doc="llvmpipe's measured arithmetic: fast log2 of rho squared, 8-bit weights, rounded "
        "8-bit lerps, 8-bit mip weights")
MODELS = {model.name: model for model in (SPEC, LLVMPIPE)}


class Texels:
    """One level's 8-bit texels indexed [j, i] with j = 0 at the bottom, kept as one 32-bit
    word per texel (its R, G, B, A bytes in memory order), so that a single take gathers the
    four channels of a texel at once. `channels`: how many of them the sampler reads (a
    shader that reads only red need not filter four)."""

    def __init__(self, rows: np.ndarray, channels: int | None = None):
        height, width, stored = rows.shape
        rgba = np.zeros((height, width, 4), dtype=np.uint8)
        rgba[..., :stored] = rows
        self.words = rgba.view(np.uint32).reshape(height * width)
        self.width, self.height = width, height
        self.channels = channels or stored

    def first_channels(self, count: int) -> Texels:
        texels = Texels.__new__(Texels)
        texels.__dict__.update(self.__dict__, channels=count)
        return texels

    def gather(self, i: np.ndarray, j: np.ndarray, border=None) -> np.ndarray:
        """The texels at wrapped integer coordinates as channel planes (channels x N) of
        0..255 values in FILTER_FLOAT. With a `border` colour (CLAMP_TO_BORDER), coordinates
        outside the image read as that colour."""
        index, outside = self._index(i, j, border)
        words = np.take(self.words, index)
        planes = words.view(np.uint8).reshape(-1, 4)[:, :self.channels].T.astype(FILTER_FLOAT)
        return self._bordered(planes, outside, border)

    def gather64(self, i: np.ndarray, j: np.ndarray, border=None) -> np.ndarray:
        """`gather` in float64 (the same 0..255 values), taken from the level's float64
        channel planes, made the first time and kept with the level: the conformance
        model's intervals read float64 texels, and a texture's levels outlive one render
        (TextureStore), so the conversion is done once per level, not once per gather."""
        planes = self.__dict__.get("_planes64")  # texels x 4
        if planes is None:  # all four channels: first_channels' copies share them
            planes = self.words.view(np.uint8).reshape(-1, 4).astype(np.float64)
            self._planes64 = planes
            self._narrow64 = {4: planes}  # and the planes of fewer channels, made as asked
        narrow = self._narrow64.get(self.channels)
        if narrow is None:  # rows of just the channels read: their planes stay unstrided
            narrow = self._narrow64[self.channels] = np.ascontiguousarray(
                planes[:, :self.channels])
        index, outside = self._index(i, j, border)
        # texel by texel (a row of its channels is one read), then as channel planes
        return self._bordered(np.take(narrow, index, axis=0).T, outside, border)

    def _index(self, i, j, border):
        """The texels' flat indices, and with a `border`, which coordinates lie outside the
        image (those read a clamped texel here, replaced by the border in `_bordered`)."""
        if border is None:
            return j * self.width + i, None
        outside = (i < 0) | (i >= self.width) | (j < 0) | (j >= self.height)
        return np.clip(j, 0, self.height - 1) * self.width + np.clip(i, 0, self.width - 1), \
            outside

    def _bordered(self, planes, outside, border):
        """The gathered planes with the border colour (0..255) where a coordinate is outside."""
        if border is None or not outside.any():
            return planes
        border = np.asarray(border, dtype=np.float64)[:self.channels, None] * 255.0
        return np.where(outside, border, planes)


class Levels:
    """A texture's mipmap levels as the sampler reads them: `Texels` indexed [j, i] with
    j = 0 at the bottom (gl_rows), level 0 first."""

    def __init__(self, images: list[np.ndarray]):
        self.texels = [Texels(gl_rows(np.asarray(image))) for image in images]
        # Mipmap complete (8.17): every level from the base down to 1 x 1 is there (a 1 x 1
        # texture is its own whole chain); a texture uploaded without its levels is not.
        self.mipmap_complete = bool(self.texels) and self._reaches_one_by_one()
        self.base_defined = bool(self.texels)

    def _reaches_one_by_one(self) -> bool:
        last = self.texels[-1]
        return (last.width, last.height) == (1, 1)

    def between(self, base_level: int, max_level: int) -> Levels:
        """The levels a sampler reads with GL_TEXTURE_BASE_LEVEL and GL_TEXTURE_MAX_LEVEL
        (GL 4.6 8.14.3): level_base becomes level 0 (lambda is computed from its size, and
        magnification reads it), and the last is q = min(p, level_max). Mipmap complete
        (8.17) needs level_base <= level_max and every level up to q; a base past the
        levels defined leaves the texture incomplete for every filter."""
        if (base_level, max_level) == (0, 1000):
            return self
        levels = Levels([])
        levels.texels = self.texels[base_level:max(base_level, max_level) + 1]
        levels.base_defined = base_level < len(self.texels)
        # every level up to q = min(p, level_max): the chain to 1 x 1, or to level_max
        levels.mipmap_complete = levels.base_defined and base_level <= max_level and (
            levels._reaches_one_by_one() or len(levels.texels) == max_level - base_level + 1)
        return levels

    def first_channels(self, count: int) -> Levels:
        """The same levels with only their first `count` channels read: sampled the same,
        channel by channel."""
        levels = Levels([])
        levels.texels = [level.first_channels(count) for level in self.texels]
        levels.mipmap_complete, levels.base_defined = self.mipmap_complete, self.base_defined
        return levels

    @property
    def channels(self) -> int:
        return self.texels[0].channels

    @property
    def last(self) -> int:
        return len(self.texels) - 1

    def size(self, level: int) -> tuple[int, int]:
        return self.texels[level].width, self.texels[level].height


# -- the footprint and its level of detail -------------------------------------------------

@dataclass(frozen=True)
class Footprint:
    """Where one texture() call samples, per fragment (N samples, each N x 2 in (s, t)): the
    coordinates `st`; their derivatives along window x and y, taken per 2 x 2 quad as GPUs
    take them (`ddx` along the quad's first row, `ddy` along its first column, 8.14.1), and
    the quad's other row and column (`other_ddx`, `other_ddy`), which fine or other coarse
    derivatives would take; `error`, the bound on how far a GPU's coordinates may lie from
    these (app.cpu.raster's interpolation error model). Once lambda is known the filters
    need the coordinates alone (`coordinates`)."""

    st: np.ndarray
    ddx: np.ndarray | None
    ddy: np.ndarray | None
    error: np.ndarray
    other_ddx: np.ndarray | None = None
    other_ddy: np.ndarray | None = None

    @staticmethod
    def at(st: np.ndarray, error: np.ndarray | None = None) -> Footprint:
        """Coordinates without derivatives (lambda decided otherwise), exact unless `error`."""
        return Footprint(st, None, None, np.zeros_like(st) if error is None else error)

    def __len__(self) -> int:
        return len(self.st)

    def __getitem__(self, where) -> Footprint:
        """The footprint of the samples `where` (an index, a mask or a slice)."""
        return Footprint(*(None if part is None else part[where] for part in (
            self.st, self.ddx, self.ddy, self.error, self.other_ddx, self.other_ddy)))

    def coordinates(self) -> Footprint:
        """The coordinates and their error alone: what texel selection reads."""
        return Footprint(self.st, None, None, self.error)


@dataclass(frozen=True)
class Lod:
    """lambda per sample (8.14.1, biased and clamped to [MIN_LOD, MAX_LOD]) and its doubt:
    how far the GPU's lambda may lie from it (`lod_doubt`)."""

    value: np.ndarray
    doubt: np.ndarray

    def __getitem__(self, where) -> Lod:
        return Lod(self.value[where], self.doubt[where])


def fast_log2(x: np.ndarray) -> np.ndarray:
    """log2 read off the float's bits: exponent + (mantissa - 1), exact at powers of two."""
    mantissa, exponent = np.frexp(x)
    return (exponent - 1) + (2.0 * mantissa - 1.0)


def level_of_detail(footprint: Footprint, size: tuple[int, int], sampler: Sampler,
                    model: PrecisionModel = SPEC, shader_bias: float = 0.0) -> np.ndarray:
    """lambda of equation 8.6: rho = max(|d(u,v)/dx|, |d(u,v)/dy|) in texels of the base
    level (`size`), then the sum of sampler and shader bias (clamped to
    +-MAX_TEXTURE_LOD_BIAS), then [MIN_LOD, MAX_LOD]."""
    return np.clip(unclamped_lod(footprint, size, sampler, model, shader_bias),
                   sampler.min_lod, sampler.max_lod)


def lod_doubt(footprint: Footprint, size, model=SPEC) -> np.ndarray:
    """How far the GPU's lambda may lie from the reference's: the derivatives are differences
    of two interpolated coordinates, each within the footprint's error, so rho may be off by
    twice that, and lambda by that over rho ln 2; plus the model's own allowance."""
    rho = np.sqrt(_rho_squared(footprint, size))
    with np.errstate(divide="ignore", invalid="ignore"):
        doubt = 2.0 * np.sqrt(_texel_length_squared(footprint.error, size)) / \
            (rho * np.log(2.0))
    return np.where(rho > 0, doubt, np.inf) + model.log2_allowance


def unclamped_lod(footprint: Footprint, size, sampler, model=SPEC,
                  shader_bias=0.0) -> np.ndarray:
    """lambda' (before the MIN_LOD/MAX_LOD clamp): what textureQueryLod reports as y."""
    rho2 = _rho_squared(footprint, size)
    bias = np.clip(sampler.lod_bias + shader_bias, -MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS)
    with np.errstate(divide="ignore"):
        base = 0.5 * (fast_log2(rho2) if model.fast_log2 else np.log2(rho2))
    base = np.where(rho2 > 0, base, -np.inf)
    trace.record("lambda", rho_squared=rho2, size=size, log2_rho=base, bias=bias,
                 fast_log2=model.fast_log2)
    return base + bias


def _rho_squared(footprint: Footprint, size) -> np.ndarray:
    """rho^2: the longer of the two derivatives (N x 2, in s and t), in base-level texels."""
    return np.maximum(_texel_length_squared(footprint.ddx, size),
                      _texel_length_squared(footprint.ddy, size))


def _texel_length_squared(st: np.ndarray, size) -> np.ndarray:
    """|(u, v)|^2 of (s, t) vectors (N x 2): column by column, not a reduction over rows of
    two, which numpy does far slower."""
    u, v = st[:, 0] * size[0], st[:, 1] * size[1]
    return u * u + v * v


# -- texel selection -----------------------------------------------------------------------

def wrap(index: np.ndarray, size: int, mode: str) -> np.ndarray:
    """Integer texel coordinates after the wrap mode (table 8.20). CLAMP_TO_BORDER keeps -1
    and `size` to stand for the border."""
    if mode == "REPEAT":
        if size & (size - 1) == 0:  # a power of two: the mod is the low bits (two's complement)
            return index & (size - 1)
        return np.mod(index, size)
    if mode == "CLAMP_TO_EDGE":
        return np.clip(index, 0, size - 1)
    if mode == "CLAMP_TO_BORDER":
        return np.clip(index, -1, size)
    if mode == "MIRRORED_REPEAT":
        folded = np.mod(index, 2 * size) - size
        return (size - 1) - np.where(folded >= 0, folded, -(1 + folded))
    raise ValueError(f"unknown wrap mode {mode}")


def _border(sampler: Sampler):
    """The border colour where a wrap mode can reach it, else None (nothing to test)."""
    return sampler.border_color if "CLAMP_TO_BORDER" in (sampler.wrap_s, sampler.wrap_t) else None


def nearest(texels: Texels, u, v, sampler: Sampler, error_u, error_v, model=SPEC):
    """GL_NEAREST: the texel containing (u, v). Returns colours (0..1), and ties where a
    texel edge lies within the coordinates' error bounds (in texels)."""
    return _in_chunks(len(u), texels.channels, lambda part: _nearest_planes(
        texels, u[part], v[part], sampler, error_u[part], error_v[part]))


def bilinear(texels: Texels, u, v, sampler: Sampler, error_u, error_v, model=SPEC):
    """GL_LINEAR: the four texels around (u, v) - 1/2, weighted by the fractional parts.
    Ties where the colour's slope times the coordinates' error bound reaches half a step
    (on nearly edge-on surfaces, where one pixel spans thousands of texels), and, under the
    fixed-point model, where a weight sits on a rounding step within the error bound."""
    fixed_point = _fixed_point(model, sampler)
    return _in_chunks(len(u), texels.channels, lambda part: _bilinear_planes(
        texels, u[part], v[part], sampler, error_u[part], error_v[part], fixed_point))


def _in_chunks(count: int, channels: int, planes_of):
    """Colours (count x channels, 0..1) and ties from `planes_of(chunk)`, which filters the
    samples of one slice into channel planes of 0..255 values and their ties. Chunks of
    CHUNK samples keep the filters' temporaries in the processor's cache."""
    colour = np.empty((count, channels))
    ties = np.empty(count, dtype=bool)
    for part in _chunks(count):
        planes, ties[part] = planes_of(part)
        np.divide(planes.T, 255.0, out=colour[part], dtype=np.float64)
    return colour, ties


def _nearest_planes(texels: Texels, u, v, sampler, error_u, error_v, fixed_point=False):
    """nearest() of some samples as channel planes of 0..255 values, and their ties
    (`fixed_point` changes nothing: there are no weights to round)."""
    i = wrap(np.floor(u).astype(np.intp), texels.width, sampler.wrap_s)
    j = wrap(np.floor(v).astype(np.intp), texels.height, sampler.wrap_t)
    ties = (_distance_to_integer(u) <= error_u) | (_distance_to_integer(v) <= error_v)
    planes = texels.gather(i, j, _border(sampler))
    trace.record("nearest", u=u, v=v, i=i, j=j, texels=planes, ties=ties)
    return planes, ties


def _chunks(count: int):
    """Slices of CHUNK samples covering `count`."""
    return (slice(start, start + CHUNK) for start in range(0, count, CHUNK))


def _bilinear_planes(texels: Texels, u, v, sampler, error_u, error_v, fixed_point):
    """bilinear() of some samples as channel planes of 0..255 values, and their ties."""
    (t00, t10, t01, t11), alpha, beta = _bilinear_corners(texels, u, v, sampler)
    weight_u, weight_v = alpha.astype(FILTER_FLOAT), beta.astype(FILTER_FLOAT)
    # Written as lerps, which share their differences with the slopes of the ties.
    across_bottom, across_top = t10 - t00, t11 - t01
    bottom = weight_u * across_bottom
    bottom += t00
    top = weight_u * across_top
    top += t01
    up = top - bottom
    ties = _slope_ties(across_bottom, across_top, up, weight_v, error_u, error_v)
    if fixed_point:  # its 8-bit weights from the exact fractions
        result, ties = _bilinear_fixed_point((t00, t10, t01, t11), alpha, beta, error_u,
                                             error_v, ties)
    else:
        up *= weight_v
        up += bottom
        result = up
    trace.record("bilinear result", texels=result, ties=ties, fixed_point=fixed_point)
    return result, ties


def _bilinear_corners(texels: Texels, u, v, sampler):
    """The four texels around (u, v) - 1/2 as channel planes, (i0, j0), (i1, j0), (i0, j1),
    (i1, j1), and the weights alpha = frac(u - 1/2), beta = frac(v - 1/2) (8.14.2)."""
    x, y = u - 0.5, v - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    alpha, beta = x - x0, y - y0
    i0, j0 = x0.astype(np.intp), y0.astype(np.intp)
    i0, i1 = wrap(i0, texels.width, sampler.wrap_s), wrap(i0 + 1, texels.width, sampler.wrap_s)
    j0, j1 = wrap(j0, texels.height, sampler.wrap_t), wrap(j0 + 1, texels.height, sampler.wrap_t)
    border = _border(sampler)
    corners = [texels.gather(i, j, border) for i, j in ((i0, j0), (i1, j0), (i0, j1), (i1, j1))]
    trace.record("bilinear", u=u, v=v, x0=x0, y0=y0, i=(i0, i1), j=(j0, j1), alpha=alpha,
                 beta=beta, texels=np.array(corners) if trace.active() else None)
    return corners, alpha, beta


def _slope_ties(across_bottom, across_top, up, beta, error_u, error_v):
    """Samples whose colour could move by SENSITIVITY_TIE_LSB within the coordinates' error:
    the slopes along u and v (in steps per texel) times the error bounds. A slope is at most
    255 steps per texel, so where (error_u + error_v) 255 stays below the threshold no sample
    can be a tie, and the slopes are not needed."""
    candidates = (error_u + error_v) * 255.0 >= SENSITIVITY_TIE_LSB
    if not candidates.any():
        return candidates
    slope_u = across_bottom + beta * (across_top - across_bottom)
    drift = np.abs(slope_u) * error_u + np.abs(up) * error_v
    return candidates & (np.max(drift, axis=0) >= SENSITIVITY_TIE_LSB)


def _bilinear_fixed_point(corners, alpha, beta, error_u, error_v, ties):
    """llvmpipe's bilinear under REPEAT and CLAMP_TO_EDGE (planes of 0..255 values): the
    weights rounded to 8 bits. A weight within the coordinates' error of a rounding step may
    be the neighbouring one on the GPU: a tie where that neighbour gives another result."""
    scaled_u, scaled_v = alpha * 256, beta * 256
    weight_u, weight_v = np.round(scaled_u), np.round(scaled_v)
    trace.record("8-bit weights", alpha256=weight_u, beta256=weight_v)
    result = _bilinear8(*corners, weight_u, weight_v)
    for scaled, error, other in ((scaled_u, error_u, lambda w: (w, weight_v)),
                                 (scaled_v, error_v, lambda w: (weight_u, w))):
        near = _on_half_step(scaled, error * 256)
        if near.any():
            neighbour = np.where(scaled > np.floor(scaled) + 0.5, np.floor(scaled),
                                 np.floor(scaled) + 1)
            alternative = _bilinear8(*corners, *other(neighbour))
            ties |= near & np.any(alternative != result, axis=0)
    return result, ties


def _bilinear8(t00, t10, t01, t11, weight_u, weight_v):
    """llvmpipe's 8-bit bilinear on 0..255 texels: two lerps along u, one along v."""
    return _lerp8(_lerp8(t00, t10, weight_u), _lerp8(t01, t11, weight_u), weight_v)


def _lerp8(a, b, weight256):
    """llvmpipe's 8-bit lerp: a + (b - a) * w / 256, rounded half up, on 0..255 values."""
    return np.floor(a + (b - a) * weight256 / 256.0 + 0.5)


def _fixed_point(model: PrecisionModel, sampler: Sampler) -> bool:
    """Whether the model's fixed-point filtering applies: llvmpipe uses it only under REPEAT
    and CLAMP_TO_EDGE."""
    return model.fixed_point and sampler.wrap_s in FIXED_POINT_WRAPS and \
        sampler.wrap_t in FIXED_POINT_WRAPS


def _on_half_step(scaled: np.ndarray, error: np.ndarray) -> np.ndarray:
    return np.abs(scaled - np.floor(scaled) - 0.5) <= error


def _distance_to_integer(x: np.ndarray) -> np.ndarray:
    return np.abs(x - np.round(x))


_FILTERS = {"NEAREST": _nearest_planes, "LINEAR": _bilinear_planes}


# -- one texture() call --------------------------------------------------------------------

@dataclass(frozen=True)
class _Unit:
    """A texture's levels read through a sampler with a precision model's arithmetic: what
    every step after lambda reads (a texture unit, in GL's words)."""

    levels: Levels
    sampler: Sampler
    model: PrecisionModel

    @property
    def channels(self) -> int:
        return self.levels.channels

    @property
    def fixed_point(self) -> bool:
        return _fixed_point(self.model, self.sampler)


def sample_image(levels: Levels, sampler: Sampler, footprint: Footprint,
                 model: PrecisionModel = SPEC, max_anisotropy: float = 16.0):
    """texture(sampler, st) with implicit derivatives: lambda from the footprint (8.14.1),
    then the magnification filter where lambda <= 0 (8.15; the core profile's c = 0), the
    minification filter elsewhere, with level selection and blending for the *_MIPMAP_*
    filters (8.14.3) and
    anisotropic probes where the sampler asks for them (and the device allows
    `max_anisotropy`). An incomplete texture samples as (0, 0, 0, 1) (8.17)."""
    if not levels.base_defined or (sampler.uses_mipmaps and not levels.mipmap_complete):
        return _incomplete(len(footprint))
    unit = _Unit(levels, sampler, model)
    base = levels.size(0)
    lod = Lod(level_of_detail(footprint, base, sampler, model),
              lod_doubt(footprint, base, model))
    magnified = lod.value <= 0.0
    trace.record("texture", st=footprint.st, ddx=footprint.ddx, ddy=footprint.ddy, size=base,
                 sampler=sampler, lod=lod.value, doubt=lod.doubt, magnified=magnified,
                 levels=levels.last + 1, max_anisotropy=max_anisotropy)
    colour = np.empty((len(footprint), levels.channels))
    ties = np.zeros(len(footprint), dtype=bool)
    if magnified.any():
        where = _selection(magnified)
        colour[where], ties[where] = _filter_level(unit, 0, sampler.mag_filter,
                                                   footprint.coordinates()[where])
    minified = ~magnified
    if minified.any():
        where = _selection(minified)
        colour[where], ties[where] = _minify(unit, footprint[where], lod[where],
                                             max_anisotropy)
    if sampler.mag_filter != _level_filter(sampler.min_filter):
        ties |= np.abs(lod.value) <= lod.doubt  # magnified or minified: either filter
    trace.record("sampled", colour=colour, ties=ties)
    return colour, ties


def _selection(mask: np.ndarray):
    """A mask as an index: all of the samples (a slice, no copies) when it holds them all."""
    return slice(None) if mask.all() else mask


def _level_filter(min_filter: str) -> str:
    """The filter within a level: NEAREST_MIPMAP_LINEAR samples each level NEAREST."""
    return min_filter.split("_")[0]


def _minify(unit: _Unit, footprint: Footprint, lod: Lod, max_anisotropy: float):
    sampler = unit.sampler
    if not sampler.uses_mipmaps:
        return _filter_level(unit, 0, sampler.min_filter, footprint.coordinates())
    anisotropy = min(sampler.max_anisotropy, max_anisotropy)
    if anisotropy > 1.0:
        return _anisotropic(unit, footprint, lod, anisotropy)
    return _mipmapped(unit, footprint.coordinates(), lod)


def _incomplete(count: int):
    """What an incomplete texture samples as: (0, 0, 0, 1), and no ties."""
    return np.tile([0.0, 0.0, 0.0, 1.0], (count, 1)), np.zeros(count, dtype=bool)


def _mipmapped(unit: _Unit, coordinates: Footprint, lod: Lod):
    """Level selection: *_MIPMAP_NEAREST takes level ceil(lambda + 1/2) - 1, *_MIPMAP_LINEAR
    blends levels floor(lambda) and floor(lambda) + 1 by frac(lambda) (8.14.3)."""
    within = _level_filter(unit.sampler.min_filter)
    q, lam = unit.levels.last, lod.value
    colour = np.empty((len(coordinates), unit.channels))
    ties = np.zeros(len(coordinates), dtype=bool)
    if unit.sampler.min_filter.endswith("MIPMAP_NEAREST"):
        chosen = np.clip(np.ceil(lam + 0.5) - 1, 0, q).astype(int)
        trace.record("mipmap nearest", lod=lam, level=chosen, last=q)
        below = lam < q + 0.5
        ties |= below & (np.abs(lam - np.floor(lam) - 0.5) <= lod.doubt)
        for level, where in _groups(chosen):
            colour[where], ties_here = _filter_level(unit, level, within, coordinates[where])
            ties[where] |= ties_here
        return colour, ties
    lower = np.clip(np.floor(lam), 0, q).astype(int)
    fraction = np.where(lam >= q, 0.0, lam - np.floor(lam))
    trace.record("mipmap linear", lod=lam, level=lower, fraction=fraction, last=q)
    for level, where in _groups(lower):
        colour[where], ties[where] = _two_levels(unit, level, within, coordinates[where],
                                                 fraction[where], lod.doubt[where])
    return colour, ties


def _two_levels(unit: _Unit, first: int, name: str, coordinates: Footprint, fraction, doubt):
    """Levels `first` and the next (the last level: itself) through the filter `name`,
    blended by `fraction`, a chunk at a time (no whole-draw colours of either level), with
    the ties of both and, under the fixed-point model, of the 8-bit mip weight."""
    second = min(first + 1, unit.levels.last)
    fixed_point = unit.fixed_point

    def blended(part):
        planes_a, ties_a = _level_planes(unit, first, name, coordinates[part])
        planes_b, ties_b = _level_planes(unit, second, name, coordinates[part])
        ties = ties_a | ties_b
        if not fixed_point:
            blend = planes_a + (planes_b - planes_a) * fraction[part]
            trace.record("trilinear", first=planes_a, second=planes_b, weight=fraction[part],
                         texels=blend, fixed_point=False)
            return blend, ties
        weight = np.floor(fraction[part] * 256)  # llvmpipe truncates the mip weight
        ties |= _weight_step_ties(planes_a, planes_b, fraction[part], doubt[part])
        blend = _lerp8(planes_a, planes_b, weight)
        trace.record("trilinear", first=planes_a, second=planes_b, weight=weight / 256,
                     texels=blend, fixed_point=True)
        return blend, ties

    return _in_chunks(len(coordinates), unit.channels, blended)


def _groups(levels: np.ndarray):
    """(level, where) for each level chosen among the samples, `where` indexing its samples:
    a slice where the levels come in ascending runs (as the anisotropic probes do), else
    indices from one stable sort of the levels as bytes (a radix sort), rather than a
    comparison of every sample with every level."""
    if not len(levels):
        return
    changes = np.flatnonzero(levels[1:] != levels[:-1]) + 1
    if not np.all(levels[changes] > levels[changes - 1]):
        order = np.argsort(levels.astype(np.uint8), kind="stable")
        yield from ((level, order[where]) for level, where in _groups(levels[order]))
        return
    for start, stop in zip(np.r_[0, changes], np.r_[changes, len(levels)], strict=True):
        yield int(levels[start]), slice(start, stop)


def _weight_step_ties(first, second, fraction, doubt):
    """Where lambda's doubt reaches over a step of the truncated 8-bit mip weight and the
    neighbouring weight gives another result (`first`, `second`: channel planes, 0..255)."""
    steps = fraction * 256
    nearest_step = np.round(steps)
    near = np.abs(steps - nearest_step) <= doubt * 256
    if not near.any():
        return near
    weight = np.floor(steps)
    neighbour = np.where(nearest_step > steps, nearest_step, nearest_step - 1)
    chosen = _lerp8(first, second, weight)
    other = _lerp8(first, second, neighbour)
    return near & np.any(chosen != other, axis=0)


def sample_base_level(levels: Levels, sampler: Sampler, st: np.ndarray, error: np.ndarray,
                      model: PrecisionModel = SPEC):
    """texture() of a texture without mipmaps whose minification and magnification filters
    agree: then lambda cannot matter, and level 0 through that filter is the answer, without
    computing lambda at all (bump mapping samples its heights so, many times a fragment)."""
    if levels.last != 0 or _level_filter(sampler.min_filter) != sampler.mag_filter:
        raise ValueError("lambda matters for this texture and sampler: use sample_image")
    return _filter_level(_Unit(levels, sampler, model), 0, sampler.mag_filter,
                         Footprint.at(st, error))


def _filter_level(unit: _Unit, level: int, name: str, coordinates: Footprint):
    """One level through the filter `name` (NEAREST or LINEAR) at the coordinates (s, t)."""
    return _in_chunks(len(coordinates), unit.channels, lambda part: _level_planes(
        unit, level, name, coordinates[part]))


def _level_planes(unit: _Unit, level: int, name: str, coordinates: Footprint):
    """Channel planes (0..255) and ties of one level's filter at (s, t), in its texels."""
    texels = unit.levels.texels[level]
    width, height = texels.width, texels.height
    st, error = coordinates.st, coordinates.error
    trace.record("level", level=level, filter=name, size=(width, height), st=st)
    return _FILTERS[name](texels, st[:, 0] * width, st[:, 1] * height, unit.sampler,
                          error[:, 0] * width, error[:, 1] * height, unit.fixed_point)


def _anisotropic(unit: _Unit, footprint: Footprint, lod: Lod, anisotropy: float):
    """EXT_texture_filter_anisotropic's example: N = min(ceil(Pmax / Pmin), maxAniso)
    probes spread along the longer axis of the footprint, each a trilinear sample at
    lambda' = log2(Pmax / N), averaged. Hardware is free to do otherwise (llvmpipe weighs
    an elliptical footprint), so anisotropic results are compared statistically, and the
    probes' ties are not reported: they would be ties of another algorithm (so the probes
    are sampled as if their coordinates were exact, which spares finding them)."""
    probes, probe_lod, axis = _probe_footprint(unit, footprint, anisotropy)
    trace.record("anisotropic", probes=probes, lod=probe_lod, axis=axis, anisotropy=anisotropy)
    # Fragments in order of lambda, so that their probes come in runs of one level, and
    # about PROBE_CHUNK probes at a time, so that the probes' arrays stay small.
    order = np.argsort(probe_lod, kind="stable")
    probes, probe_lod, axis, st, doubt = (part[order] for part in (
        probes, probe_lod, axis, footprint.st, lod.doubt))
    colour = np.empty((len(st), unit.channels))
    for part in _probe_chunks(probes):
        colour[order[part]] = _probe_average(unit, st[part], probes[part],
                                             Lod(probe_lod[part], doubt[part]), axis[part])
    return colour, np.zeros(len(st), dtype=bool)


def _probe_chunks(probes: np.ndarray):
    """Slices of consecutive fragments with about PROBE_CHUNK probes in each."""
    total = np.cumsum(probes)
    ends = np.searchsorted(total, np.arange(PROBE_CHUNK, total[-1], PROBE_CHUNK)) + 1
    bounds = np.concatenate([[0], ends, [len(probes)]])
    return [slice(start, stop) for start, stop in zip(bounds[:-1], bounds[1:], strict=True)
            if start < stop]


def _probe_average(unit: _Unit, st, probes, lod: Lod, axis):
    """The mean of each fragment's probes: probe k of N (k = 1..N) sits at offset
    k / (N + 1) - 1/2 along the axis, all probes of all these fragments in one call, at the
    fragments' lambda' (`lod`)."""
    owner = np.repeat(np.arange(len(st)), probes)
    first_probe = np.cumsum(probes) - probes
    count = probes[owner]
    k = np.arange(len(owner)) - first_probe[owner] + 1
    offset = (k / (count + 1) - 0.5)[:, None] * axis[owner]
    positions = st[owner] + offset
    sample, _ = _mipmapped(unit, Footprint.at(positions), lod[owner])
    average = np.add.reduceat(sample / count[:, None], first_probe, axis=0)
    trace.record("probes", st=positions, weight=1.0 / count, colour=sample, average=average)
    return average


def _probe_footprint(unit: _Unit, footprint: Footprint, anisotropy: float):
    """Per fragment: the number of probes N, their lambda' and the axis they spread along
    (the longer of the derivatives in texels, in (s, t))."""
    sampler, base = unit.sampler, unit.levels.size(0)
    ddx, ddy = footprint.ddx, footprint.ddy
    length_x = np.sqrt(_texel_length_squared(ddx, base))
    length_y = np.sqrt(_texel_length_squared(ddy, base))
    longer, shorter = np.maximum(length_x, length_y), np.minimum(length_x, length_y)
    probes = np.minimum(np.ceil(longer / np.maximum(shorter, 1e-12)), anisotropy)
    probes = np.maximum(probes, 1).astype(int)
    with np.errstate(divide="ignore"):
        lod = np.log2(longer / probes) + sampler.lod_bias
    lod = np.clip(lod, max(sampler.min_lod, 0.0), sampler.max_lod)
    axis = np.where((length_x >= length_y)[:, None], ddx, ddy)
    return probes, lod, axis


# -- procedural textures -------------------------------------------------------------------

def wrap_coordinate(s: np.ndarray, mode: str) -> np.ndarray:
    """A wrap mode applied to a continuous coordinate, for textures without texels."""
    if mode == "REPEAT":
        return s - np.floor(s)
    if mode == "MIRRORED_REPEAT":
        return 1.0 - np.abs(np.mod(s, 2.0) - 1.0)
    return np.clip(s, 0.0, 1.0)


def rings(p: np.ndarray) -> np.ndarray:
    """Concentric wood-like rings around the centre, shaded by a diagonal swell."""
    ring = 0.5 + 0.5 * np.cos(2 * np.pi * RINGS_COUNT * np.hypot(p[:, 0] - 0.5, p[:, 1] - 0.5))
    swell = 0.5 + 0.5 * np.sin(2 * np.pi * (p[:, 0] + p[:, 1]))
    dark, light = np.array(RINGS_DARK), np.array(RINGS_LIGHT)
    rgb = (dark + (light - dark) * ring[:, None]) * (0.8 + 0.2 * swell)[:, None]
    return np.concatenate([rgb, np.ones((len(p), 1))], axis=1)


_PATTERNS = {"rings": rings}


def procedural_at(texture: ProceduralTexture, sampler: Sampler, coords: np.ndarray,
                  border: bool = True) -> np.ndarray:
    """The pattern at the wrapped coordinates; under CLAMP_TO_BORDER (`border`) the border
    colour outside the unit square."""
    wrapped = np.stack([wrap_coordinate(coords[:, 0], sampler.wrap_s),
                        wrap_coordinate(coords[:, 1], sampler.wrap_t)], axis=1)
    colour = _PATTERNS[texture.pattern](wrapped)
    if border:
        for axis, mode in enumerate((sampler.wrap_s, sampler.wrap_t)):
            if mode == "CLAMP_TO_BORDER":
                outside = (coords[:, axis] < 0.0) | (coords[:, axis] > 1.0)
                colour[outside] = sampler.border_color
    return colour


def sample_procedural(texture: ProceduralTexture, sampler: Sampler, st: np.ndarray,
                      error: np.ndarray):
    """The pattern at the wrapped (s, t); under CLAMP_TO_BORDER a sample whose error bound
    reaches over the unit square's edge is a tie (border colour or pattern)."""
    def pattern_at(coords):
        return procedural_at(texture, sampler, coords, border=False)

    colour = pattern_at(st)
    # Ties where moving (s, t) by its error bound moves the colour by half a step or more.
    drift = np.maximum(np.abs(pattern_at(st + error) - colour),
                       np.abs(pattern_at(st - error) - colour))
    ties = np.max(drift, axis=1) * 255.0 >= SENSITIVITY_TIE_LSB
    outside = np.zeros(len(st), dtype=bool)
    for axis, mode in enumerate((sampler.wrap_s, sampler.wrap_t)):
        if mode == "CLAMP_TO_BORDER":
            outside |= (st[:, axis] < 0.0) | (st[:, axis] > 1.0)
            edge = np.minimum(np.abs(st[:, axis]), np.abs(st[:, axis] - 1.0))
            ties |= edge <= error[:, axis]
    colour[outside] = sampler.border_color
    if trace.active():
        trace.record("procedural", st=st, pattern=texture.pattern, sampler=sampler,
                     wrapped=np.stack([wrap_coordinate(st[:, 0], sampler.wrap_s),
                                       wrap_coordinate(st[:, 1], sampler.wrap_t)], axis=1),
                     border=outside, colour=colour, ties=ties)
    return colour, ties


def image_levels(texture: ImageTexture, read_back: dict | None = None) -> Levels:
    """The levels the reference samples: read back from the GPU where the hardware built
    them (`read_back`: key -> images), the texture's own chain, or level 0 alone."""
    if texture.mipmaps == "hardware":
        if read_back and texture.key in read_back:
            return Levels(read_back[texture.key])
        from app.imaging.mipmap import box_chain  # no GPU to ask: the box filter it follows

        return Levels([texture.pixels, *box_chain(texture.pixels)])
    return Levels([texture.pixels, *texture.levels])


class TextureStore:
    """The textures as the reference's samplers read them: each ImageTexture's mipmap levels
    (`image_levels`), built the first time a draw samples it and kept while the store lives,
    so a probe that renders one pixel many times, or the window's reference view from one
    update to the next, builds them once. A texture's key names its pixels, and the levels a
    GPU generates from them do not change, so a store may serve several renders and devices.
    `read_back`: the levels the GPU generated (texture key -> images, level 0 first) for the
    textures whose mipmaps the hardware builds; `receive` takes more."""

    def __init__(self, read_back: dict | None = None):
        self._read_back = dict(read_back or {})
        self._levels: dict = {}
        self.built = 0  # textures whose levels were built so far (a cold render builds some)

    def receive(self, read_back: dict) -> None:
        """Levels a GPU generated, for the textures this store has none of yet."""
        for key, images in read_back.items():
            self._read_back.setdefault(key, images)

    @property
    def read_back(self) -> dict:
        """Every texture's levels a GPU generated that this store was given (key -> images):
        what another store needs to build the same levels."""
        return dict(self._read_back)

    def __contains__(self, texture: ImageTexture) -> bool:
        """Whether the texture's levels are built (a caller need not read them back)."""
        return (texture.key, None) in self._levels

    def levels(self, texture: ImageTexture, channels: int | None = None) -> Levels:
        """The texture's levels, level 0 first; with `channels`, only its first ones read
        (a shader that reads only red need not filter four)."""
        key = (texture.key, channels)
        if key not in self._levels:
            self._levels[key] = (image_levels(texture, self._read_back) if channels is None
                                 else self.levels(texture).first_channels(channels))
            self.built += channels is None
        return self._levels[key]

    def unit_levels(self, unit: TextureUnit) -> Levels:
        """The levels a texture unit samples: its texture's, from its base level to its max
        level (GL 4.6 8.14.3)."""
        return self.levels(unit.texture).between(unit.base_level, unit.max_level)
