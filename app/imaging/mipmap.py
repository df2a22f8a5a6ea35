"""Mipmap chains built on the CPU, as the lecture describes: each level averages 2 x 2
texels of the one above, down to 1 x 1.

- Sizes follow OpenGL: level n + 1 is floor(size / 2) on each axis, never below 1.
- An even axis averages pairs of texels. An odd axis has no pairs to average: each new texel
  then averages exactly the area of the old level it covers (2.5 texels when 5 become 2:
  t0 + t1 + t2/2, and t2/2 + t3 + t4, each over 2.5). No row or column is dropped or
  counted twice.
- `srgb=True` averages in linear light: the sRGB colour channels are decoded once, the
  chain is averaged in linear light, and each level is encoded again for storage (alpha is
  linear and is averaged as it is). Naive averaging of sRGB values darkens every level.
- Each stored level is rounded once, half up, to 8 bits. The linear chain averages the
  stored (rounded) level above, as glGenerateMipmap does; the sRGB chain carries linear
  light in float32 from level to level, so no level inherits the rounding of the one above.
"""

from __future__ import annotations

import numpy as np


def level_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """(width, height) of every level, base level first, down to 1 x 1."""
    sizes = [(width, height)]
    while sizes[-1] != (1, 1):
        w, h = sizes[-1]
        sizes.append((max(1, w // 2), max(1, h // 2)))
    return sizes


FILTERS = ("box",)  # the 2 x 2 box average (box_chain); the one there is


def box_chain(image: np.ndarray, srgb: bool = False) -> list[np.ndarray]:
    """Levels 1 to q of an H x W x 4 uint8 image (row 0 on top), each H' x W' x 4 uint8."""
    return _srgb_chain(image) if srgb else _linear_chain(image)


def float_chain(level: np.ndarray) -> list[np.ndarray]:
    """Levels 1 to q of an H x W x C float image, by the same 2 x 2 (and exact-area, on an
    odd side) averages, kept in float32 with no rounding between levels."""
    return _halvings(level, _float_half)


def _linear_chain(image: np.ndarray) -> list[np.ndarray]:
    return _halvings(image, _linear_half)


def _halvings(image: np.ndarray, half) -> list[np.ndarray]:
    """`half` applied again and again down to 1 x 1: levels 1 to q."""
    levels = []
    current = image
    while current.shape[:2] != (1, 1):
        current = half(current)
        levels.append(current)
    return levels


def _srgb_chain(image: np.ndarray) -> list[np.ndarray]:
    """Colour in linear light, alpha by the integer chain. Decoding with a table is exact per
    byte; encoding reads a table at 1/65535 steps of linear light, at most 0.05 of a step from
    the exact encoding (at the steep dark end)."""
    alphas = _linear_chain(image[..., 3:])
    levels = []
    linear = None
    for alpha in alphas:
        linear = _decoded_half(image) if linear is None else _float_half(linear)
        index = (linear * np.float32(65535) + np.float32(0.5)).astype(np.uint16)
        levels.append(np.concatenate([np.take(ENCODE_TABLE, index), alpha], axis=2))
    return levels


def _decoded_half(image: np.ndarray) -> np.ndarray:
    """Level 1 in linear light straight from the bytes: each quad's four texels decoded and
    summed as _float_half sums them (the same result), without decoding the whole of level 0
    into memory first; that pass was half the chain's time."""
    height, width = image.shape[:2]
    if height % 2 or width % 2:
        return _float_half(np.take(DECODE_TABLE, image[..., :3]))
    quads = image[..., :3].reshape(height // 2, 2, width // 2, 2, 3)
    half = np.take(DECODE_TABLE, quads[:, 0, :, 0])
    half += np.take(DECODE_TABLE, quads[:, 0, :, 1])
    half += np.take(DECODE_TABLE, quads[:, 1, :, 0])
    half += np.take(DECODE_TABLE, quads[:, 1, :, 1])
    half *= np.float32(0.25)
    return half


def _float_half(level: np.ndarray) -> np.ndarray:
    height, width = level.shape[:2]
    if height % 2 == 0 and width % 2 == 0:
        quads = level.reshape(height // 2, 2, width // 2, 2, level.shape[2])
        half = quads[:, 0, :, 0] + quads[:, 0, :, 1]
        half += quads[:, 1, :, 0]
        half += quads[:, 1, :, 1]
        half *= np.float32(0.25)
        return half
    return _halve(_halve(level, 0), 1).astype(np.float32)


def _linear_half(level: np.ndarray) -> np.ndarray:
    height, width = level.shape[:2]
    if height % 2 == 0 and width % 2 == 0:  # the common case, in exact integer arithmetic
        quads = level.reshape(height // 2, 2, width // 2, 2, level.shape[2]).astype(np.uint16)
        total = quads[:, 0, :, 0] + quads[:, 0, :, 1] + quads[:, 1, :, 0] + quads[:, 1, :, 1]
        return ((total + 2) >> 2).astype(np.uint8)
    return _round(_halve(_halve(level.astype(np.float64), 0), 1))


def _halve(values: np.ndarray, axis: int) -> np.ndarray:
    """Average along one axis down to floor(n / 2) samples, each the mean of the exact
    interval of the old samples it covers (n = 1 stays as it is)."""
    n = values.shape[axis]
    if n == 1:
        return values
    m = n // 2
    if n % 2 == 0:
        pairs = np.moveaxis(values, axis, 0).reshape(m, 2, *np.delete(values.shape, axis))
        return np.moveaxis(pairs.mean(axis=1), 0, axis)
    taps, weights = odd_taps(n)
    moved = np.moveaxis(values, axis, 0)
    result = sum(moved[taps[:, k]] * weights[:, k].reshape(-1, *([1] * (moved.ndim - 1)))
                 for k in range(3))
    return np.moveaxis(result, 0, axis)


def odd_taps(n: int) -> tuple[np.ndarray, np.ndarray]:
    """For an odd n halved to m = n // 2: per new sample, the 3 old samples its interval
    [i n / m, (i + 1) n / m) touches and the share of the interval each covers."""
    m = n // 2
    width = n / m
    start = np.arange(m) * width
    first = np.floor(start).astype(int)
    taps = np.minimum(first[:, None] + np.arange(3), n - 1)
    left = np.clip(np.minimum(taps + 1, start[:, None] + width) - np.maximum(taps,
                                                                            start[:, None]), 0, 1)
    left[:, 1:][taps[:, 1:] == taps[:, :-1]] = 0.0  # a tap clamped onto its neighbour
    return taps, left / width


def _round(values: np.ndarray) -> np.ndarray:
    return np.floor(values + 0.5).clip(0, 255).astype(np.uint8)


def srgb_to_linear(values: np.ndarray) -> np.ndarray:
    """The sRGB decoding of GL 4.6 equation 8.17 (values 0..1)."""
    return np.where(values <= 0.04045, values / 12.92, ((values + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB encoding of GL 4.6 equation 17.1, to 0..255 (not yet rounded)."""
    linear = np.clip(linear, 0.0, 1.0)
    return 255.0 * np.where(linear < 0.0031308, linear * 12.92,
                            1.055 * linear ** (1 / 2.4) - 0.055)


# sRGB byte -> linear light, and linear light at 1/65535 steps -> sRGB byte.
DECODE_TABLE = srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)
ENCODE_TABLE = _round(linear_to_srgb(np.arange(65536) / 65535.0))
