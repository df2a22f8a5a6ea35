"""Normal maps from height maps, and heights from photos: the CrazyBump-like tool, on the CPU
(this module) and on the GPU (app.tools.normalmap_gpu), which agree within one step.

Conventions (tested):
- Heights are 0..1, brighter = higher, held as 16-bit integers (0..65535) while filtering:
  box sums of them are then exact, in int32 here and in integer textures on the GPU, so the
  two paths differ only in the last float operations.
- Texture space as everywhere in texlab: u grows to the right, v grows *up*, so image row 0
  (the top) is v = 1 and "y - 1" is the row below.
- A normal is (x, y, z) in the tangent frame (T along +u, B along +v, N out of the surface),
  encoded n * 0.5 + 0.5. OpenGL convention: green = +v (up in the picture). DirectX's green
  points down the picture, so its green is 1 - green.
- The slope at a texel is the lecture's central difference, bU = h(x-1) - h(x+1) and
  bV = h(y-1) - h(y+1) with y up; then n = normalize(intensity * bU, intensity * bV, 1).
  With `wrap` the neighbours wrap around (tiling textures keep tiling), else they clamp.
- Detail bands, like CrazyBump's sliders: the same difference taken on the height blurred
  to larger scales (fine: as it is; medium, large, very large, coarse, very coarse: a box
  blur of radius 2, 6, 16, 40 and 90 texels), its neighbours as far apart as the blur is
  wide and divided by that distance. A ramp then has the same slope in every band:
  `intensity` means the same at each. The weighted slopes are summed before normalising.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Blur radius in texels, about 2.5 times wider per band. 90 is the widest box whose sums of
# 16-bit heights stay exact in int32: 181^2 * 65535 < 2^31.
BANDS = {"fine": 0, "medium": 2, "large": 6, "very_large": 16, "coarse": 40, "very_coarse": 90}
MAX_DENOISE = 16  # the widest blur before anything else, in texels of radius
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])  # Rec. 709, as for linear-ish photos
TOP = 65535  # heights as 16-bit integers
CAVITY_RADIUS = 4
CAVITY_GAIN = 4.0  # a texel 1/4 below its neighbourhood's mean is fully occluded


@dataclass(frozen=True)
class Bands:
    fine: float = 1.0
    medium: float = 0.0
    large: float = 0.0
    very_large: float = 0.0
    coarse: float = 0.0
    very_coarse: float = 0.0

    def weights(self) -> dict[str, float]:
        return {name: getattr(self, name) for name in BANDS}

    def used(self) -> list[tuple[int, float]]:
        """(radius, weight) of the bands that take part."""
        return [(BANDS[name], weight) for name, weight in self.weights().items() if weight]


# The bands `texlab normalmap` weighs by default (its --fine, --medium, ... options), as
# CrazyBump's detail sliders: the fine slopes and, softer, the wider ones.
DEFAULT_BANDS = Bands(fine=1.0, medium=0.5, large=0.25, very_large=0.0)


CHANNELS = ("luminance", "r", "g", "b", "a")  # where a height can come from
CONVENTIONS = ("opengl", "directx")  # green up the picture, or down
BITS = (8, 16)  # per channel of the PNGs written


@dataclass(frozen=True)
class Recipe:
    """Everything `texlab normalmap` does to a height map, for both paths."""

    intensity: float = 1.0
    bands: Bands = field(default_factory=Bands)
    wrap: bool = True
    denoise: int = 0  # radius of a box blur before anything else
    sharpen: float = 0.0  # unsharp mask amount against the 3 x 3 mean, after denoising
    convention: str = "opengl"
    bits: int = 8


# `texlab normalmap IN -o OUT`: what the command does with no options (its options default to
# these fields, and the studio's panel starts from them)
DEFAULT_RECIPE = Recipe(intensity=2.0, bands=DEFAULT_BANDS)


def height_from_image(image: np.ndarray, channel: str = "luminance",
                      invert: bool = False) -> np.ndarray:
    """Heights 0..1 (float32) from an image: its luminance or one channel (r, g, b, a).
    16-bit images keep their precision (pass them as uint16)."""
    scale = 65535.0 if image.dtype == np.uint16 else 255.0
    values = image.astype(np.float32) / scale
    if values.ndim == 2:
        height = values
    elif channel == "luminance":
        height = values[..., :3] @ LUMINANCE.astype(np.float32)
    else:
        height = values[..., "rgba".index(channel)]
    return 1.0 - height if invert else height


def quantise(height: np.ndarray) -> np.ndarray:
    """Heights 0..1 to int32 0..65535 (8-bit values v land on v * 257 exactly)."""
    return np.floor(np.clip(height, 0.0, 1.0) * TOP + 0.5).astype(np.int32)


def box_sums(heights: np.ndarray, radius: int, wrap: bool) -> np.ndarray:
    """Sums over the (2 radius + 1)^2 box around each texel (int32, exact), by running sums
    along rows and then down columns; the box wraps around or clamps at the edges."""
    if radius == 0:
        return heights
    mode = "wrap" if wrap else "edge"
    width = 2 * radius + 1
    padded = np.pad(heights, ((0, 0), (radius + 1, radius)), mode=mode)
    padded[:, 0] = 0
    across = np.cumsum(padded, axis=1, dtype=np.int32)
    rows = across[:, width:] - across[:, :-width]
    padded = np.pad(rows, ((radius + 1, radius), (0, 0)), mode=mode)
    padded[0] = 0
    for row in range(1, len(padded)):  # a running sum down the columns, a row at a time:
        np.add(padded[row - 1], padded[row], out=padded[row])  # far faster than cumsum(axis=0)
    return padded[width:] - padded[:-width]


def differences(height: np.ndarray, wrap: bool, step: int = 1):
    """The lecture's bU = h(x-1, y) - h(x+1, y) and bV = h(x, y-1) - h(x, y+1), y up (in
    image rows, y - 1 is the row below), neighbours `step` texels away: slices of the
    height padded by `step`, wrapped around or repeating the edge."""
    mode = "wrap" if wrap else "edge"
    rows, columns = height.shape
    across = np.pad(height, ((0, 0), (step, step)), mode=mode)
    down = np.pad(height, ((step, step), (0, 0)), mode=mode)
    return across[:, :columns] - across[:, 2 * step:], down[2 * step:] - down[:rows]


def prepare(heights: np.ndarray, recipe: Recipe) -> np.ndarray:
    """Denoise (box mean, rounded) and sharpen (unsharp mask, rounded, clamped), int32."""
    if recipe.denoise:
        area = (2 * recipe.denoise + 1) ** 2
        heights = (2 * box_sums(heights, recipe.denoise, recipe.wrap) + area) // (2 * area)
    if recipe.sharpen:
        mean = box_sums(heights, 1, recipe.wrap) / 9.0
        sharpened = heights + recipe.sharpen * (heights - mean)
        heights = np.clip(np.floor(sharpened + 0.5), 0, TOP).astype(np.int32)
    return heights


def band_differences(heights: np.ndarray, radius: int, wrap: bool):
    """One band's (bU, bV): differences of its box sums, max(1, radius) texels apart, int32.
    They do not depend on the weights or the intensity (the studio keeps them while those
    sliders move)."""
    return differences(box_sums(heights, radius, wrap), wrap, max(1, radius))


def slopes(heights: np.ndarray, recipe: Recipe,
           band=band_differences) -> tuple[np.ndarray, np.ndarray]:
    """intensity * the weighted bands' (bU, bV), in heights of 0..1 (float32)."""
    slope_u = np.zeros(heights.shape, np.float32)
    slope_v = np.zeros(heights.shape, np.float32)
    for radius, weight in recipe.bands.used():
        step = max(1, radius)
        area = (2 * radius + 1) ** 2
        bu, bv = band(heights, radius, recipe.wrap)
        scale = np.float32(recipe.intensity * weight / (area * TOP * step))
        slope_u += bu.astype(np.float32) * scale
        slope_v += bv.astype(np.float32) * scale
    return slope_u, slope_v


def unit_normals(slope_u: np.ndarray, slope_v: np.ndarray) -> np.ndarray:
    """normalize(bU, bV, 1), H x W x 3 float32."""
    inverse_length = 1.0 / np.sqrt(slope_u * slope_u + slope_v * slope_v + 1.0)
    return np.stack([slope_u * inverse_length, slope_v * inverse_length, inverse_length],
                    axis=-1)


def normals(height: np.ndarray, intensity: float = 1.0, bands: Bands = Bands(),
            wrap: bool = True) -> np.ndarray:
    """Unit tangent-space normals (H x W x 3 float32) of heights 0..1."""
    recipe = Recipe(intensity=intensity, bands=bands, wrap=wrap)
    return unit_normals(*slopes(quantise(height), recipe))


def encode(n: np.ndarray, convention: str = "opengl", bits: int = 8) -> np.ndarray:
    """Normals to an image: n * 0.5 + 0.5, rounded; DirectX flips green. 8 bits: RGBA with
    opaque alpha (uint8); 16 bits: RGB (uint16)."""
    encoded = n * np.float32(0.5)
    encoded += np.float32(0.5)
    if convention == "directx":
        encoded[..., 1] = 1.0 - encoded[..., 1]
    rgb = to_unorm(encoded, bits)
    if bits == 16:
        return rgb
    return np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], axis=-1)


def to_unorm(values: np.ndarray, bits: int) -> np.ndarray:
    """0..1 to 8- or 16-bit integers, rounded to nearest (as the GL converts on writes);
    float32 holds 16 bits and the half exactly."""
    scaled = np.clip(values, 0, 1).astype(np.float32)
    scaled *= (1 << bits) - 1
    scaled += 0.5
    return np.floor(scaled, out=scaled).astype(np.uint8 if bits == 8 else np.uint16)


def grey(heights: np.ndarray, bits: int) -> np.ndarray:
    """16-bit integer heights as an 8- or 16-bit grey image, rounded to nearest: in
    integers, floor(h * 255 / 65535 + 1/2) (no height lies exactly halfway)."""
    if bits == 16:
        return heights.astype(np.uint16)
    return ((heights * 510 + TOP) // (2 * TOP)).astype(np.uint8)


def cavity(heights: np.ndarray, wrap: bool = True) -> np.ndarray:
    """Ambient occlusion from height alone (0..1, float): how far a texel lies below the mean
    height of its 9 x 9 neighbourhood; deep in a crevice is dark."""
    area = (2 * CAVITY_RADIUS + 1) ** 2
    depth = box_sums(heights, CAVITY_RADIUS, wrap) / area - heights
    return np.clip(1.0 - CAVITY_GAIN * np.maximum(depth, 0.0) / TOP, 0.0, 1.0)


@dataclass(frozen=True)
class Maps:
    """The tool's outputs as images: the normal map, and the heights and cavity (grey)."""

    normal: np.ndarray
    height: np.ndarray
    cavity: np.ndarray


def make_maps(height: np.ndarray, recipe: Recipe, with_cavity: bool = True) -> Maps:
    """The CPU path: heights 0..1 in, encoded maps out."""
    heights = prepare(quantise(height), recipe)
    return Maps(normal_image(heights, recipe), *height_images(heights, recipe, with_cavity))


def normal_image(heights: np.ndarray, recipe: Recipe, band=band_differences) -> np.ndarray:
    """Prepared heights to the encoded normal map."""
    return encode(unit_normals(*slopes(heights, recipe, band)), recipe.convention, recipe.bits)


def height_images(heights: np.ndarray, recipe: Recipe, with_cavity: bool = True):
    """Prepared heights to the grey height map and the cavity map (or None)."""
    occlusion = to_unorm(cavity(heights, recipe.wrap), recipe.bits) if with_cavity else None
    return grey(heights, recipe.bits), occlusion
