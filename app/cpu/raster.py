"""Triangle rasterisation as the OpenGL specification describes it, in numpy.

Coordinates here are GL window coordinates: x right, y *up*, pixel (x, y) has its centre at
(x + 0.5, y + 0.5). The caller turns rows into the image convention once, at the very end
(app.core.scene.gl_rows).

The stages, in pipeline order:
1. clipping against the near plane (z_c >= -w_c) in clip space; a triangle that crosses it
   becomes one or two triangles. Fragments beyond the far plane are dropped per pixel.
2. the viewport transform to window coordinates, and vertex snapping to 1/256 pixel, the
   sub-pixel grid llvmpipe rasterises on (the spec asks for at least 4 bits).
3. coverage from integer edge functions on the snapped vertices: exact, so a pixel centre on
   an edge shared by two triangles is decided by the fill rule alone and drawn once.
4. attribute interpolation at pixel centres, perspective-correct (barycentrics divided by w)
   or linear in window space (`noperspective`), and depth linear in window space.
5. derivatives per 2x2 quad, as GPUs take them: every quad a triangle touches is evaluated
   at all four pixels (the uncovered ones are "helper" pixels), and
   d/dx = f(right) - f(left) along the quad's first row, d/dy = f(top) - f(bottom) along its
   first column.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.cpu import trace
from app.cpu.sampling import Footprint

SUBPIXEL_BITS = 8
SUBPIXEL = 1 << SUBPIXEL_BITS

# The fill rule: a pixel centre exactly on an edge belongs to the triangle for which that
# edge is a left edge, or a horizontal edge on the "top" side. It is the top-left rule of
# D3D applied in memory order; a framebuffer object stores its bottom row first, so in GL's
# y-up window coordinates the owned horizontal edges are the *lower* ones (measured on
# llvmpipe; tests/test_gpu_vs_cpu.py pins it). Set True for y-down framebuffers.
HORIZONTAL_OWNED_IS_UPPER = False
# A triangle reaching outside the viewport is clipped by llvmpipe to the viewport's planes;
# the new vertices are computed in float32 and snapped again, which moves its edges by up to
# a sub-pixel step. Pixel centres this close to such an edge are ties (measured: all
# coverage differences over 300 random frames lay within 0.0017 px of a clipped edge).
CLIPPED_EDGE_TIE_PIXELS = 2.0 / SUBPIXEL
# How far a float32 GPU's interpolated attribute a may be from the exact value, in units of
# 2^-23 * (|a| + |da/dx| (x + 1) + |da/dy| (y + 1)), the size of the terms of the plane
# equation it evaluates at pixel (x, y). Measured on llvmpipe with 2,400 random triangles
# (coordinates rendered to a float32 target), the worst pixel per triangle: 99th percentile
# 2.6 and worst 16 (a sliver) for triangles inside the viewport; 99th percentile 22 and
# worst 50 for triangles it clipped. The bounds below cover all but the rarest slivers.
INTERPOLATION_ULPS = 8.0
CLIPPED_INTERPOLATION_ULPS = 128.0
FLOAT32_EPSILON = 2.0 ** -23
# A vertex this far outside the viewport (pixels) makes the GPU clip the triangle.
CLIP_SLACK_PIXELS = 1e-3
# A window coordinate whose float32 value may lie on either side of a rounding boundary of
# the sub-pixel grid: within this many float32 ulps of it, it may snap either way.
SNAP_ULPS = 8.0


@dataclass
class _Piece:
    """The fragments of one batch of triangles, like Fragments but with every varying side
    by side (F x K, as _Layout stacks them)."""

    x: np.ndarray
    y: np.ndarray
    depth: np.ndarray
    primitive: np.ndarray
    values: np.ndarray
    ddx: np.ndarray
    ddy: np.ndarray
    tie_pixels: tuple[np.ndarray, np.ndarray]
    ulps: np.ndarray
    other_ddx: np.ndarray
    other_ddy: np.ndarray
    covered: np.ndarray
    certain: np.ndarray

    @staticmethod
    def empty(width: int, tie_pixels=None) -> _Piece:
        """No fragments (but possibly tie pixels), with `width` varying components."""
        none = np.zeros(0, dtype=int)
        stacked = np.zeros((0, width))
        flags = np.zeros(0, dtype=bool)
        return _Piece(none, none, np.zeros(0), none, stacked, stacked, stacked,
                      tie_pixels or (none, none), np.zeros(0), stacked, stacked, flags, flags)

    def parts(self) -> tuple:
        return (self.x, self.y, self.depth, self.primitive, self.values, self.ddx, self.ddy,
                *self.tie_pixels, self.ulps, self.other_ddx, self.other_ddy, self.covered,
                self.certain)


@dataclass
class Fragments:
    """The fragments of one draw: pixel positions (GL window coordinates), window depth, the
    primitive each came from (draw order), and per varying its value and quad derivatives.
    `tie_pixels` (x, y) are pixels whose coverage is a tie, covered or not."""

    x: np.ndarray
    y: np.ndarray
    depth: np.ndarray
    primitive: np.ndarray
    values: dict[str, np.ndarray]
    ddx: dict[str, np.ndarray]
    ddy: dict[str, np.ndarray]
    tie_pixels: tuple[np.ndarray, np.ndarray]
    ulps: np.ndarray  # per fragment: INTERPOLATION_ULPS, or the clipped bound
    # The quad's other row's d/dx and other column's d/dy: with `ddx`, `ddy` the derivatives
    # an implementation may take, coarse from either row or fine per pixel.
    other_ddx: dict[str, np.ndarray]
    other_ddy: dict[str, np.ndarray]
    # With a coverage band (the conformance model): whether the reference's own fill rule
    # covers the fragment, and whether every implementation does (else it may or may not).
    covered: np.ndarray
    certain: np.ndarray
    # The varyings side by side as the rasteriser interpolated them: (_Layout, values, ddx,
    # ddy, other_ddx, other_ddy), F x K each, whose columns the dicts above are. `select`
    # takes their rows at once, not each varying's strided columns apart.
    stacked: tuple | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return len(self.x)

    def select(self, which) -> Fragments:
        """The fragments `which` (an index array or mask), with their values and ties."""
        which = np.asarray(which)
        if which.dtype == bool:  # the mask's indices found once, not once per array
            which = np.flatnonzero(which)
        if self.stacked is not None:
            layout, *planes = self.stacked
            taken = [plane.take(which, axis=0) for plane in planes]
            values, ddx, ddy, other_ddx, other_ddy = (layout.split(plane) for plane in taken)
            stacked = (layout, *taken)
        else:
            values, ddx, ddy, other_ddx, other_ddy = (
                {name: part[which] for name, part in arrays.items()}
                for arrays in (self.values, self.ddx, self.ddy, self.other_ddx,
                               self.other_ddy))
            stacked = None
        return Fragments(self.x[which], self.y[which], self.depth[which],
                         self.primitive[which], values, ddx, ddy, self.tie_pixels,
                         self.ulps[which], other_ddx, other_ddy, self.covered[which],
                         self.certain[which], stacked)

    def error_bound(self, name: str, relative: float | None = None) -> np.ndarray:
        """How far a float32 GPU's value of varying `name` may lie from these exact values:
        the interpolation error model above, per fragment and component; or, given a
        `relative` error, that share of the plane equation's terms."""
        terms = (np.abs(self.values[name]) + np.abs(self.ddx[name]) * (self.x[:, None] + 1)
                 + np.abs(self.ddy[name]) * (self.y[:, None] + 1))
        if relative is not None:
            return relative * terms
        return self.ulps[:, None] * FLOAT32_EPSILON * terms

    def footprint(self, name: str, error: np.ndarray | None = None) -> Footprint:
        """Where a texture() call with varying `name` as its coordinates samples: its values,
        quad derivatives (both rows and both columns) and, unless another `error` is given,
        the interpolation error bound (`error_bound`)."""
        return Footprint(self.values[name], self.ddx[name], self.ddy[name],
                         self.error_bound(name) if error is None else error,
                         self.other_ddx[name], self.other_ddy[name])


def rasterize(clip: np.ndarray, varyings: dict[str, np.ndarray], indices: np.ndarray,
              size: tuple[int, int], perspective: bool = True,
              cull_back_faces: bool = False, scissor=None, band: float = 0.0) -> Fragments:
    """All fragments of indexed triangles given in clip coordinates (N x 4, float64) with
    per-vertex varyings (name -> N x k); with a `scissor` box (x, y, width, height), only
    those inside it (their quads' helper pixels are evaluated all the same). With a `band`
    (pixels), also the fragments whose centre lies within it of an edge, covered or not: an
    implementation whose vertices may sit that far from these decides them otherwise
    (`Fragments.certain` is False)."""
    triangles = clip[indices]
    per_corner = {name: values[indices] for name, values in varyings.items()}
    primitive = np.arange(len(indices))
    triangles, per_corner, primitive, cut = clip_near(triangles, per_corner, primitive,
                                                      perspective)
    window = to_window(triangles, size)
    layout = _Layout(varyings)
    trace.record("vertices", clip=triangles, window=window, primitive=primitive, near_cut=cut,
                 columns=layout.columns, corners=per_corner)
    facing = _Triangles.counter_clockwise(window, triangles[..., 3], layout.stack(per_corner),
                                          cut, primitive, cull_back_faces)
    target = _Target(size, perspective, scissor or (0, 0, *size), band)
    return _concatenate(_rasterize_batches(facing, target), layout)


def to_window(clip: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """Clip coordinates (..., 4) to window coordinates (..., 3): x, y in pixels, z in [0, 1]
    (glViewport(0, 0, width, height), glDepthRange(0, 1))."""
    ndc = clip[..., :3] / clip[..., 3:4]
    width, height = size
    return np.stack([(ndc[..., 0] + 1.0) * 0.5 * width,
                     (ndc[..., 1] + 1.0) * 0.5 * height,
                     (ndc[..., 2] + 1.0) * 0.5], axis=-1)


# -- 1. near-plane clipping ----------------------------------------------------------------

def clip_near(triangles, per_corner, primitive, perspective):
    """Clip triangles (T x 3 x 4) against z_c >= -w_c, keeping their winding. The new vertices'
    varyings are interpolated in clip space, or for `noperspective` varyings at the same
    point's window-space parameter, so interpolating them linearly on screen stays exact.
    Also returns which of the resulting triangles were cut."""
    distance = triangles[..., 2] + triangles[..., 3]
    inside = distance >= 0.0
    keep = inside.all(axis=1)
    if keep.all():
        return triangles, per_corner, primitive, np.zeros(len(triangles), dtype=bool)
    out_tri = [triangles[keep]]
    out_var = {name: [values[keep]] for name, values in per_corner.items()}
    out_prim = [primitive[keep]]
    out_cut = [np.zeros(int(keep.sum()), dtype=bool)]
    for index in np.flatnonzero(~keep & inside.any(axis=1)):
        for polygon in _clip_polygon(triangles[index], distance[index],
                                     {n: v[index] for n, v in per_corner.items()}, perspective):
            positions, values = polygon
            out_tri.append(positions[None])
            for name in out_var:
                out_var[name].append(values[name][None])
            out_prim.append(np.array([primitive[index]]))
            out_cut.append(np.array([True]))
    return (np.concatenate(out_tri), {n: np.concatenate(v) for n, v in out_var.items()},
            np.concatenate(out_prim), np.concatenate(out_cut))


def _clip_polygon(corners, distance, values, perspective):
    """Sutherland-Hodgman against one plane, then a fan: yields (3 x 4 positions, varyings)."""
    polygon_positions, polygon_values = [], {name: [] for name in values}
    for a in range(3):
        b = (a + 1) % 3
        if distance[a] >= 0:
            polygon_positions.append(corners[a])
            for name in values:
                polygon_values[name].append(values[name][a])
        if (distance[a] >= 0) != (distance[b] >= 0):
            t = distance[a] / (distance[a] - distance[b])
            polygon_positions.append(corners[a] + t * (corners[b] - corners[a]))
            w_a, w_b = corners[a][3], corners[b][3]
            screen_t = t if perspective else t * w_b / ((1 - t) * w_a + t * w_b)
            for name in values:
                polygon_values[name].append(values[name][a] + screen_t *
                                            (values[name][b] - values[name][a]))
    for k in range(1, len(polygon_positions) - 1):
        fan = (0, k, k + 1)
        yield (np.array([polygon_positions[i] for i in fan]),
               {name: np.array([polygon_values[name][i] for i in fan]) for name in values})


# -- 2.-5. triangles, in batches ---------------------------------------------------------
#
# Triangles are rasterised many at a time: those whose bounding boxes (grown to whole 2 x 2
# quads) fit the same power-of-two size share one array with a leading triangle axis, so the
# work is numpy's, not a Python loop per triangle.

@dataclass
class _Triangles:
    """Triangles in window space, T of them side by side: vertices snapped to the sub-pixel
    grid (`fixed`, T x 3 x 2 integers), window coordinates (T x 3 x 3), clip w (T x 3), the
    varyings at the corners side by side (T x 3 x K), whether near clipping cut each, and
    the primitive (draw order) each came from."""

    fixed: np.ndarray
    window: np.ndarray
    w: np.ndarray
    corners: np.ndarray
    cut: np.ndarray
    primitive: np.ndarray

    @staticmethod
    def counter_clockwise(window, w, corners, cut, primitive, cull_back_faces) -> _Triangles:
        """Snapped to the sub-pixel grid, without the degenerate ones (and the back faces,
        when culled), every one counter-clockwise (vertices 1 and 2 of the clockwise ones
        swapped)."""
        fixed = np.round(window[..., :2] * SUBPIXEL).astype(np.int64)  # T x 3 x 2
        area = _edge(fixed[:, 0], fixed[:, 1], fixed[:, 2, 0], fixed[:, 2, 1])
        keep = (area != 0) & ~((area < 0) & cull_back_faces)
        order = np.where((area < 0)[:, None], [0, 2, 1], [0, 1, 2])[keep]
        rows = np.flatnonzero(keep)[:, None]
        return _Triangles(fixed[rows, order], window[rows, order], w[rows, order],
                          corners[rows, order], cut[keep], primitive[keep])

    def __getitem__(self, which) -> _Triangles:
        return _Triangles(self.fixed[which], self.window[which], self.w[which],
                          self.corners[which], self.cut[which], self.primitive[which])

    def gpu_clips(self, size) -> np.ndarray:
        """Per triangle: does the GPU clip it (cut by the near plane, or reaching outside
        the viewport)?"""
        return self.cut | _reaches_outside(self.window, size)


@dataclass(frozen=True)
class _Target:
    """What the triangles are rasterised into and how: the viewport's `size`, perspective
    or window-space interpolation, the scissor box (x, y, width, height) and the coverage
    band (pixels; 0 without the conformance model)."""

    size: tuple[int, int]
    perspective: bool
    scissor: tuple[int, int, int, int]
    band: float = 0.0


def _rasterize_batches(triangles: _Triangles, target: _Target) -> list[_Piece]:
    """The fragments of counter-clockwise triangles, as one _Piece per batch."""
    low, high = _quad_boxes(triangles.fixed, target.size, target.scissor)
    extent = np.maximum(high - low + 1, 2)
    bucket = (2 ** np.ceil(np.log2(extent))).astype(int)  # even, at most twice the box
    pieces = []
    for bucket_shape in {tuple(b) for b in bucket}:
        chosen = np.flatnonzero((bucket == bucket_shape).all(axis=1) & (high >= low).all(axis=1))
        if len(chosen):
            pieces.append(_batch(triangles[chosen], _grid(extent[chosen], bucket_shape),
                                 low[chosen], high[chosen], target))
    return [piece for piece in pieces if piece is not None]


def _grid(extents, bucket) -> tuple[int, int]:
    """The grid a batch is drawn on: its largest box (even sides, as quads start on even
    pixels), not the bucket's power of two (up to four times the pixels). A grid's pixels
    past a triangle's box are neither covered nor ties, so its size changes no fragment."""
    return tuple(int(side) for side in extents.max(axis=0))


class _Layout:
    """Where each varying's components sit among all of them, side by side (T x 3 x K at
    the corners): the varyings are interpolated as one."""

    def __init__(self, varyings: dict[str, np.ndarray]):
        widths = [values.shape[-1] for values in varyings.values()]
        stops = np.cumsum(widths)
        self.columns = {name: slice(stop - width, stop)
                        for name, width, stop in zip(varyings, widths, stops, strict=True)}
        self.width = int(sum(widths))

    def stack(self, varyings: dict[str, np.ndarray]) -> np.ndarray:
        return np.concatenate([varyings[name] for name in self.columns], axis=-1)

    def split(self, stacked: np.ndarray) -> dict[str, np.ndarray]:
        return {name: stacked[:, columns] for name, columns in self.columns.items()}


def _batch(triangles: _Triangles, shape, low, high, target: _Target):
    """Triangles each on a grid of `shape` (width, height) pixels from the low corner of its
    box (`low`, `high`: T x 2, inclusive). The grid's pixel columns are T x 1 x w and its
    rows T x h x 1: what is separable in x and y is computed on those and only broadcast to
    T x h x w. A grid reaches past its box (the batch's largest box); pixels there are
    neither covered nor ties, whatever the batch, so a scissored render marks the same."""
    fixed, window = triangles.fixed, triangles.window
    px = low[:, 0, None, None] + np.arange(shape[0])[None, None, :]
    py = low[:, 1, None, None] + np.arange(shape[1])[None, :, None]
    left, bottom, width, height = target.scissor  # within the viewport
    in_viewport = (px >= left) & (px < left + width) & (py >= bottom) & (py < bottom + height)
    in_viewport &= (px <= high[:, 0, None, None]) & (py <= high[:, 1, None, None])
    inside = _coverage(fixed, px, py)
    covered = inside & in_viewport
    gpu_clips = triangles.gpu_clips(target.size)
    origin = (px[:, 0, 0], py[:, 0, 0])
    if target.band > 0.0:
        grown, shrunk = _edge_band(fixed, px, py, target.band)
        drawn = (inside | grown) & in_viewport
        if not drawn.any():
            return None
        return _quad_fragments(drawn, origin, triangles, target.perspective, gpu_clips, None,
                               (covered, shrunk & covered))
    ties = np.zeros(covered.shape, dtype=bool)
    if gpu_clips.any():
        ties[gpu_clips] = _near_edges(window[gpu_clips], px[gpu_clips] + 0.5,
                                      py[gpu_clips] + 0.5)
    ties[~gpu_clips] = _snap_ties(window[~gpu_clips], fixed[~gpu_clips], px[~gpu_clips],
                                  py[~gpu_clips], inside[~gpu_clips])
    ties &= in_viewport
    tie_pixels = (np.broadcast_to(px, ties.shape)[ties], np.broadcast_to(py, ties.shape)[ties])
    if not covered.any():
        return _Piece.empty(triangles.corners.shape[-1], tie_pixels) if ties.any() else None
    return _quad_fragments(covered, origin, triangles, target.perspective, gpu_clips,
                           tie_pixels)


def _quad_fragments(covered, origin, triangles: _Triangles, perspective, gpu_clips, tie_pixels,
                    flags=None) -> _Piece:
    """Attributes only in the 2 x 2 quads that hold a covered pixel, at all four of their
    pixels (the uncovered ones are the helper pixels the derivatives need). `origin`: each
    triangle's grid origin (left, bottom)."""
    (left, bottom), window, w = origin, triangles.window, triangles.w
    corners, primitive = triangles.corners, triangles.primitive
    t, h, w_ = covered.shape
    live = covered.reshape(t, h // 2, 2, w_ // 2, 2).any(axis=(2, 4))
    owner, quad_y, quad_x = np.nonzero(live)  # one row per live quad
    offsets = np.arange(2)
    qx = left[owner][:, None, None] + 2 * quad_x[:, None, None] + offsets[None, None, :]
    qy = bottom[owner][:, None, None] + 2 * quad_y[:, None, None] + offsets[None, :, None]
    quad_covered = covered[owner[:, None, None], 2 * quad_y[:, None, None] + offsets[:, None],
                           2 * quad_x[:, None, None] + offsets]  # Q x 2 x 2
    quad_window = window[owner]
    bary = _barycentrics(quad_window, qx + 0.5, qy + 0.5)  # Q x 2 x 2 x 3, window space
    weights = bary
    if perspective:
        weights = bary / w[owner][:, None, None, :]
        weights /= weights.sum(axis=-1, keepdims=True)
    # The four pixels' values of every varying at once. (einsum, not matmul: its sums are
    # the same per element whatever the batch, so coplanar draws get equal colours.)
    at_pixels = np.einsum("qijv,qvk->qijk", weights, corners[owner])
    depth = np.einsum("qijv,qv->qij", bary, quad_window[..., 2])
    quad = np.broadcast_to(np.arange(len(owner))[:, None, None], quad_covered.shape)
    fragment_quad = quad[quad_covered]
    values = at_pixels[quad_covered]
    ddx = (at_pixels[:, 0, 1] - at_pixels[:, 0, 0])[fragment_quad]  # along the first row
    ddy = (at_pixels[:, 1, 0] - at_pixels[:, 0, 0])[fragment_quad]  # along its first column
    other_ddx = (at_pixels[:, 1, 1] - at_pixels[:, 1, 0])[fragment_quad]
    other_ddy = (at_pixels[:, 1, 1] - at_pixels[:, 0, 1])[fragment_quad]
    if flags is None:
        fragment_covered = fragment_certain = np.ones(len(fragment_quad), dtype=bool)
    else:
        where = (owner[:, None, None], 2 * quad_y[:, None, None] + offsets[:, None],
                 2 * quad_x[:, None, None] + offsets)
        fragment_covered, fragment_certain = (grid[where][quad_covered] for grid in flags)
        none = np.zeros(0, dtype=int)
        tie_pixels = (none, none)
    fragment_x = np.broadcast_to(qx, quad_covered.shape)[quad_covered]
    fragment_y = np.broadcast_to(qy, quad_covered.shape)[quad_covered]
    fragment_depth = depth[quad_covered]
    fragment_owner = owner[fragment_quad]
    keep = fragment_depth <= 1.0  # beyond the far plane: dropped, as clipping would
    if not keep.all():
        (fragment_x, fragment_y, fragment_depth, fragment_owner, values, ddx, ddy, other_ddx,
         other_ddy, fragment_covered, fragment_certain) = (
            part[keep] for part in (fragment_x, fragment_y, fragment_depth, fragment_owner,
                                    values, ddx, ddy, other_ddx, other_ddy, fragment_covered,
                                    fragment_certain))
    ulps = np.where(gpu_clips, CLIPPED_INTERPOLATION_ULPS, INTERPOLATION_ULPS)
    trace.record("quads", primitive=primitive[owner], x=qx, y=qy, covered=quad_covered,
                 window=quad_window, w=w[owner], barycentric=bary, weights=weights,
                 values=at_pixels, depth=depth, clipped=gpu_clips[owner])
    return _Piece(fragment_x, fragment_y, fragment_depth, primitive[fragment_owner], values,
                  ddx, ddy, tie_pixels, ulps[fragment_owner], other_ddx, other_ddy,
                  fragment_covered, fragment_certain)


def _edge(a, b, px, py):
    """Twice the signed area of (a, b, p): positive when p is left of a->b (y up). a and b
    are (..., 2); px and py broadcast against their leading axes."""
    return (b[..., 0] - a[..., 0]) * (py - a[..., 1]) - (b[..., 1] - a[..., 1]) * (px - a[..., 0])


def _quad_boxes(fixed, size, scissor):
    """Per triangle, the pixels of its bounding box grown to whole 2 x 2 quads (quads start
    on even x and y), clipped to the scissor box's quads: (low, high), inclusive."""
    half = SUBPIXEL // 2
    low = np.floor((fixed.min(axis=1) - half) / SUBPIXEL).astype(int)
    high = np.ceil((fixed.max(axis=1) - half) / SUBPIXEL).astype(int)
    low = np.maximum(low, scissor[:2]) & ~1
    high = np.minimum(high, np.add(scissor[:2], scissor[2:]) - 1) | 1
    return low, high


def _per_triangle(values):
    """(T, ...) arrays as (T, 1, 1, ...) so they broadcast over T x h x w grids."""
    return values[:, None, None]


def _coverage(fixed, px, py):
    """Which pixel centres each triangle covers: inside all three edges, or exactly on an
    edge that the fill rule gives to it. Integer arithmetic, so ties are real ties. The
    edge function (bx - ax)(cy - ay) - (by - ay)(cx - ax) is a term of the row minus a term
    of the column, and for integers "> 0, or = 0 on an owned edge" is "> -owned": each edge
    is one comparison of the two terms, broadcast over the grid."""
    cx = px.astype(np.int64) * SUBPIXEL + SUBPIXEL // 2
    cy = py.astype(np.int64) * SUBPIXEL + SUBPIXEL // 2
    covered = None
    for i in range(3):
        a, b = _per_triangle(fixed[:, i]), _per_triangle(fixed[:, (i + 1) % 3])
        row_term = (b[..., 0] - a[..., 0]) * (cy - a[..., 1]) + owns_edge(a, b)
        column_term = (b[..., 1] - a[..., 1]) * (cx - a[..., 0])
        inside_edge = row_term > column_term
        covered = inside_edge if covered is None else covered & inside_edge
    return covered


def owns_edge(a, b):
    """The fill rule for the edge a->b of a counter-clockwise triangle in y-up window space.
    Going counter-clockwise, a left edge runs downwards, the upper horizontal edge runs right
    to left and the lower one left to right."""
    dx, dy = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    horizontal = (dx < 0) if HORIZONTAL_OWNED_IS_UPPER else (dx > 0)
    return np.where(dy == 0, horizontal, dy < 0)


def _snap_ties(window, fixed, px, py, inside):
    """Pixels whose coverage changes when a vertex coordinate that float32 could round to
    either neighbouring sub-pixel step is snapped to the other one: every such move at once,
    one moved copy of its triangle each."""
    ties = np.zeros(inside.shape, dtype=bool)
    scaled = window[..., :2] * SUBPIXEL
    doubt = SNAP_ULPS * FLOAT32_EPSILON * np.abs(scaled) + 1e-9
    triangle, vertex, axis = np.nonzero(np.abs(scaled - np.floor(scaled) - 0.5) < doubt)
    moved = fixed[triangle]
    moved[np.arange(len(triangle)), vertex, axis] += np.where(
        scaled[triangle, vertex, axis] > fixed[triangle, vertex, axis], 1, -1)
    still_ccw = _edge(moved[:, 0], moved[:, 1], moved[:, 2, 0], moved[:, 2, 1]) > 0
    moved, triangle = moved[still_ccw], triangle[still_ccw]
    if not len(triangle):
        return ties
    changed = _coverage(moved, px[triangle], py[triangle]) != inside[triangle]
    first = np.flatnonzero(np.r_[True, triangle[1:] != triangle[:-1]])  # sorted, as nonzero
    ties[triangle[first]] = np.logical_or.reduceat(changed, first, axis=0)  # gives them
    return ties


def _edge_band(fixed, px, py, band):
    """(grown, shrunk): pixel centres at least -`band` pixels inside every edge, and more
    than `band` inside every edge (signed distances from the snapped edges)."""
    cx = (px + 0.5) * SUBPIXEL
    cy = (py + 0.5) * SUBPIXEL
    grown = shrunk = None
    for i in range(3):
        a, b = _per_triangle(fixed[:, i]), _per_triangle(fixed[:, (i + 1) % 3])
        length = np.hypot(b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]) * SUBPIXEL
        distance = _edge(a, b, cx, cy) / length  # pixels, positive inside (counter-clockwise)
        grown = distance >= -band if grown is None else grown & (distance >= -band)
        shrunk = distance > band if shrunk is None else shrunk & (distance > band)
    return grown, shrunk


def _reaches_outside(window, size):
    """Per triangle: does a vertex lie outside the viewport (so the GPU clips it)?"""
    xy = window[..., :2]
    outside = (xy < -CLIP_SLACK_PIXELS) | (xy > np.add(size, CLIP_SLACK_PIXELS))
    return outside.any(axis=(1, 2))


def _near_edges(window, x, y):
    """Pixel centres within CLIPPED_EDGE_TIE_PIXELS of an edge of their triangle."""
    xy = window[..., :2]
    near = np.zeros(np.broadcast_shapes(x.shape, y.shape), dtype=bool)
    for i in range(3):
        a, b = _per_triangle(xy[:, i]), _per_triangle(xy[:, (i + 1) % 3])
        length = np.linalg.norm(b - a, axis=-1)
        near |= np.abs(_edge(a, b, x, y)) < CLIPPED_EDGE_TIE_PIXELS * length
    return near


def _barycentrics(window, x, y):
    a, b, c = (_per_triangle(window[:, k, :2]) for k in range(3))
    area = _edge(a, b, c[..., 0], c[..., 1])
    return np.stack([_edge(b, c, x, y), _edge(c, a, x, y), _edge(a, b, x, y)], axis=-1) / \
        area[..., None]


def _concatenate(pieces, layout: _Layout) -> Fragments:
    """The batches' fragments as one Fragments, each varying apart again."""
    if not pieces:
        pieces = [_Piece.empty(layout.width)]
    joined = [np.concatenate(parts) for parts in zip(*(piece.parts() for piece in pieces),
                                                     strict=True)]
    (x, y, depth, primitive, values, ddx, ddy, tie_x, tie_y, ulps, other_ddx, other_ddy,
     covered, certain) = joined
    return Fragments(x, y, depth, primitive, layout.split(values), layout.split(ddx),
                     layout.split(ddy), (tie_x, tie_y), ulps, layout.split(other_ddx),
                     layout.split(other_ddy), covered, certain,
                     (layout, values, ddx, ddy, other_ddx, other_ddy))
