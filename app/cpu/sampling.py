"""Texture sampling from the OpenGL 4.6 specification, section 8.14, in float64 numpy.

Texel space: u = s * width, v = t * height; texel (i, j) covers [i, i+1) x [j, j+1) and row
j = 0 is the bottom row of the picture (the image's last row). The reference flips the image
rows once, in `texel_rows`.

Every function takes arrays of N sample positions and returns N results, so one call samples
a whole draw. Sampling also reports *ties*: samples so close to a decision boundary (a texel
edge under NEAREST) that float32 hardware and this float64 reference may rightly disagree.
How close is close comes with each sample: `error`, the bound on how far the GPU's
coordinates may lie from these (app.cpu.raster's interpolation error model).
"""

from __future__ import annotations

import numpy as np

from app.scene import ImageTexture, ProceduralTexture, Sampler

# llvmpipe and the spec: GL_MAX_TEXTURE_LOD_BIAS is at least 2; Mesa reports 16.
MAX_TEXTURE_LOD_BIAS = 16.0


def texel_rows(pixels: np.ndarray) -> np.ndarray:
    """RGBA8 image (row 0 on top) to float texels indexed [j, i] with j = 0 at the bottom."""
    return pixels[::-1].astype(np.float64) / 255.0


def level_of_detail(ddx: np.ndarray, ddy: np.ndarray, size: tuple[int, int],
                    sampler: Sampler, shader_bias: float = 0.0) -> np.ndarray:
    """lambda of equation 8.6: rho = max(|d(u,v)/dx|, |d(u,v)/dy|) in texels, then the sum
    of sampler and shader bias (clamped to +-MAX_TEXTURE_LOD_BIAS), then [MIN_LOD, MAX_LOD]."""
    scale = np.asarray(size, dtype=np.float64)
    rho = np.maximum(np.linalg.norm(ddx * scale, axis=-1), np.linalg.norm(ddy * scale, axis=-1))
    bias = np.clip(sampler.lod_bias + shader_bias, -MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS)
    with np.errstate(divide="ignore"):
        lod = np.log2(rho) + bias
    return np.clip(lod, sampler.min_lod, sampler.max_lod)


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
    result = texels[np.clip(j, 0, height - 1), np.clip(i, 0, width - 1)]
    return np.where(outside[:, None], np.asarray(border, dtype=np.float64), result)


def nearest(texels, u, v, sampler: Sampler, error_u, error_v):
    """GL_NEAREST: the texel containing (u, v). Returns colours, and ties where a texel edge
    lies within the coordinates' error bounds (in texels)."""
    height, width = texels.shape[:2]
    i = wrap(np.floor(u).astype(np.int64), width, sampler.wrap_s)
    j = wrap(np.floor(v).astype(np.int64), height, sampler.wrap_t)
    ties = (_distance_to_integer(u) <= error_u) | (_distance_to_integer(v) <= error_v)
    return fetch(texels, i, j, sampler.border_color), ties


# A filtered sample is a tie when the coordinates' error bound, times how fast the colour
# changes there, could move it by more than this (in 8-bit steps).
SENSITIVITY_TIE_LSB = 0.5


def bilinear(texels, u, v, sampler: Sampler, error_u, error_v):
    """GL_LINEAR: the four texels around (u, v) - 1/2, weighted by the fractional parts.
    Ties where the colour's slope times the coordinates' error bound reaches half a step
    (on nearly edge-on surfaces, where one pixel spans thousands of texels)."""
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
    bottom = (1 - alpha) * t00 + alpha * t10
    top = (1 - alpha) * t01 + alpha * t11
    slope_u = (1 - beta) * (t10 - t00) + beta * (t11 - t01)
    slope_v = top - bottom
    drift = np.abs(slope_u) * error_u[:, None] + np.abs(slope_v) * error_v[:, None]
    ties = np.max(drift, axis=1) * 255.0 >= SENSITIVITY_TIE_LSB
    return (1 - beta) * bottom + beta * top, ties


def _distance_to_integer(x: np.ndarray) -> np.ndarray:
    return np.abs(x - np.round(x))


_FILTERS = {"NEAREST": nearest, "LINEAR": bilinear}


def sample_image(texture: ImageTexture, sampler: Sampler, st: np.ndarray, ddx: np.ndarray,
                 ddy: np.ndarray, error: np.ndarray):
    """texture(sampler, st) with implicit derivatives: the magnification filter where
    lambda <= 0, the minification filter elsewhere (the core profile's c = 0). `error` bounds
    how far the GPU's (s, t) may be from `st`."""
    if sampler.uses_mipmaps:
        raise NotImplementedError("the reference renderer samples mipmaps from the "
                                  "filtering and mipmaps work on (issue 3)")
    texels = texel_rows(texture.pixels)
    width, height = texture.size
    u, v = st[:, 0] * width, st[:, 1] * height
    error_u, error_v = error[:, 0] * width, error[:, 1] * height
    lod = level_of_detail(ddx, ddy, texture.size, sampler)
    magnified = lod <= 0.0
    colour = np.empty((len(u), 4))
    ties = np.zeros(len(u), dtype=bool)
    for chosen, name in ((magnified, sampler.mag_filter), (~magnified, sampler.min_filter)):
        if chosen.any():
            colour[chosen], ties[chosen] = _FILTERS[name](texels, u[chosen], v[chosen], sampler,
                                                          error_u[chosen], error_v[chosen])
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
