"""Diffuse global illumination for lightmaps: radiosity over rectangles, rays cast by Embree.

The scene is a list of rectangles (walls, boxes, the lamp), each one-sided and Lambertian,
with an albedo rho and an emitted radiosity E on its front (the side its normal points to);
its back is black. Radiosity B (light leaving a surface, per unit area) obeys

    B_i = E_i + rho_i * sum_j F_ij B_j,

where the form factor F_ij is the share of what patch i sees of patch j, cosine-weighted.
The steps:

1. Patches: every rectangle cut into squares about `patch_size` wide.
2. Form factors patch to patch: from the receiving patch's centre to the emitting patch by
   the exact point-to-polygon formula (Lambert's contour integral), after clipping the
   polygon to the half-space in front of the receiver: only what lies above the receiver's
   horizon sends it light, and only a polygon's front does. Times the visibility: the share
   of `VISIBILITY_RAYS` rays between points spread over both patches that nothing blocks.
3. Gathering, B = E + rho F B, once per bounce (Jacobi iteration).
4. The texels gather at their own positions. Direct light: the exact factor to each
   emitting patch times the share of `shadow_samples` rays to points spread over it that
   reach it (soft shadows, the penumbra from the lamp's size). Indirect light: a final
   gather of `GATHER_RAYS` cosine-distributed rays per texel, each reading the reflected
   radiosity B - E where it hits, interpolated bilinearly between the samples of the hit
   rectangle (`Field`). With a cosine-weighted distribution the irradiance is simply the
   mean of what the rays find: H = integral of (B / pi) cos(theta) d omega = mean B(hit).
   Every texel casts its own rays, so indirect shadows are soft and follow the occluder,
   not a patch grid, and a closed box seen from outside shows nothing of its inside (a ray
   stops at its first hit, and backs send nothing).

The rays go through Embree (embreex): single precision, so origins are lifted `LIFT` off
their surface and shadow rays stop short of their end by as much. The rays use one fixed
quasi-random pattern (the R2 sequence), the same for every texel: the bake is deterministic
and free of per-texel noise; a step of 1 / GATHER_RAYS of the indirect light at most where
an edge crosses one ray.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import sys
from dataclasses import dataclass
from functools import cached_property

import numpy as np

EPSILON = 1e-9
LIFT = 1e-4  # metres: ray origins off their surface (Embree works in float32)
VISIBILITY_RAYS = 16  # per pair of patches
GATHER_RAYS = 256  # per texel, for indirect light
RAY_CHUNK = 1 << 16  # rays per Embree call and numpy pass: arrays that stay in cache
SAMPLE_CHUNK = 1 << 15  # hits per numpy pass (a million at once measured 3x slower)
FACTOR_CHUNK = 1 << 15  # point-polygon pairs per numpy pass


_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3  # glibc's mallopt
_KEPT = (1 << 30, 64 << 20, 32 << 20)  # trim above 1 GiB, grow by 64 MiB, map above 32 MiB
# Afterwards: where glibc's own sliding thresholds end in a process that has freed large
# blocks (map above 32 MiB, trim above twice that), the default top pad. Setting them by
# hand stops the sliding, so going back to the initial 128 KiB would map (and fault) every
# later allocation above it afresh.
_AFTER = (64 << 20, 128 << 10, 32 << 20)


@contextlib.contextmanager
def heap_kept():
    """While baking, glibc keeps freed memory for the next allocation instead of returning
    it to the system. The bakes work in chunks whose numpy temporaries are megabytes each:
    glibc maps the first ones afresh and unmaps them when freed, trims its heap, and every
    first touch of a fresh page is a page fault; measured here, touching 84 MB of fresh
    pages took 1.4 s and the room's bake made 144,000 faults (21,000 with the heap kept;
    3.7 s of CPU time down to 2.9 s, the irradiance bit for bit the same). Afterwards the
    thresholds go to where glibc's own would have slid (_AFTER) and the heap is trimmed.
    Elsewhere than glibc this does nothing."""
    libc = _glibc()
    if libc is None:
        yield
        return
    for option, value in zip((_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD), _KEPT,
                             strict=True):
        libc.mallopt(option, value)
    try:
        yield
    finally:
        for option, value in zip((_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD),
                                 _AFTER, strict=True):
            libc.mallopt(option, value)
        libc.malloc_trim(0)


def _glibc():
    if not sys.platform.startswith("linux"):
        return None
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
    except OSError:
        return None
    if not (hasattr(libc, "mallopt") and hasattr(libc, "malloc_trim")
            and hasattr(libc, "gnu_get_libc_version")):
        return None
    return libc


@dataclass(frozen=True)
class Rectangle:
    """origin + s * edge_u + t * edge_v for s, t in [0, 1]; the normal is
    unit(edge_u x edge_v), the side light leaves from. `albedo` and `emission` are RGB."""

    origin: tuple[float, float, float]
    edge_u: tuple[float, float, float]
    edge_v: tuple[float, float, float]
    albedo: tuple[float, float, float] = (0.7, 0.7, 0.7)
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def normal(self) -> np.ndarray:
        n = np.cross(self.edge_u, self.edge_v)
        return n / np.linalg.norm(n)

    @property
    def size(self) -> tuple[float, float]:
        return float(np.linalg.norm(self.edge_u)), float(np.linalg.norm(self.edge_v))

    def points(self, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        return (np.asarray(self.origin) + s[..., None] * np.asarray(self.edge_u)
                + t[..., None] * np.asarray(self.edge_v))

    def counts(self, spacing: float) -> tuple[int, int]:
        """Samples along u and v for squares about `spacing` wide."""
        width, height = self.size
        return max(1, round(width / spacing)), max(1, round(height / spacing))


@dataclass(frozen=True)
class Grid:
    """Regular samples on every rectangle, (i + 1/2) / n along each edge, stored rectangle
    by rectangle, row by row (t outer, s inner): the first index and counts of each."""

    first: np.ndarray
    count_u: np.ndarray
    count_v: np.ndarray

    @classmethod
    def of(cls, counts: list[tuple[int, int]]) -> Grid:
        count_u, count_v = (np.array(c, dtype=np.int64) for c in zip(*counts, strict=True))
        first = np.concatenate([[0], np.cumsum(count_u * count_v)[:-1]])
        return cls(first, count_u, count_v)

    @property
    def size(self) -> int:
        return int((self.count_u * self.count_v).sum())


@dataclass(frozen=True, eq=False)
class Field:
    """Values (N x 3) on a grid, read anywhere on a rectangle by bilinear interpolation
    between sample centres (clamped to the outermost half sample): radiosity that varies
    smoothly across a surface instead of in steps."""

    grid: Grid
    values: np.ndarray

    def sample(self, owner: np.ndarray, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """The values (float32) at (s, t) on rectangles `owner`."""
        count_u, count_v = self._counts[0][owner], self._counts[1][owner]
        x = self._position(s, count_u)
        y = self._position(t, count_v)
        x0, y0 = x.astype(np.int32), y.astype(np.int32)
        fx, fy = (x - x0)[:, None], (y - y0)[:, None]
        row = count_u.astype(np.int32)
        step_x = (x0 + 1 < row).view(np.int8).astype(np.int32)  # 0 on the last: clamped
        step_y = (y0 + 1 < count_v).view(np.int8).astype(np.int32) * row
        corner = self._counts[2][owner] + y0 * row + x0
        low = self._lerp(corner, step_x, fx)
        high = self._lerp(corner + step_y, step_x, fx)
        return (low + (high - low) * fy)[:, :3]

    @staticmethod
    def _position(s: np.ndarray, count: np.ndarray) -> np.ndarray:
        """Continuous sample index of s in 0..1, clamped to the outer sample centres."""
        x = s.astype(np.float32) * count - np.float32(0.5)
        np.maximum(x, np.float32(0.0), out=x)
        return np.minimum(x, count - np.float32(1.0), out=x)

    @cached_property
    def _counts(self):
        return (self.grid.count_u.astype(np.float32), self.grid.count_v.astype(np.float32),
                self.grid.first.astype(np.int32))

    def _lerp(self, corner, step, weight):
        packed = self._packed
        left = packed.take(corner).view(np.float32).reshape(-1, 4)
        right = packed.take(corner + step).view(np.float32).reshape(-1, 4)
        return left + (right - left) * weight

    @cached_property
    def _packed(self) -> np.ndarray:
        """RGB plus a zero as float32, one 16-byte item per sample: a gather of one value
        per corner instead of three."""
        rgbx = np.zeros((len(self.values), 4), np.float32)
        rgbx[:, :3] = self.values
        return rgbx.view(np.complex128).ravel()


@dataclass(frozen=True)
class Patches:
    """Flat arrays over all patches (in `grid` order): which rectangle, centre, corners
    (P x 4 x 3), normal, area, albedo and emission."""

    owner: np.ndarray
    centre: np.ndarray
    corners: np.ndarray
    normal: np.ndarray
    area: np.ndarray
    albedo: np.ndarray
    emission: np.ndarray
    grid: Grid


def make_patches(rectangles: list[Rectangle], patch_size: float) -> Patches:
    owner, centre, corners, normal, area, albedo, emission = [], [], [], [], [], [], []
    counts = [rect.counts(patch_size) for rect in rectangles]
    for index, (rect, (nu, nv)) in enumerate(zip(rectangles, counts, strict=True)):
        width, height = rect.size
        for j in range(nv):
            for i in range(nu):
                s0, s1, t0, t1 = i / nu, (i + 1) / nu, j / nv, (j + 1) / nv
                quad = rect.points(np.array([s0, s1, s1, s0]), np.array([t0, t0, t1, t1]))
                owner.append(index)
                corners.append(quad)
                centre.append(quad.mean(axis=0))
                normal.append(rect.normal)
                area.append(width * height / (nu * nv))
                albedo.append(rect.albedo)
                emission.append(rect.emission)
    arrays = [np.array(owner)] + [np.array(a, dtype=np.float64) for a in
                                  (centre, corners, normal, area, albedo, emission)]
    return Patches(*arrays, Grid.of(counts))


def clip_to_front(points: np.ndarray, normals: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Each polygon (M x K x 3) clipped to the half-space in front of each point's plane
    (N points): N x M x 2K x 3 vertices, as R_k = vertex - point. Sutherland-Hodgman with
    fixed slots: edge k gives its start (if in front) and its crossing (if it crosses);
    empty slots repeat the previous vertex, a zero-length edge that adds nothing to the
    contour integral. A polygon wholly behind collapses to one point."""
    vectors = polygons[None, :, :, :] - points[:, None, None, :]  # N x M x K x 3
    height = np.einsum("nmkc,nc->nmk", vectors, normals)
    following_vectors = np.roll(vectors, -1, axis=2)
    following_height = np.roll(height, -1, axis=2)
    inside = height > 0.0
    crosses = inside != (following_height > 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        share = np.where(crosses, height / (height - following_height), 0.0)
    crossing = vectors + share[..., None] * (following_vectors - vectors)
    crossing -= np.einsum("nmk,nc->nmkc", np.einsum("nmkc,nc->nmk", crossing, normals),
                          normals)  # exactly on the plane
    slots = np.stack([vectors, crossing], axis=3).reshape(*vectors.shape[:2], -1, 3)
    filled = np.stack([inside, crosses], axis=3).reshape(*vectors.shape[:2], -1)
    index = np.where(filled, np.arange(filled.shape[-1]), -1)
    last = np.maximum.accumulate(index, axis=-1)
    wrap = last[..., -1:]  # slots before the first filled one repeat the last (a cycle)
    last = np.where(last < 0, wrap, last)
    last = np.maximum(last, 0)  # nothing in front: all slots the same point, F = 0
    return np.take_along_axis(slots, last[..., None], axis=2)


def point_to_polygon(points: np.ndarray, normals: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """The form factor from a differential area at each point (N x 3, normal N x 3) to each
    planar convex polygon (M x K x 3, counter-clockwise seen from its front), unoccluded:
    N x M. Lambert's contour formula F = -1/(2 pi) sum_k gamma_k n . unit(R_k x R_k+1),
    gamma_k the angle edge k subtends, over the polygon clipped to the point's front
    half-space; zero where the point sees the polygon's back (one-sided surfaces)."""
    rows = max(1, FACTOR_CHUNK // max(1, len(polygons)))
    return np.concatenate([_point_to_polygon(points[k:k + rows], normals[k:k + rows], polygons)
                           for k in range(0, len(points), rows)] or [np.zeros((0, len(polygons)))])


def _point_to_polygon(points, normals, polygons):
    sides = polygons[:, 1] - polygons[:, 0], polygons[:, 2] - polygons[:, 0]
    polygon_normals = np.cross(*sides)
    towards_point = points[:, None, :] - polygons[None, :, 0, :]
    faces_point = np.einsum("nmc,mc->nm", towards_point, polygon_normals) > EPSILON
    vectors = clip_to_front(points, normals, polygons)
    lengths = np.linalg.norm(vectors, axis=-1, keepdims=True)
    unit = vectors / np.maximum(lengths, EPSILON)
    following = np.roll(unit, -1, axis=2)
    cross = np.cross(unit, following)
    sine = np.linalg.norm(cross, axis=-1)
    cosine = np.clip(np.sum(unit * following, axis=-1), -1.0, 1.0)
    gamma = np.arctan2(sine, cosine)
    direction = cross / np.maximum(sine, EPSILON)[..., None]
    contribution = gamma * np.einsum("nmkc,nc->nmk", direction, normals)
    factors = np.maximum(-contribution.sum(axis=-1) / (2 * np.pi), 0.0)
    return np.where(faces_point, factors, 0.0)


class TriangleTracer:
    """Rays against triangles (T x 3 x 3) through Embree."""

    def __init__(self, triangles: np.ndarray):
        from embreex import mesh_construction, rtcore_scene

        self.scene = rtcore_scene.EmbreeScene()
        mesh_construction.TriangleMesh(self.scene, np.ascontiguousarray(triangles, np.float32))

    def visible(self, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """Whether each segment start -> end (both already lifted off their surfaces) is
        free of every triangle."""
        result = np.ones(len(starts), dtype=bool)
        for first in range(0, len(starts), RAY_CHUNK):
            part = slice(first, first + RAY_CHUNK)
            direction = ends[part] - starts[part]
            length = np.linalg.norm(direction, axis=1)
            unit = direction / np.maximum(length, EPSILON)[:, None]
            blocked = self.scene.run(starts[part].astype(np.float32), unit.astype(np.float32),
                                     dists=np.maximum(length - LIFT, 0.0).astype(np.float32),
                                     query="OCCLUDED")
            result[part] = blocked < 0
        return result

    def intersect(self, origins: np.ndarray, directions: np.ndarray):
        """The triangle each ray hits first (-1: none) and Embree's barycentrics (b1, b2)
        of the hit: point = (1 - b1 - b2) P0 + b1 P1 + b2 P2."""
        hit = self.scene.run(np.asarray(origins, np.float32), np.asarray(directions, np.float32),
                             output=1)
        return hit["primID"], hit["u"], hit["v"]


class Tracer(TriangleTracer):
    """Rays against the rectangles (two triangles each)."""

    def __init__(self, rectangles: list[Rectangle]):
        self.rectangles = rectangles
        origin = np.array([r.origin for r in rectangles])
        edge_u = np.array([r.edge_u for r in rectangles])
        edge_v = np.array([r.edge_v for r in rectangles])
        self.normal = np.array([r.normal for r in rectangles])
        corners = np.stack([origin, origin + edge_u, origin + edge_u + edge_v,
                            origin + edge_v], axis=1)
        super().__init__(np.concatenate([corners[:, [0, 1, 2]], corners[:, [0, 2, 3]]]))

    def first_hit(self, origins: np.ndarray, directions: np.ndarray):
        """The rectangle each ray hits first on its front (-1: none, or its back) and where
        on it (s, t). Each rectangle is triangles (0, 1, 2) and (0, 2, 3) of its corners
        (0: origin, 1: + edge_u, 3: + edge_v), so Embree's barycentrics (b1, b2) are
        s = b1 + b2, t = b2 on the first and s = b1, t = b1 + b2 on the second."""
        primitive, b1, b2 = self.intersect(origins, directions)
        count = len(self.rectangles)
        owner = np.where(primitive >= 0, primitive % count, -1)
        second = primitive >= count
        s = np.where(second, b1, b1 + b2)
        t = np.where(second, b1 + b2, b2)
        facing = np.einsum("nc,nc->n", directions, self.normal[np.maximum(owner, 0)]) < 0.0
        return np.where(facing, owner, -1).astype(np.int32), s, t


def r2_points(count: int) -> np.ndarray:
    """`count` points of the R2 quasi-random sequence in the unit square (Roberts 2018:
    steps of 1/phi2 and 1/phi2^2, phi2 the plastic number): even spread, no lattice lines."""
    phi2 = 1.32471795724474602596
    k = np.arange(count)[:, None]
    return (0.5 + k * np.array([1 / phi2, 1 / phi2 ** 2])) % 1.0


def cosine_directions(count: int) -> np.ndarray:
    """Directions (count x 3, z up) distributed as cos(theta) / pi over the hemisphere:
    points spread over the unit disk (concentric map), lifted onto the hemisphere
    (Malley's method)."""
    a, b = (2.0 * r2_points(count) - 1.0).T
    square = np.abs(a) > np.abs(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = np.where(square, a, b)
        angle = np.where(square, np.pi / 4 * b / a, np.pi / 2 - np.pi / 4 * a / b)
    angle = np.nan_to_num(angle)
    x, y = radius * np.cos(angle), radius * np.sin(angle)
    return np.stack([x, y, np.sqrt(np.maximum(0.0, 1.0 - x * x - y * y))], axis=1)


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to each normal and to each other."""
    helper = np.where(np.abs(normals[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    tangent = np.cross(helper, normals)
    tangent /= np.linalg.norm(tangent, axis=1, keepdims=True)
    return tangent, np.cross(normals, tangent)


def _spread(quad: np.ndarray, st: np.ndarray) -> np.ndarray:
    """Points at (s, t) over each quad (Q x 4 x 3, corners counter-clockwise): Q x S x 3."""
    s, t = st[:, 0], st[:, 1]
    return (quad[:, None, 0] + s[None, :, None] * (quad[:, None, 1] - quad[:, None, 0])
            + t[None, :, None] * (quad[:, None, 3] - quad[:, None, 0]))


def patch_form_factors(patches: Patches, tracer: Tracer,
                       samples: int = VISIBILITY_RAYS) -> np.ndarray:
    """F (P x P): from each patch's centre to every patch (front half-space, front faces),
    times the share of `samples` rays between the two patches that get through.

    Ray k of the pair (i, j) runs from point k of the pattern on i to point samples - 1 - k
    on j, so the rays of (j, i) are those of (i, j) reversed: each pair of patches is cast
    once (i < j) and its visibility serves both factors."""
    factors = point_to_polygon(patches.centre, patches.normal, patches.corners)
    factors[patches.owner[:, None] == patches.owner[None, :]] = 0.0  # flat: sees nothing
    seen_either = factors > 0.0
    i, j = np.nonzero(np.triu(seen_either | seen_either.T, 1))
    spread = r2_points(samples)
    lift = patches.normal[:, None] * LIFT
    starts = (_spread(patches.corners, spread) + lift)[i]  # per patch once, then gathered
    ends = (_spread(patches.corners, spread[::-1]) + lift)[j]
    seen = tracer.visible(starts.reshape(-1, 3), ends.reshape(-1, 3))
    share = seen.reshape(len(i), samples).mean(axis=1)
    factors[i, j] *= share
    factors[j, i] *= share
    return factors


def solve(patches: Patches, factors: np.ndarray, bounces: int) -> np.ndarray:
    """Radiosity per patch (P x 3) after `bounces` bounces of the emitted light."""
    radiosity = patches.emission.copy()
    for _ in range(bounces):
        radiosity = patches.emission + patches.albedo * (factors @ radiosity)
    return radiosity


@dataclass(frozen=True)
class Receivers:
    """Points that gather light (lightmap texel centres): position, normal, and which
    rectangle they lie on."""

    position: np.ndarray
    normal: np.ndarray
    owner: np.ndarray

    @cached_property
    def lifted(self) -> np.ndarray:
        return self.position + self.normal * LIFT


def direct(receivers: Receivers, patches: Patches, tracer: Tracer, samples: int,
           progress=None) -> np.ndarray:
    """Irradiance (N x 3) straight from the emitting patches: the exact factor to each,
    times the share of `samples` shadow rays (spread over the patch) that reach it."""
    emitters = np.nonzero(patches.emission.max(axis=1) > 0.0)[0]
    irradiance = np.zeros((len(receivers.position), 3))
    targets = (_spread(patches.corners[emitters], r2_points(samples))
               + patches.normal[emitters, None] * LIFT)  # E x samples x 3, made once
    chunk = max(1, RAY_CHUNK // max(1, samples * len(emitters)))
    for first in range(0, len(receivers.position), chunk):
        rows = slice(first, first + chunk)
        factors = point_to_polygon(receivers.position[rows], receivers.normal[rows],
                                   patches.corners[emitters])
        receiver, k = np.nonzero(factors > 0.0)
        ends = targets[k]
        starts = np.repeat(receivers.lifted[rows][receiver], samples, axis=0)
        seen = tracer.visible(starts, ends.reshape(-1, 3)).reshape(len(k), samples)
        factors[receiver, k] *= seen.mean(axis=1)
        irradiance[rows] = factors @ patches.emission[emitters]
        if progress is not None:
            progress(min(first + chunk, len(receivers.position)), len(receivers.position))
    return irradiance


@dataclass(frozen=True)
class Hits:
    """Where each receiver's gather rays first hit a front (N x rays): rectangle (-1:
    nothing, or a back) and (s, t) on it. Cast once, read for every pass."""

    owner: np.ndarray
    s: np.ndarray
    t: np.ndarray


def gather_rays(receivers: Receivers, tracer: Tracer, rays: int = GATHER_RAYS,
                progress=None) -> Hits:
    """`rays` cosine-distributed rays from each receiver, the same pattern in each one's
    tangent frame."""
    local = cosine_directions(rays)
    frames = np.stack([*tangent_frames(receivers.normal), receivers.normal], axis=1)  # N x 3 x 3
    origins_all = receivers.lifted.astype(np.float32)
    count = len(receivers.position)
    owner = np.empty((count, rays), np.int32)
    s, t = np.empty((count, rays), np.float32), np.empty((count, rays), np.float32)
    chunk = max(1, RAY_CHUNK // rays)
    for first in range(0, count, chunk):
        rows = slice(first, first + chunk)
        directions = (local @ frames[rows]).astype(np.float32)  # n x rays x 3: x t + y b + z n
        origins = np.repeat(origins_all[rows], rays, axis=0)
        found = tracer.first_hit(origins, directions.reshape(-1, 3))
        for target, values in zip((owner, s, t), found, strict=True):
            target[rows] = values.reshape(-1, rays)
        if progress is not None:
            progress(min(first + chunk, count), count)
    return Hits(owner, s, t)


def indirect(hits: Hits, reflected: Field, rays: int | None = None) -> np.ndarray:
    """Irradiance (N x 3) from light that has bounced: the mean, over the first `rays`
    gather rays of each receiver (all by default; a prefix of the R2 pattern is itself an
    even spread), of the reflected radiosity B - E (a Field) where each ray hits."""
    rays = rays or hits.owner.shape[1]
    count = len(hits.owner)
    irradiance = np.zeros((count, 3))
    chunk = max(1, SAMPLE_CHUNK // rays)
    for first in range(0, count, chunk):
        owner = hits.owner[first:first + chunk, :rays].ravel()
        front = owner >= 0
        found = np.zeros((len(owner), 3), np.float32)
        found[front] = reflected.sample(owner[front],
                                        hits.s[first:first + chunk, :rays].ravel()[front],
                                        hits.t[first:first + chunk, :rays].ravel()[front])
        irradiance[first:first + chunk] = found.reshape(-1, rays, 3).mean(axis=1)
    return irradiance
