"""Texture sampling from the OpenGL 4.6 specification, section 8.14, in numpy.

Texel space: u = s * width, v = t * height at the level sampled; texel (i, j) covers
[i, i+1) x [j, j+1) and row j = 0 is the bottom row of the picture (the image's last row).
The reference flips the image rows once, in `Levels`.

Every function takes arrays of N sample positions and returns N results, so one call samples
a whole draw. Sampling also reports *ties*: samples so close to a decision boundary (a texel
edge under NEAREST, a level boundary under *_MIPMAP_NEAREST, a weight step of fixed-point
hardware) that float32 hardware and this reference may rightly disagree. How close is close
comes with each sample: `error`, the bound on how far the GPU's coordinates may lie from
these (app.cpu.raster's interpolation error model).

Two precision models:
- SPEC: the specification's arithmetic in float64: lambda = log2(rho), float weights.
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

from app.scene import ImageTexture, ProceduralTexture, Sampler

# llvmpipe and the spec: GL_MAX_TEXTURE_LOD_BIAS is at least 2; Mesa reports 16.
MAX_TEXTURE_LOD_BIAS = 16.0
# A filtered sample is a tie when the coordinates' error bound, times how fast the colour
# changes there, could move it by more than this (in 8-bit steps).
SENSITIVITY_TIE_LSB = 0.5
FIXED_POINT_WRAPS = ("REPEAT", "CLAMP_TO_EDGE")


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
    doc="the specification in float64; the spec lets lambda be approximated, and llvmpipe's "
        "differs from log2 by up to 0.043, so level choices that close to a boundary are ties")
LLVMPIPE = PrecisionModel(
    "llvmpipe", fast_log2=True, fixed_point=True, log2_allowance=1e-6,
    doc="llvmpipe's measured arithmetic: fast log2 of rho squared, 8-bit weights, rounded "
        "8-bit lerps, 8-bit mip weights")
MODELS = {model.name: model for model in (SPEC, LLVMPIPE)}


class Levels:
    """A texture's mipmap levels as the sampler reads them: uint8 texels indexed [j, i]
    with j = 0 at the bottom (the one row flip of the reference), level 0 first."""

    def __init__(self, images: list[np.ndarray]):
        self.bytes = [np.ascontiguousarray(image[::-1]) for image in images]
        self.floats = [level.astype(np.float64) / 255.0 for level in self.bytes]

    def first_channels(self, count: int) -> Levels:
        """The same levels with only their first `count` channels (a shader that reads
        only red need not filter four): sampled the same, channel by channel."""
        levels = Levels([])
        levels.bytes = [np.ascontiguousarray(level[..., :count]) for level in self.bytes]
        levels.floats = [np.ascontiguousarray(level[..., :count]) for level in self.floats]
        return levels

    @property
    def channels(self) -> int:
        return self.bytes[0].shape[2]

    @property
    def last(self) -> int:
        return len(self.bytes) - 1

    def size(self, level: int) -> tuple[int, int]:
        height, width = self.bytes[level].shape[:2]
        return width, height


def texel_rows(pixels: np.ndarray) -> np.ndarray:
    """RGBA8 image (row 0 on top) to float texels indexed [j, i] with j = 0 at the bottom."""
    return Levels([pixels]).floats[0]


# -- level of detail -----------------------------------------------------------------------

def fast_log2(x: np.ndarray) -> np.ndarray:
    """log2 read off the float's bits: exponent + (mantissa - 1), exact at powers of two."""
    mantissa, exponent = np.frexp(x)
    return (exponent - 1) + (2.0 * mantissa - 1.0)


def level_of_detail(ddx: np.ndarray, ddy: np.ndarray, size: tuple[int, int],
                    sampler: Sampler, model: PrecisionModel = SPEC,
                    shader_bias: float = 0.0) -> np.ndarray:
    """lambda of equation 8.6: rho = max(|d(u,v)/dx|, |d(u,v)/dy|) in texels of the base
    level, then the sum of sampler and shader bias (clamped to +-MAX_TEXTURE_LOD_BIAS),
    then [MIN_LOD, MAX_LOD]."""
    return np.clip(unclamped_lod(ddx, ddy, size, sampler, model, shader_bias),
                   sampler.min_lod, sampler.max_lod)


def lod_doubt(ddx, ddy, error, size, model=SPEC) -> np.ndarray:
    """How far the GPU's lambda may lie from the reference's: the derivatives are differences
    of two interpolated coordinates, each within `error`, so rho may be off by twice that,
    and lambda by that over rho ln 2; plus the model's own allowance."""
    scale = np.asarray(size, dtype=np.float64)
    rho = np.maximum(np.linalg.norm(ddx * scale, axis=-1), np.linalg.norm(ddy * scale, axis=-1))
    with np.errstate(divide="ignore", invalid="ignore"):
        doubt = 2.0 * np.linalg.norm(error * scale, axis=-1) / (rho * np.log(2.0))
    return np.where(rho > 0, doubt, np.inf) + model.log2_allowance


def unclamped_lod(ddx, ddy, size, sampler, model=SPEC, shader_bias=0.0) -> np.ndarray:
    """lambda' (before the MIN_LOD/MAX_LOD clamp): what textureQueryLod reports as y."""
    scale = np.asarray(size, dtype=np.float64)
    rho2 = np.maximum(np.sum((ddx * scale) ** 2, axis=-1), np.sum((ddy * scale) ** 2, axis=-1))
    bias = np.clip(sampler.lod_bias + shader_bias, -MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS)
    with np.errstate(divide="ignore"):
        base = 0.5 * (fast_log2(rho2) if model.fast_log2 else np.log2(rho2))
    base = np.where(rho2 > 0, base, -np.inf)
    return base + bias


# -- texel selection -----------------------------------------------------------------------

def wrap(index: np.ndarray, size: int, mode: str) -> np.ndarray:
    """Integer texel coordinates after the wrap mode (table 8.20). CLAMP_TO_BORDER keeps -1
    and `size` to stand for the border."""
    if mode == "REPEAT":
        return np.mod(index, size)
    if mode == "CLAMP_TO_EDGE":
        return np.clip(index, 0, size - 1)
    if mode == "CLAMP_TO_BORDER":
        return np.clip(index, -1, size)
    if mode == "MIRRORED_REPEAT":
        folded = np.mod(index, 2 * size) - size
        return (size - 1) - np.where(folded >= 0, folded, -(1 + folded))
    raise ValueError(f"unknown wrap mode {mode}")


def fetch(texels: np.ndarray, i: np.ndarray, j: np.ndarray, border) -> np.ndarray:
    """Texels at wrapped integer coordinates; outside the image (only CLAMP_TO_BORDER gets
    there) the border colour."""
    height, width = texels.shape[:2]
    outside = (i < 0) | (i >= width) | (j < 0) | (j >= height)
    flat = texels.reshape(height * width, -1)  # one gather of whole texels: far faster
    result = np.take(flat, np.clip(j, 0, height - 1) * width + np.clip(i, 0, width - 1), axis=0)
    if not outside.any():
        return result
    border = np.asarray(border, dtype=np.float64)[:texels.shape[2]]
    return np.where(outside[:, None], border, result)


def nearest(texels, u, v, sampler: Sampler, error_u, error_v, model=SPEC):
    """GL_NEAREST: the texel containing (u, v). Returns colours (0..1), and ties where a
    texel edge lies within the coordinates' error bounds (in texels)."""
    height, width = texels.shape[:2]
    i = wrap(np.floor(u).astype(np.int64), width, sampler.wrap_s)
    j = wrap(np.floor(v).astype(np.int64), height, sampler.wrap_t)
    ties = (_distance_to_integer(u) <= error_u) | (_distance_to_integer(v) <= error_v)
    return fetch(texels, i, j, sampler.border_color), ties


def bilinear(texels, u, v, sampler: Sampler, error_u, error_v, model=SPEC):
    """GL_LINEAR: the four texels around (u, v) - 1/2, weighted by the fractional parts.
    Ties where the colour's slope times the coordinates' error bound reaches half a step
    (on nearly edge-on surfaces, where one pixel spans thousands of texels), and, under the
    fixed-point model, where a weight sits on a rounding step within the error bound."""
    height, width = texels.shape[:2]
    u0, v0 = np.floor(u - 0.5), np.floor(v - 0.5)
    alpha, beta = (u - 0.5 - u0)[:, None], (v - 0.5 - v0)[:, None]
    i0 = wrap(u0.astype(np.int64), width, sampler.wrap_s)
    i1 = wrap(u0.astype(np.int64) + 1, width, sampler.wrap_s)
    j0 = wrap(v0.astype(np.int64), height, sampler.wrap_t)
    j1 = wrap(v0.astype(np.int64) + 1, height, sampler.wrap_t)
    border = sampler.border_color
    t00, t10 = fetch(texels, i0, j0, border), fetch(texels, i1, j0, border)
    t01, t11 = fetch(texels, i0, j1, border), fetch(texels, i1, j1, border)
    # Written as lerps, which share their differences with the slopes below.
    across_bottom, across_top = t10 - t00, t11 - t01
    bottom = t00 + alpha * across_bottom
    top = t01 + alpha * across_top
    up = top - bottom
    slope_u = across_bottom + beta * (across_top - across_bottom)
    drift = np.abs(slope_u) * error_u[:, None] + np.abs(up) * error_v[:, None]
    ties = np.max(drift, axis=1) * 255.0 >= SENSITIVITY_TIE_LSB
    if model.fixed_point and _fixed_point_wraps(sampler):
        texels8 = [t * 255 for t in (t00, t10, t01, t11)]
        scaled_u, scaled_v = alpha * 256, beta * 256
        weight_u, weight_v = np.round(scaled_u), np.round(scaled_v)
        result = _bilinear8(*texels8, weight_u, weight_v)
        # A weight within the coordinates' error of a rounding step may be the neighbouring
        # one on the GPU: a tie where that neighbour gives another result.
        for scaled, error, other in ((scaled_u, error_u, lambda w: (w, weight_v)),
                                     (scaled_v, error_v, lambda w: (weight_u, w))):
            near = _on_half_step(scaled[:, 0], error * 256)
            if near.any():
                neighbour = np.where(scaled > np.floor(scaled) + 0.5, np.floor(scaled),
                                     np.floor(scaled) + 1)
                alternative = _bilinear8(*texels8, *other(neighbour))
                ties |= near & np.any(alternative != result, axis=1)
        return result / 255.0, ties
    return bottom + beta * up, ties


def _bilinear8(t00, t10, t01, t11, weight_u, weight_v):
    """llvmpipe's 8-bit bilinear on 0..255 texels: two lerps along u, one along v."""
    return _lerp8(_lerp8(t00, t10, weight_u), _lerp8(t01, t11, weight_u), weight_v)


def _lerp8(a, b, weight256):
    """llvmpipe's 8-bit lerp: a + (b - a) * w / 256, rounded half up, on 0..255 values."""
    return np.floor(a + (b - a) * weight256 / 256.0 + 0.5)


def _fixed_point_wraps(sampler: Sampler) -> bool:
    return sampler.wrap_s in FIXED_POINT_WRAPS and sampler.wrap_t in FIXED_POINT_WRAPS


def _on_half_step(scaled: np.ndarray, error: np.ndarray) -> np.ndarray:
    return np.abs(scaled - np.floor(scaled) - 0.5) <= error


def _distance_to_integer(x: np.ndarray) -> np.ndarray:
    return np.abs(x - np.round(x))


_FILTERS = {"NEAREST": nearest, "LINEAR": bilinear}


# -- one texture() call --------------------------------------------------------------------

def sample_image(levels: Levels, sampler: Sampler, st: np.ndarray, ddx: np.ndarray,
                 ddy: np.ndarray, error: np.ndarray, model: PrecisionModel = SPEC,
                 max_anisotropy: float = 16.0):
    """texture(sampler, st) with implicit derivatives: the magnification filter where
    lambda <= 0 (the core profile's c = 0), the minification filter elsewhere, with level
    selection and blending for the *_MIPMAP_* filters and anisotropic probes where the
    sampler asks for them (and the device allows `max_anisotropy`)."""
    base = levels.size(0)
    lod = level_of_detail(ddx, ddy, base, sampler, model)
    doubt = lod_doubt(ddx, ddy, error, base, model)
    magnified = lod <= 0.0
    colour = np.empty((len(st), levels.channels))
    ties = np.zeros(len(st), dtype=bool)
    if magnified.any():
        colour[magnified], ties[magnified] = _filter_level(
            levels, 0, sampler.mag_filter, sampler, st[magnified], error[magnified], model)
    minified = ~magnified
    if minified.any():
        colour[minified], ties[minified] = _minify(
            levels, sampler, st[minified], ddx[minified], ddy[minified], error[minified],
            lod[minified], doubt[minified], model, max_anisotropy)
    if sampler.mag_filter != _level_filter(sampler.min_filter):
        ties |= np.abs(lod) <= doubt  # magnified or minified: either filter
    return colour, ties


def _level_filter(min_filter: str) -> str:
    """The filter within a level: NEAREST_MIPMAP_LINEAR samples each level NEAREST."""
    return min_filter.split("_")[0]


def _minify(levels, sampler, st, ddx, ddy, error, lod, doubt, model, max_anisotropy):
    if not sampler.uses_mipmaps:
        return _filter_level(levels, 0, sampler.min_filter, sampler, st, error, model)
    if levels.last == 0:  # mipmap filter on a texture without levels: incomplete, (0,0,0,1)
        return np.tile([0.0, 0.0, 0.0, 1.0], (len(st), 1)), np.zeros(len(st), dtype=bool)
    anisotropy = min(sampler.max_anisotropy, max_anisotropy)
    if anisotropy > 1.0:
        return _anisotropic(levels, sampler, st, ddx, ddy, error, doubt, model, anisotropy)
    return _mipmapped(levels, sampler, st, error, lod, doubt, model)


def _mipmapped(levels, sampler, st, error, lod, doubt, model):
    """Level selection: *_MIPMAP_NEAREST takes level ceil(lambda + 1/2) - 1, *_MIPMAP_LINEAR
    blends levels floor(lambda) and floor(lambda) + 1 by frac(lambda) (8.14.3)."""
    within = _level_filter(sampler.min_filter)
    q = levels.last
    colour = np.empty((len(st), levels.channels))
    ties = np.zeros(len(st), dtype=bool)
    if sampler.min_filter.endswith("MIPMAP_NEAREST"):
        chosen = np.clip(np.ceil(lod + 0.5) - 1, 0, q).astype(int)
        below = lod < q + 0.5
        ties |= below & (np.abs(lod - np.floor(lod) - 0.5) <= doubt)
        for level in np.unique(chosen):
            where = chosen == level
            colour[where], ties_here = _filter_level(levels, level, within, sampler, st[where],
                                                     error[where], model)
            ties[where] |= ties_here
        return colour, ties
    lower = np.clip(np.floor(lod), 0, q).astype(int)
    fraction = np.where(lod >= q, 0.0, lod - np.floor(lod))
    for level in np.unique(lower):
        where = lower == level
        first, ties_a = _filter_level(levels, level, within, sampler, st[where], error[where],
                                      model)
        second, ties_b = _filter_level(levels, min(level + 1, q), within, sampler, st[where],
                                       error[where], model)
        colour[where] = _blend_levels(first, second, fraction[where], sampler, model)
        ties[where] |= ties_a | ties_b
        if model.fixed_point and _fixed_point_wraps(sampler):
            ties[where] |= _weight_step_ties(first, second, fraction[where], doubt[where])
    return colour, ties


def _blend_levels(first, second, fraction, sampler, model):
    if model.fixed_point and _fixed_point_wraps(sampler):
        weight = np.floor(fraction * 256)[:, None]  # llvmpipe truncates the mip weight
        return _lerp8(first * 255, second * 255, weight) / 255.0
    return first + (second - first) * fraction[:, None]


def _weight_step_ties(first, second, fraction, doubt):
    """Where lambda's doubt reaches over a step of the truncated 8-bit mip weight and the
    neighbouring weight gives another result."""
    steps = fraction * 256
    nearest_step = np.round(steps)
    near = np.abs(steps - nearest_step) <= doubt * 256
    if not near.any():
        return near
    weight = np.floor(steps)
    neighbour = np.where(nearest_step > steps, nearest_step, nearest_step - 1)
    chosen = _lerp8(first * 255, second * 255, weight[:, None])
    other = _lerp8(first * 255, second * 255, neighbour[:, None])
    return near & np.any(chosen != other, axis=1)


def sample_base_level(levels: Levels, sampler: Sampler, st: np.ndarray, error: np.ndarray,
                      model: PrecisionModel = SPEC):
    """texture() of a texture without mipmaps whose minification and magnification filters
    agree: then lambda cannot matter, and level 0 through that filter is the answer, without
    computing lambda at all (bump mapping samples its heights so, many times a fragment)."""
    if levels.last != 0 or _level_filter(sampler.min_filter) != sampler.mag_filter:
        raise ValueError("lambda matters for this texture and sampler: use sample_image")
    return _filter_level(levels, 0, sampler.mag_filter, sampler, st, error, model)


def _filter_level(levels: Levels, level: int, name: str, sampler, st, error, model):
    width, height = levels.size(level)
    return _FILTERS[name](levels.floats[level], st[:, 0] * width, st[:, 1] * height, sampler,
                          error[:, 0] * width, error[:, 1] * height, model)


def _anisotropic(levels, sampler, st, ddx, ddy, error, doubt, model, anisotropy):
    """EXT_texture_filter_anisotropic's example: N = min(ceil(Pmax / Pmin), maxAniso)
    probes spread along the longer axis of the footprint, each a trilinear sample at
    lambda' = log2(Pmax / N), averaged. Hardware is free to do otherwise (llvmpipe weighs
    an elliptical footprint), so anisotropic results are compared statistically, and the
    probes' ties are not reported: they would be ties of another algorithm."""
    base = np.asarray(levels.size(0), dtype=np.float64)
    length_x = np.linalg.norm(ddx * base, axis=1)
    length_y = np.linalg.norm(ddy * base, axis=1)
    longer, shorter = np.maximum(length_x, length_y), np.minimum(length_x, length_y)
    probes = np.minimum(np.ceil(longer / np.maximum(shorter, 1e-12)), anisotropy)
    probes = np.maximum(probes, 1).astype(int)
    with np.errstate(divide="ignore"):
        lod = np.log2(longer / probes) + sampler.lod_bias
    lod = np.clip(lod, max(sampler.min_lod, 0.0), sampler.max_lod)
    axis = np.where((length_x >= length_y)[:, None], ddx, ddy)
    colour = np.zeros((len(st), levels.channels))
    ties = np.zeros(len(st), dtype=bool)
    for count in np.unique(probes):
        where = probes == count
        for k in range(1, count + 1):
            offset = (k / (count + 1) - 0.5) * axis[where]
            sample, _ = _mipmapped(levels, sampler, st[where] + offset, error[where],
                                   lod[where], doubt[where], model)
            colour[where] += sample / count
    return colour, ties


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
    ring = 0.5 + 0.5 * np.cos(2 * np.pi * 7.0 * np.hypot(p[:, 0] - 0.5, p[:, 1] - 0.5))
    swell = 0.5 + 0.5 * np.sin(2 * np.pi * (p[:, 0] + p[:, 1]))
    dark, light = np.array([0.50, 0.24, 0.10]), np.array([0.96, 0.80, 0.46])
    rgb = (dark + (light - dark) * ring[:, None]) * (0.8 + 0.2 * swell)[:, None]
    return np.concatenate([rgb, np.ones((len(p), 1))], axis=1)


_PATTERNS = {"rings": rings}


def sample_procedural(texture: ProceduralTexture, sampler: Sampler, st: np.ndarray,
                      error: np.ndarray):
    """The pattern at the wrapped (s, t); under CLAMP_TO_BORDER a sample whose error bound
    reaches over the unit square's edge is a tie (border colour or pattern)."""
    def pattern_at(coords):
        wrapped = np.stack([wrap_coordinate(coords[:, 0], sampler.wrap_s),
                            wrap_coordinate(coords[:, 1], sampler.wrap_t)], axis=1)
        return _PATTERNS[texture.pattern](wrapped)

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
