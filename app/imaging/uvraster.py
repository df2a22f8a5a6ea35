"""Triangles rasterised in texture space, and dilation into the texels they leave empty.

`rasterise` finds, for every texel centre of a W x H texture, the triangle of a UV layout
that covers it and its barycentric coordinates there (the texel's surface point, for a
lightmapper; its coverage, for an atlas). `dilate` then fills the texels no triangle
covers from their covered neighbours, ring by ring: the gutters, so that bilinear filtering
and coarser mipmap levels at a chart's edge read the chart's own colour, not the empty
texels around it (lecture: atlas bleeding at UV seams).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CANDIDATE_CHUNK = 1 << 20  # texel-triangle candidates per numpy pass


@dataclass(frozen=True)
class Coverage:
    """Per texel (H x W, row 0 on top): the covering triangle (-1: none) and barycentric
    coordinates (H x W x 3) of the texel centre in it."""

    triangle: np.ndarray
    barycentric: np.ndarray

    @property
    def covered(self) -> np.ndarray:
        return self.triangle >= 0


def rasterise(uv: np.ndarray, faces: np.ndarray, size: tuple[int, int]) -> Coverage:
    """Texel centres (i + 1/2, j + 1/2) / size against each triangle's (u, v) (v up).
    Where triangles overlap, the last one wins (a layout without overlaps has none)."""
    width, height = size
    corners = uv[faces] * np.array([width, height], dtype=np.float64)  # T x 3 x 2, texels
    low = np.clip(np.floor(corners.min(axis=1) - 0.5), 0, [width - 1, height - 1]).astype(int)
    high = np.clip(np.ceil(corners.max(axis=1) - 0.5), 0, [width - 1, height - 1]).astype(int)
    spans = high - low + 1
    counts = spans[:, 0] * spans[:, 1]
    triangle = np.full(height * width, -1, np.int64)
    barycentric = np.zeros((height * width, 3))
    starts = np.concatenate([[0], np.cumsum(counts)])
    first = 0
    while first < len(faces):  # chunks of whole triangles, about CANDIDATE_CHUNK candidates
        last = int(np.searchsorted(starts, starts[first] + CANDIDATE_CHUNK, side="right")) - 1
        last = max(last, first + 1)
        _cover(corners[first:last], low[first:last], spans[first:last], counts[first:last],
               np.arange(first, min(last, len(faces))), width, triangle, barycentric)
        first = last
    flip = np.arange(height)[::-1]  # texture rows run up, image rows down
    return Coverage(triangle.reshape(height, width)[flip],
                    barycentric.reshape(height, width, 3)[flip])


def _cover(corners, low, spans, counts, ids, width, triangle, barycentric) -> None:
    owner = np.repeat(np.arange(len(ids)), counts)
    offset = np.arange(len(owner)) - np.repeat(np.cumsum(counts) - counts, counts)
    x = low[owner, 0] + offset % spans[owner, 0]
    y = low[owner, 1] + offset // spans[owner, 0]
    point = np.stack([x + 0.5, y + 0.5], axis=1)
    a, b, c = corners[owner, 0], corners[owner, 1], corners[owner, 2]
    area = _cross(b - a, c - a)
    with np.errstate(divide="ignore", invalid="ignore"):
        w1 = _cross(point - a, c - a) / area
        w2 = _cross(b - a, point - a) / area
    w0 = 1.0 - w1 - w2
    inside = (np.abs(area) > 1e-12) & (w0 >= -1e-9) & (w1 >= -1e-9) & (w2 >= -1e-9)
    texel = (y * width + x)[inside]
    triangle[texel] = ids[owner[inside]]
    barycentric[texel] = np.stack([w0, w1, w2], axis=1)[inside]


def _cross(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    return p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0]


def dilate(values: np.ndarray, covered: np.ndarray, rings: int) -> np.ndarray:
    """`values` (H x W x C) with each empty texel next to covered ones set to the mean of
    its covered 8 neighbours, `rings` times over (each ring one texel wider)."""
    result = values.astype(np.float64).copy()
    filled = covered.copy()
    height, width = filled.shape
    for _ in range(rings):
        padded_values = np.pad(result * filled[..., None], ((1, 1), (1, 1), (0, 0)))
        padded_filled = np.pad(filled, 1).astype(np.float64)
        total = np.zeros_like(result)
        count = np.zeros(filled.shape)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dx or dy:
                    window = (slice(1 + dy, 1 + dy + height), slice(1 + dx, 1 + dx + width))
                    total += padded_values[window]
                    count += padded_filled[window]
        grow = ~filled & (count > 0)
        if not grow.any():
            break
        result[grow] = total[grow] / count[grow, None]
        filled = filled | grow
    return result
