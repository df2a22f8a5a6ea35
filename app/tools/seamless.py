"""Making any image tile: `texlab seamless`, and the measure of a seam.

Tiled, an image shows its borders: where the right edge meets the left edge of the next copy
the picture jumps. Two ways to remove the jump:

- periodic: the periodic-plus-smooth decomposition (L. Moisan, "Periodic plus smooth image
  decomposition", 2011). An image u is p + s, where s is smooth and carries all of the jump
  across the wrapped border, and p tiles. s solves the discrete Poisson equation
  laplacian(s) = v, where v is zero inside and holds the border jumps on the border rows and
  columns; in Fourier space s^(q, r) = v^(q, r) / (2 cos(2 pi q / M) + 2 cos(2 pi r / N) - 4),
  with s^(0, 0) = 0 (p keeps u's mean). The result keeps all of u's detail; only the slow
  shading across it changes.
- crossfade: the image offset by half its size has no jump at its border (that was u's
  middle), but one down the middle. Blend the two with weights that give the offset copy
  the borders and the original the middle, horizontally and then vertically. `overlap` is
  the share of the half-width over which the weights ramp. Detail is averaged where they
  blend, so it softens there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

METHODS = ("periodic", "crossfade")


# border / interior jump at or under which a tiling shows no seam: the border then jumps no
# more than neighbours inside do (the shipped photos: 3.2 and 5.7 raw, 0.67 and 0.86 periodic).
SEAM_UNSEEN = 1.15


@dataclass(frozen=True)
class SeamReport:
    """Mean absolute jump between neighbouring texels (0..255 per channel): across the
    wrapped border (last column to first, last row to first) and inside the image."""

    border: float
    interior: float

    @property
    def ratio(self) -> float:
        """border / interior: about 1 or less for an image that tiles."""
        if self.interior == 0.0:
            return 0.0 if self.border == 0.0 else float("inf")
        return self.border / self.interior

    def line(self) -> str:
        verdict = "tiles without a visible seam" if self.ratio <= SEAM_UNSEEN else \
            f"the seam shows; {SEAM_UNSEEN:g} or less tiles unseen"
        return (f"border jump {self.border:.2f}, interior {self.interior:.2f} "
                f"(ratio {self.ratio:.2f}: {verdict})")


def seam_report(image: np.ndarray) -> SeamReport:
    """How visible the seam of a tiled image is: border jumps against interior ones. Colour
    channels only (alpha is not a picture's content); a single row or column has no inside
    in that direction and counts only the other."""
    values = _colour(image).astype(np.float64)
    border, inside = [], []
    for axis in (0, 1):
        if values.shape[axis] < 2:
            continue
        first, last = np.take(values, 0, axis=axis), np.take(values, -1, axis=axis)
        border.append(np.abs(first - last).ravel())
        inside.append(np.abs(np.diff(values, axis=axis)).ravel())
    if not border:
        return SeamReport(0.0, 0.0)
    return SeamReport(float(np.concatenate(border).mean()),
                      float(np.concatenate(inside).mean()))


def make_seamless(image: np.ndarray, method: str = "periodic",
                  overlap: float = 1.0) -> np.ndarray:
    """An image of the same size and type that tiles (uint8 or uint16, H x W x C)."""
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}")
    top = 65535.0 if image.dtype == np.uint16 else 255.0
    values = image.astype(np.float64)
    colour = values[..., :3] if values.ndim == 3 else values
    tiled = periodic(colour) if method == "periodic" else crossfade(colour, overlap)
    out = values.copy()
    if values.ndim == 3:
        out[..., :3] = tiled
        if values.shape[2] == 4:  # alpha too, when it varies
            out[..., 3] = periodic(values[..., 3]) if method == "periodic" else \
                crossfade(values[..., 3], overlap)
    else:
        out = tiled
    return np.clip(np.floor(out + 0.5), 0, top).astype(image.dtype)


def periodic(values: np.ndarray) -> np.ndarray:
    """The periodic component p = u - s of an H x W (x C) float image."""
    rows, columns = values.shape[:2]
    jumps = np.zeros_like(values)
    across_columns = values[:, 0] - values[:, -1]  # the jump the tiling makes, left to right
    across_rows = values[0] - values[-1]
    jumps[:, -1] += across_columns
    jumps[:, 0] -= across_columns
    jumps[-1] += across_rows
    jumps[0] -= across_rows
    q = np.arange(rows).reshape(-1, 1)
    r = np.arange(columns).reshape(1, -1)
    denominator = 2 * np.cos(2 * np.pi * q / rows) + 2 * np.cos(2 * np.pi * r / columns) - 4
    denominator[0, 0] = 1.0  # the mean: s^(0, 0) = 0 below
    if values.ndim == 3:
        denominator = denominator[..., None]
    spectrum = np.fft.fft2(jumps, axes=(0, 1)) / denominator
    spectrum[0, 0] = 0.0
    smooth = np.real(np.fft.ifft2(spectrum, axes=(0, 1)))
    return values - smooth


def crossfade(values: np.ndarray, overlap: float = 1.0) -> np.ndarray:
    """Blend with the copy offset by about half: across columns, then across rows. The
    offset is the one, within an eighth of the middle, whose new border joins the two
    original neighbours that differ least. Two unrelated pictures averaged lose contrast
    (half and half: by sqrt(2)), which shows as a washed-out band; so the blend keeps the
    variance: (w a + (1 - w) b - mean) / sqrt(w^2 + (1 - w)^2) + mean."""
    out = values
    for axis in (1, 0):
        n = out.shape[axis]
        if n < 2:
            continue
        offset = np.roll(out, _best_offset(out, axis), axis=axis)
        shape = [1] * out.ndim
        shape[axis] = n
        weight = _middle_weight(n, overlap).reshape(shape)  # 1: the original, 0: the copy
        mean = out.mean(axis=(0, 1), keepdims=True)
        blend = weight * out + (1.0 - weight) * offset
        out = (blend - mean) / np.sqrt(weight ** 2 + (1.0 - weight) ** 2) + mean
    return out


def _search(n: int) -> int:
    """How far from the middle the offset may go (the copy's own seam stays where the
    original has full weight)."""
    return n // 8


def _best_offset(values: np.ndarray, axis: int) -> int:
    """k, near n / 2, such that rolling by k puts original neighbours k - 1 and k (the
    pair that differs least) on either side of the new border."""
    n = values.shape[axis]
    jumps = np.abs(np.diff(values, axis=axis)).mean(axis=tuple(a for a in range(values.ndim)
                                                                 if a != axis))
    candidates = np.arange(max(1, n // 2 - _search(n)), min(n - 1, n // 2 + _search(n)) + 1)
    if len(candidates) == 0:
        return n // 2
    return int(candidates[np.argmin(jumps[candidates - 1])])


def _middle_weight(n: int, overlap: float) -> np.ndarray:
    """0 on the border texels (they hold the offset copy, whose neighbours across the wrap
    are neighbours in the original), rising over `overlap` of the way to 1 before the band
    around the middle where the copy has its own seam."""
    distance = np.minimum(np.arange(n), n - 1 - np.arange(n))  # texels to the border
    reach = (n - 1) / 2 - _search(n) - 1
    ramp = max(overlap * reach, 1e-6)
    return np.clip(distance / ramp, 0.0, 1.0)


def _colour(image: np.ndarray) -> np.ndarray:
    return image[..., :3] if image.ndim == 3 else image
