"""Texture atlases: several materials in one texture, laid out on a grid of cells.

Why gutters: a sample near the edge of a region reads texels across it as soon as the
footprint grows (bilinear reaches half a texel out; mipmap level k averages 2^k x 2^k
texels, so its texels straddle the region's border). Without a gutter those texels belong
to the neighbouring material, which bleeds in along the UV seams. A gutter of g texels around
each region, filled by dilating the region (repeating its edge texels outwards), keeps
levels 0 .. log2(g) clean; beyond that the bleeding comes back, only later.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from PIL import Image


@dataclass(frozen=True)
class Atlas:
    """The atlas image (H x W x 4 uint8, row 0 on top) and, per region, the (u0, v0, u1, v1)
    rectangle in texture space (v up) that its material fills."""

    pixels: np.ndarray
    regions: tuple[tuple[float, float, float, float], ...]


def pack(images: list[np.ndarray], columns: int, cell: int, gutter: int = 0) -> Atlas:
    """Lay `images` out row by row in cells of cell x cell texels. Each is resized to the
    cell minus `gutter` texels on every side, and the gutter dilated from its edge."""
    rows = -(-len(images) // columns)
    atlas = np.zeros((rows * cell, columns * cell, 4), dtype=np.uint8)
    inner = cell - 2 * gutter
    if inner < 1:
        raise ValueError(f"a gutter of {gutter} leaves nothing of a {cell}-texel cell")
    regions = []
    for index, image in enumerate(images):
        row, column = divmod(index, columns)
        fitted = np.asarray(Image.fromarray(image).resize((inner, inner), Image.BILINEAR))
        padded = np.pad(fitted, ((gutter, gutter), (gutter, gutter), (0, 0)), mode="edge")
        top, left = row * cell, column * cell
        atlas[top:top + cell, left:left + cell] = padded
        width, height = columns * cell, rows * cell
        u0, u1 = (left + gutter) / width, (left + cell - gutter) / width
        v1 = 1.0 - (top + gutter) / height  # image rows run down, v runs up
        v0 = 1.0 - (top + cell - gutter) / height
        regions.append((u0, v0, u1, v1))
    return Atlas(atlas, tuple(regions))
