"""Diffuse global illumination for lightmaps: radiosity over rectangles, rays cast in numpy.

The scene is a list of rectangles (walls, boxes, the lamp), each Lambertian with an albedo
rho and an emitted radiosity E. Radiosity B (light leaving a surface, per unit area) obeys

    B_i = E_i + rho_i * sum_j F_ij B_j,

where the form factor F_ij is the share of the light leaving patch i that reaches patch j
(reciprocally: what patch i sees of j, cosine-weighted). The steps:

1. Patches: every rectangle cut into squares about `patch_size` wide.
2. Form factors patch to patch: from the receiving patch's centre to the whole emitting
   patch, by the exact point-to-polygon formula (Lambert): F = 1/(2 pi) sum over the
   polygon's edges of gamma_k (n . unit(R_k x R_k+1)), gamma_k the angle the edge subtends,
   R_k the vectors to the corners. It is exact for any distance, so adjacent patches at
   right angles (the room's corners) are right, and the form factors of a closed room sum
   to one. Times the visibility: does the segment between the two centres hit another
   rectangle?
3. Gathering: B = E, then `bounces` times B = E + rho (F B) (Jacobi iteration; each pass
   adds one more bounce of light).
4. The lightmap texels gather once more, from their own positions: irradiance
   H = sum_j F(texel -> patch j) V B_j. Towards emitters V is the share of `shadow_samples`
   rays that reach points spread over the emitter (soft shadows, the penumbra from the
   lamp's size); towards the other patches, the visibility of the texel's own patch
   (indirect light is smooth, and this keeps the bake to seconds).

Why rays in numpy and not hemicubes on the GPU: the room is a few dozen rectangles, so a
ray against all of them is a handful of vector operations, the answer does not depend on
the rasteriser, and there is no per-patch render and read-back, which on llvmpipe would cost
more than the whole bake.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

EPSILON = 1e-6
RAY_BATCH = 1 << 15  # rays tested against every rectangle at once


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


@dataclass(frozen=True)
class Patches:
    """Flat arrays over all patches: which rectangle, centre, corners (P x 4 x 3), normal,
    area, albedo and emission."""

    owner: np.ndarray
    centre: np.ndarray
    corners: np.ndarray
    normal: np.ndarray
    area: np.ndarray
    albedo: np.ndarray
    emission: np.ndarray


def make_patches(rectangles: list[Rectangle], patch_size: float) -> Patches:
    owner, centre, corners, normal, area, albedo, emission = [], [], [], [], [], [], []
    for index, rect in enumerate(rectangles):
        width, height = rect.size
        nu, nv = max(1, round(width / patch_size)), max(1, round(height / patch_size))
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
    return Patches(*(np.array(a, dtype=np.float64) if k else np.array(a)
                     for k, a in enumerate((owner, centre, corners, normal, area, albedo,
                                            emission))))


def point_to_polygon(points: np.ndarray, normals: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """The form factor from a differential area at each point (N x 3, normal N x 3) to each
    convex polygon (M x K x 3, counter-clockwise seen from its front), unoccluded: N x M.
    Lambert's contour formula; polygons behind the point's plane count only their part in
    front (here: the polygons of the room never straddle a receiver's plane but at shared
    edges, where the formula gives the right limit)."""
    vectors = polygons[None, :, :, :] - points[:, None, None, :]  # N x M x K x 3
    lengths = np.linalg.norm(vectors, axis=-1, keepdims=True)
    unit = vectors / np.maximum(lengths, EPSILON)
    following = np.roll(unit, -1, axis=2)
    cross = np.cross(unit, following)
    sine = np.linalg.norm(cross, axis=-1)
    cosine = np.clip(np.sum(unit * following, axis=-1), -1.0, 1.0)
    gamma = np.arctan2(sine, cosine)
    direction = cross / np.maximum(sine, EPSILON)[..., None]
    contribution = gamma * np.einsum("nmkc,nc->nmk", direction, normals)
    return np.maximum(-contribution.sum(axis=-1) / (2 * np.pi), 0.0)


def visible(starts: np.ndarray, ends: np.ndarray, rectangles: list[Rectangle],
            ignore_start: np.ndarray, ignore_end: np.ndarray) -> np.ndarray:
    """Whether each segment start -> end misses every rectangle but the two it joins."""
    origins = np.array([r.origin for r in rectangles])
    edges_u = np.array([r.edge_u for r in rectangles])
    edges_v = np.array([r.edge_v for r in rectangles])
    normals = np.cross(edges_u, edges_v)
    offsets = np.sum(origins * normals, axis=1)  # each plane: normal . x = offset
    result = np.ones(len(starts), dtype=bool)
    for first in range(0, len(starts), RAY_BATCH):
        batch = slice(first, first + RAY_BATCH)
        p, d = starts[batch], ends[batch] - starts[batch]
        along = d @ normals.T  # rays x rectangles
        with np.errstate(divide="ignore", invalid="ignore"):  # parallel: masked below
            t = (offsets[None, :] - p @ normals.T) / along
            hit_points = p[:, None, :] + t[..., None] * d[:, None, :]
            local = hit_points - origins[None]
            s = np.einsum("nrc,rc->nr", local, edges_u) / np.sum(edges_u ** 2, axis=1)
            q = np.einsum("nrc,rc->nr", local, edges_v) / np.sum(edges_v ** 2, axis=1)
        hit = ((np.abs(along) > EPSILON) & (t > 1e-4) & (t < 1 - 1e-4)
               & (s >= 0) & (s <= 1) & (q >= 0) & (q <= 1))
        rows = np.arange(len(p))
        hit[rows, ignore_start[batch]] = False
        hit[rows, ignore_end[batch]] = False
        result[batch] = ~hit.any(axis=1)
    return result


def patch_form_factors(patches: Patches, rectangles: list[Rectangle]) -> np.ndarray:
    """F (P x P): from each patch's centre to every patch, times visibility centre to
    centre. A patch sees nothing of its own rectangle (flat: cosines of zero)."""
    factors = point_to_polygon(patches.centre, patches.normal, patches.corners)
    same = patches.owner[:, None] == patches.owner[None, :]
    factors[same] = 0.0
    i, j = np.nonzero(factors > 0.0)
    lift = 1e-5
    starts = patches.centre[i] + patches.normal[i] * lift
    ends = patches.centre[j] + patches.normal[j] * lift
    seen = visible(starts, ends, rectangles, patches.owner[i], patches.owner[j])
    factors[i[~seen], j[~seen]] = 0.0
    return factors


def solve(patches: Patches, factors: np.ndarray, bounces: int) -> np.ndarray:
    """Radiosity per patch (P x 3) after `bounces` bounces of the emitted light."""
    radiosity = patches.emission.copy()
    for _ in range(bounces):
        radiosity = patches.emission + patches.albedo * (factors @ radiosity)
    return radiosity


@dataclass(frozen=True)
class Receivers:
    """Points that gather light (lightmap texel centres): position, normal, which rectangle
    they lie on, and their patch (for the visibility of indirect light)."""

    position: np.ndarray
    normal: np.ndarray
    owner: np.ndarray
    patch: np.ndarray


def gather(receivers: Receivers, patches: Patches, factors: np.ndarray, radiosity: np.ndarray,
           rectangles: list[Rectangle], shadow_samples: int, progress=None) -> np.ndarray:
    """Irradiance H (N x 3) at each receiver: sum_j F(receiver -> patch j) V B_j."""
    emitters = np.nonzero(patches.emission.max(axis=1) > 0.0)[0]
    others = np.setdiff1d(np.arange(len(patches.owner)), emitters)
    patch_visibility = factors > 0.0
    irradiance = np.zeros((len(receivers.position), 3))
    chunk = 256
    for first in range(0, len(receivers.position), chunk):
        rows = slice(first, first + chunk)
        position, normal = receivers.position[rows], receivers.normal[rows]
        to_others = point_to_polygon(position, normal, patches.corners[others])
        to_others *= receivers.owner[rows, None] != patches.owner[None, others]
        to_others *= patch_visibility[receivers.patch[rows]][:, others]
        irradiance[rows] = to_others @ radiosity[others]
        irradiance[rows] += _direct(position, normal, receivers.owner[rows], patches, emitters,
                                    radiosity, rectangles, shadow_samples)
        if progress is not None:
            progress(min(first + chunk, len(receivers.position)), len(receivers.position))
    return irradiance


def _direct(position, normal, owner, patches: Patches, emitters, radiosity, rectangles,
            samples: int) -> np.ndarray:
    """Light straight from the emitting patches, each visible in the share of `samples`
    shadow rays (a stratified grid over the patch) that reach it."""
    factors = point_to_polygon(position, normal, patches.corners[emitters])
    side = max(1, int(round(np.sqrt(samples))))
    grid = (np.arange(side) + 0.5) / side
    s, t = (a.ravel() for a in np.meshgrid(grid, grid))
    share = np.zeros_like(factors)
    lifted = position + normal * 1e-5
    for k, emitter in enumerate(emitters):
        quad = patches.corners[emitter]
        points = (quad[0] + s[:, None] * (quad[1] - quad[0]) + t[:, None] * (quad[3] - quad[0]))
        active = np.nonzero(factors[:, k] > 0.0)[0]
        if len(active) == 0:
            continue
        starts = np.repeat(lifted[active], len(points), axis=0)
        ends = np.tile(points, (len(active), 1))
        seen = visible(starts, ends, rectangles, np.repeat(owner[active], len(points)),
                       np.full(len(starts), patches.owner[emitter]))
        share[active, k] = seen.reshape(len(active), len(points)).mean(axis=1)
    return (factors * share) @ radiosity[emitters]
