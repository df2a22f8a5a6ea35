"""A lightmapper for any scene (`texlab bake --scene FILE.glb`): emissive materials are the
lights, every other triangle gathers direct and bounced light into its own texels.

1. The scene: every node's triangles, placed by its transform, each with its material:
   albedo rho (the base colour factor, times its texture where it has one, read per texel:
   see 5) and emission E (the emissive factor, times its emissive texture, times
   `emission_scale`): one-sided, Lambertian, as the room.
2. A second UV set by xatlas: charts cut along creases, packed at `resolution` texels per
   metre with `padding` texels between charts (bilinear-safe).
3. Texels: every texel centre the charts cover is rasterised to its triangle and
   barycentrics (app.imaging.uvraster): a surface point and the triangle's normal.
4. Direct light with shadow rays: the exact form factor from each texel to each emitting
   triangle (as the room's), times the share of shadow rays to points spread over it that
   reach it (`shadow_samples` per texel in all).
5. Indirect light per texel over N bounces: GATHER_RAYS cosine rays per texel, cast once
   (radiosity.gather_rays); each bounce reads the reflected radiosity rho H of the last one
   where each ray hits, from the lightmap itself (bilinear, at the hit's uv2). rho is the
   texel's own: the base colour texture read at the texel's first-set UV (through the
   triangle the texel lies on), from the mipmap level whose texels are as large as the
   lightmap texel's footprint in the texture (a brick texture under 12 cm lightmap
   texels bounces its mean colour per texel, not one aliased brick or mortar sample).
6. Dilation into the gutters (each bounce's map too, so hits near a chart's edge read its
   own light), and seams stitched: where one edge of the mesh lies in two charts, the texels
   along both sides are pulled to their common mean (least squares over the bilinear
   weights, a few passes), so no lightmap seam shows where charts meet. Measured as the
   jump across seam edges against the jumps between neighbouring texels inside charts.

Why rays (Embree through embreex) and not GPU hemicubes as lightmapper.h does: `texlab
bench --only gather` gives both the room bake's last bounce at the same 512 texels
(app.lightmap.hemicube is the hemicube gatherer). On this machine's llvmpipe 64-pixel
hemicubes take 2.1 ms a texel, the rays 0.37 ms; the hemicubes are the more accurate
(0.14% median error against 16,384 rays, the rays 0.64%), far inside the bake's own error
against a path tracer (about 1%), and the rays do not depend on a rasteriser.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from app.errors import UsageError
from app.imaging.mipmap import float_chain
from app.imaging.uvraster import dilate, rasterise
from app.lightmap import radiosity

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
EXPOSURE_PERCENTILE = 98.0
PADDING = 2  # texels between charts
STITCH_PASSES = 8
SEAM_SAMPLES = 8  # points along each seam edge
INSET = 2e-3  # texel points moved this share towards their triangle's centre: a texel centre
# exactly on a chart's edge would sit in the neighbouring face's plane, whose rays then start
# inside it (measured: such texels got half their light)
SMOOTH = np.cos(np.radians(25.0))  # faces closer than this meet smoothly; sharper: a crease


@dataclass(frozen=True, eq=False)
class Material:
    """A glTF material as the bake reads it: base colour and emissive factors (RGB) and
    their textures (H x W x 3 bytes, row 0 on top; None: none; kept as bytes, a quarter of
    float32, and made float only while one is sampled). Texture values are taken as stored
    (/ 255), as the room's albedos are and as the lightmaps technique multiplies them."""

    factor: np.ndarray
    emissive: np.ndarray
    texture: np.ndarray | None = None
    emissive_texture: np.ndarray | None = None

    @property
    def mean_albedo(self) -> np.ndarray:
        mean = 1.0 if self.texture is None else self.texture.mean(axis=(0, 1)) / 255.0
        return np.clip(self.factor * mean, 0.0, 1.0)

    @property
    def mean_emission(self) -> np.ndarray:
        mean = (1.0 if self.emissive_texture is None
                else self.emissive_texture.mean(axis=(0, 1)) / 255.0)
        return np.maximum(self.emissive * mean, 0.0)


@dataclass(frozen=True)
class Scene:
    """Triangles with their materials: positions (V x 3), faces (T x 3), the mean albedo
    and emission per triangle (T x 3; what the untextured parts use, and the lightmaps
    technique's vertex colour), and for textures: the first UV set per vertex (V x 2, v
    up; zeros where a part has none), each triangle's material index and the materials."""

    positions: np.ndarray
    faces: np.ndarray
    albedo: np.ndarray
    emission: np.ndarray
    uv: np.ndarray | None = None
    material: np.ndarray | None = None
    materials: tuple[Material, ...] = ()

    def keep(self, chosen: np.ndarray) -> Scene:
        """The scene with only the triangles `chosen`."""
        return Scene(self.positions, self.faces[chosen], self.albedo[chosen],
                     self.emission[chosen], self.uv,
                     None if self.material is None else self.material[chosen], self.materials)

    def textured(self, which: str = "texture") -> list[tuple[int, Material]]:
        """The materials (index, material) with a base colour (or emissive) texture."""
        return [(k, m) for k, m in enumerate(self.materials) if getattr(m, which) is not None]

    @property
    def corners(self) -> np.ndarray:
        return self.positions[self.faces]

    @property
    def normals(self) -> np.ndarray:
        c = self.corners
        n = np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0])
        return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)

    @property
    def areas(self) -> np.ndarray:
        c = self.corners
        return 0.5 * np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1)


def read_scene(path: Path, emission_scale: float = 1.0) -> Scene:
    """The scene in a glTF / GLB (or any file trimesh reads), one line if it is broken."""
    import logging

    import trimesh

    from app import meshfile

    if not Path(path).is_file():
        raise UsageError(f"{path}: no such file")
    parts = meshfile.read_parts(Path(path))  # the one-line errors of --mesh
    if len(parts.faces) == 0:
        raise UsageError(f"{path}: has no triangles")
    if not np.isfinite(parts.positions).all():
        raise UsageError(f"{path}: has NaN or infinite vertices")
    logging.getLogger("trimesh").setLevel(logging.CRITICAL)
    loaded = trimesh.load(path, process=False, maintain_order=True)
    scene = loaded if isinstance(loaded, trimesh.Scene) else trimesh.Scene(loaded)
    positions, faces, albedo, emission, offset = [], [], [], [], 0
    uvs, material, materials = [], [], []
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        geometry = scene.geometry.get(name)
        if not isinstance(geometry, trimesh.Trimesh) or len(geometry.faces) == 0:
            continue
        vertices = np.asarray(geometry.vertices, np.float64)
        positions.append(vertices @ np.asarray(transform)[:3, :3].T + transform[:3, 3])
        faces.append(np.asarray(geometry.faces, np.int64) + offset)
        offset += len(vertices)
        found = _material(getattr(geometry.visual, "material", None), emission_scale)
        uv = getattr(geometry.visual, "uv", None)
        if uv is None or len(uv) != len(vertices):
            uv = np.zeros((len(vertices), 2))
            found = Material(found.mean_albedo, found.mean_emission)  # no UVs: the means
        uvs.append(np.asarray(uv, np.float64))
        material.append(np.full(len(geometry.faces), len(materials)))
        materials.append(found)
        albedo.append(np.tile(found.mean_albedo, (len(geometry.faces), 1)))
        emission.append(np.tile(found.mean_emission, (len(geometry.faces), 1)))
    result = Scene(np.concatenate(positions), np.concatenate(faces), np.concatenate(albedo),
                   np.concatenate(emission), np.concatenate(uvs), np.concatenate(material),
                   tuple(materials))
    result = result.keep(result.areas > 1e-12)
    if not (result.emission.max(axis=1) > 0).any():
        raise UsageError(f"{path}: no emissive material, so nothing lights the scene (give "
                         "a material an emissiveFactor)")
    return result


def _material(material, emission_scale: float = 1.0) -> Material:
    """A trimesh material as the bake's: base colour factor and texture, emissive factor
    (times `emission_scale`) and texture."""
    if material is None:
        return Material(np.full(3, 0.7), np.zeros(3))
    factor = getattr(material, "baseColorFactor", None)
    if factor is None:
        factor = getattr(material, "diffuse", None)
    rho = np.full(3, 0.7) if factor is None else np.asarray(factor, np.float64)[:3]
    if rho.max() > 1.0:
        rho = rho / 255.0
    texture = getattr(material, "baseColorTexture", None) or getattr(material, "image", None)
    emissive = getattr(material, "emissiveFactor", None)
    light = np.zeros(3) if emissive is None else np.asarray(emissive, np.float64)[:3]
    glow = getattr(material, "emissiveTexture", None)
    return Material(np.clip(rho, 0.0, 1.0), np.maximum(light, 0.0) * emission_scale,
                    _pixels(texture), _pixels(glow) if light.max() > 0 else None)


def _pixels(texture) -> np.ndarray | None:
    if texture is None or not hasattr(texture, "convert"):
        return None
    return np.asarray(texture.convert("RGB"), np.uint8)


def mip_levels(texture: np.ndarray) -> list[np.ndarray]:
    """The texture (bytes, or floats in 0..1) as floats and its box-filtered halvings down
    to one texel (app.imaging.mipmap's averages: every texel weighs in by its area)."""
    scale = np.float32(1 / 255.0) if texture.dtype == np.uint8 else np.float32(1.0)
    base = texture.astype(np.float32) * scale
    return [base, *float_chain(base)]


def sample_texture(texture: np.ndarray, uv: np.ndarray, footprint: np.ndarray) -> np.ndarray:
    """`texture` (row 0 on top) at uv (N x 2, v up), each point from the mipmap level whose
    texels are about as wide as its `footprint` (in level-0 texels), bilinear within it.
    glTF repeats textures by default: a coordinate outside 0..1 is taken modulo 1 (one
    inside stays, so a texel on the edge u = 1 of an unrepeated texture reads that edge),
    and the bilinear read clamps at the border instead of blending in the opposite edge."""
    levels = mip_levels(texture)
    level = np.clip(np.ceil(np.log2(np.maximum(footprint, 1.0))), 0, len(levels) - 1)
    inside = (uv >= 0.0) & (uv <= 1.0)
    uv = np.where(inside, uv, uv - np.floor(uv))
    result = np.zeros((len(uv), 3))
    for index in np.unique(level).astype(int):
        chosen = level == index
        result[chosen] = bilinear(levels[index], uv[chosen])
    return result


@dataclass(frozen=True)
class Unwrap:
    """xatlas's second UV set: uv (V2 x 2, 0..1, v up), faces into it (T x 3), the scene
    vertex of each uv vertex, and the atlas size (width, height)."""

    uv: np.ndarray
    faces: np.ndarray
    vertex: np.ndarray
    size: tuple[int, int]
    charts: int


def unwrap(scene: Scene, resolution: float, padding: int = PADDING) -> Unwrap:
    import xatlas

    atlas = xatlas.Atlas()
    atlas.add_mesh(scene.positions.astype(np.float32), scene.faces.astype(np.uint32))
    charts = xatlas.ChartOptions()
    charts.max_iterations = 1  # the first chart growth is good enough for light (4x faster)
    packing = xatlas.PackOptions()
    packing.padding, packing.texels_per_unit, packing.bilinear = padding, resolution, True
    atlas.generate(charts, packing)
    vertex, faces, uv = atlas[0]
    return Unwrap(uv.astype(np.float64), faces.astype(np.int64), vertex.astype(np.int64),
                  (int(atlas.width), int(atlas.height)), int(atlas.chart_count))


class SceneTracer(radiosity.TriangleTracer):
    def __init__(self, scene: Scene):
        super().__init__(scene.corners)
        self.normal = scene.normals

    def first_hit(self, origins, directions):
        """The triangle each ray first hits on its front (-1: none, or a back) and the
        hit's barycentrics (b1, b2)."""
        triangle, b1, b2 = self.intersect(origins, directions)
        facing = np.einsum("nc,nc->n", directions, self.normal[np.maximum(triangle, 0)]) < 0
        return np.where(facing & (triangle >= 0), triangle, -1).astype(np.int32), b1, b2


@dataclass(frozen=True, eq=False)
class LightmapField:
    """A lightmap (H x W x 3, row 0 on top) read at uv2 points: the radiosity cache each
    bounce gathers from. Its `sample` takes the hits as `at_uv2` stored them."""

    image: np.ndarray

    def sample(self, owner, u, v):
        return bilinear(self.image, np.stack([u, v], axis=1)).astype(np.float32)


def at_uv2(hits: radiosity.Hits, unwrapped: Unwrap) -> radiosity.Hits:
    """The gather hits with (s, t) replaced by the uv2 of each hit point (worked out once,
    read by every bounce)."""
    owner = hits.owner
    u, v = np.zeros(owner.shape, np.float32), np.zeros(owner.shape, np.float32)
    flat = [a.reshape(-1) for a in (owner, hits.s, hits.t, u, v)]
    for first in range(0, len(flat[0]), radiosity.RAY_CHUNK):
        part = slice(first, first + radiosity.RAY_CHUNK)
        triangle = np.maximum(flat[0][part], 0)
        b1, b2 = flat[1][part][:, None], flat[2][part][:, None]
        corners = unwrapped.uv[unwrapped.faces[triangle]].astype(np.float32)
        uv = corners[:, 0] * (1 - b1 - b2) + corners[:, 1] * b1 + corners[:, 2] * b2
        flat[3][part], flat[4][part] = uv[:, 0], uv[:, 1]
    return radiosity.Hits(owner, u, v)


def bilinear(image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """`image` (H x W x C, row 0 on top) at uv (v up), texel centres at (i + 1/2) / W,
    clamped at the border."""
    height, width = image.shape[:2]
    index, weight = _footprint(uv, width, height)
    flat = image.reshape(height * width, -1)
    return np.einsum("sk,skc->sc", weight.astype(flat.dtype), flat[index])


@dataclass(frozen=True)
class Texels:
    """The covered texels: where they lie in the atlas (rows, columns), their triangles,
    and as receivers (surface point and normal)."""

    rows: np.ndarray
    columns: np.ndarray
    triangle: np.ndarray
    receivers: radiosity.Receivers
    covered: np.ndarray
    weights: np.ndarray | None = None  # barycentrics (N x 3) of each texel's point


def texels(scene: Scene, unwrapped: Unwrap) -> Texels:
    coverage = rasterise(unwrapped.uv, unwrapped.faces, unwrapped.size)
    rows, columns = np.nonzero(coverage.covered)
    triangle = coverage.triangle[rows, columns]
    weights = coverage.barycentric[rows, columns] * (1 - INSET) + INSET / 3  # off the edges
    corners = scene.positions[unwrapped.vertex[unwrapped.faces[triangle]]]  # N x 3 x 3
    position = np.einsum("nk,nkc->nc", weights, corners)
    normal = scene.normals[triangle]
    return Texels(rows, columns, triangle, radiosity.Receivers(position, normal, triangle),
                  coverage.covered, weights)


def texel_albedo(scene: Scene, unwrapped: Unwrap, found: Texels) -> np.ndarray:
    """Each texel's own albedo (N x 3): its triangle's, or where the material has a base
    colour texture, the factor times the texture at the texel's first-set UV, filtered over
    the texel's footprint (sample_texture)."""
    albedo = scene.albedo[found.triangle].copy()
    if scene.material is None:
        return albedo
    for index, material in scene.textured("texture"):
        chosen = np.nonzero(scene.material[found.triangle] == index)[0]
        if len(chosen) == 0:
            continue
        triangle = found.triangle[chosen]
        uv0 = scene.uv[unwrapped.vertex[unwrapped.faces[triangle]]]  # n x 3 x 2
        uv = np.einsum("nk,nkc->nc", found.weights[chosen], uv0)
        footprint = _footprint_in_texture(uv0, unwrapped.uv[unwrapped.faces[triangle]],
                                          unwrapped.size, material.texture.shape[:2])
        value = sample_texture(material.texture, uv, footprint)
        albedo[chosen] = np.clip(material.factor * value, 0.0, 1.0)
    return albedo


def _footprint_in_texture(uv0, uv2, lightmap_size, texture_shape) -> np.ndarray:
    """How many texture texels one lightmap texel spans on each triangle (the longer side
    of its image under the affine map from uv2 to uv0)."""
    first = np.stack([uv0[:, 1] - uv0[:, 0], uv0[:, 2] - uv0[:, 0]], axis=2)  # n x 2 x 2
    second = np.stack([uv2[:, 1] - uv2[:, 0], uv2[:, 2] - uv2[:, 0]], axis=2)
    det = second[:, 0, 0] * second[:, 1, 1] - second[:, 0, 1] * second[:, 1, 0]
    ok = np.abs(det) > 1e-18
    inverse = np.stack([np.stack([second[:, 1, 1], -second[:, 0, 1]], 1),
                        np.stack([-second[:, 1, 0], second[:, 0, 0]], 1)], 1)
    inverse /= np.where(ok, det, 1.0)[:, None, None]
    jacobian = first @ inverse  # d uv0 / d uv2
    width, height = lightmap_size
    step_u = jacobian[:, :, 0] / width * np.array(texture_shape[::-1])
    step_v = jacobian[:, :, 1] / height * np.array(texture_shape[::-1])
    return np.where(ok, np.maximum(np.linalg.norm(step_u, axis=1),
                                   np.linalg.norm(step_v, axis=1)), 1.0)


def direct(scene: Scene, receivers: radiosity.Receivers, tracer, samples: int,
           progress=None) -> np.ndarray:
    """Irradiance from the emitting triangles: the exact form factor to each (Lambert's
    contour integral, clipped to the texel's front), times the share of shadow rays to
    points spread over it that get through: soft shadows, and right near contacts, where a
    few points on the emitter would miss the light close by. `samples` rays in all per
    texel, spread over the emitters (at least one each). Where an emitter's material has an
    emissive texture, each shadow ray carries the emission at its end point (the texture
    at that point's UV), and the factor weighs the mean of what the visible rays carry."""
    lights = np.nonzero(scene.emission.max(axis=1) > 0)[0]
    polygons = scene.corners[lights]
    per_light = max(1, samples // len(lights))
    a, b = radiosity.r2_points(per_light).T
    fold = (a + b) > 1  # a square's point folded into the triangle: even over its area
    a, b = np.where(fold, 1 - a, a), np.where(fold, 1 - b, b)
    origin = polygons[:, None, 0]
    points = (origin + a[None, :, None] * (polygons[:, None, 1] - origin)
              + b[None, :, None] * (polygons[:, None, 2] - origin))
    ends = points + scene.normals[lights][:, None] * radiosity.LIFT  # L x S x 3
    glow = _sampled_emission(scene, lights, np.stack([1 - a - b, a, b], axis=1))
    count = len(receivers.position)
    irradiance = np.zeros((count, 3))
    chunk = max(1, radiosity.RAY_CHUNK // (per_light * len(lights)))
    for first in range(0, count, chunk):
        rows = slice(first, first + chunk)
        factors = radiosity.point_to_polygon(receivers.position[rows], receivers.normal[rows],
                                             polygons)
        receiver, light = np.nonzero(factors > 0.0)
        starts = np.repeat(receivers.lifted[rows][receiver], per_light, axis=0)
        seen = tracer.visible(starts, ends[light].reshape(-1, 3))
        if glow is None:
            factors[receiver, light] *= seen.reshape(-1, per_light).mean(axis=1)
            irradiance[rows] = factors @ scene.emission[lights]
        else:  # textured emitters: what the visible rays carry, weighed by their kernel
            carried = _carried(receivers.position[rows][receiver],
                               receivers.normal[rows][receiver], points[light],
                               scene.normals[lights][light], seen.reshape(-1, per_light),
                               glow[light])
            part = np.zeros((len(factors), 3))
            np.add.at(part, receiver, factors[receiver, light][:, None] * carried)
            irradiance[rows] = part
        if progress is not None:
            progress(min(first + chunk, count), count)
    return irradiance


def _carried(position, normal, points, light_normal, seen, glow) -> np.ndarray:
    """Per receiver-emitter pair: sum w E / sum w over the shadow rays (w the point-to-point
    kernel cos cos / r^2, zero where blocked), so the exact factor times it is the
    irradiance from a non-uniform emitter (for a uniform, unblocked one, exactly E)."""
    ray = points - position[:, None]  # pairs x S x 3
    square = np.maximum(np.einsum("psc,psc->ps", ray, ray), 1e-18)
    weight = (np.maximum(np.einsum("psc,pc->ps", ray, normal), 0.0)
              * np.maximum(-np.einsum("psc,pc->ps", ray, light_normal), 0.0) / square ** 2)
    total = weight.sum(axis=1, keepdims=True)
    even = np.where(total > 0, weight / np.maximum(total, 1e-300), 1.0 / weight.shape[1])
    return np.einsum("ps,psc->pc", even * seen, glow)


def _sampled_emission(scene: Scene, lights: np.ndarray, weights: np.ndarray):
    """The emission (L x S x 3) at the shadow rays' end points (barycentrics `weights`, S x
    3, on each of the emitting triangles `lights`), or None where no emitter is textured:
    then every point of a triangle carries its emission."""
    textured = scene.textured("emissive_texture") if scene.material is not None else []
    if not any(np.isin(scene.material[lights], index).any() for index, _ in textured):
        return None
    glow = np.repeat(scene.emission[lights][:, None], len(weights), axis=1)
    for index, material in textured:
        chosen = np.nonzero(scene.material[lights] == index)[0]
        uv0 = scene.uv[scene.faces[lights[chosen]]]  # n x 3 x 2
        uv = np.einsum("sk,nkc->nsc", weights, uv0).reshape(-1, 2)
        height, width = material.emissive_texture.shape[:2]
        edges = (uv0[:, 1:] - uv0[:, :1]) * np.array([width, height])
        area = 0.5 * np.abs(edges[:, 0, 0] * edges[:, 1, 1] - edges[:, 0, 1] * edges[:, 1, 0])
        footprint = np.repeat(np.sqrt(area / len(weights)), len(weights))  # texels a point
        value = sample_texture(material.emissive_texture, uv, footprint)
        glow[chosen] = material.emissive * value.reshape(len(chosen), len(weights), 3)
    return glow


@dataclass(frozen=True)
class SceneBake:
    """The exposed irradiance atlas (H x W x 3 float32, row 0 on top), the unwrap it
    belongs to, and what made it (with the seam figures)."""

    irradiance: np.ndarray
    exposure: float
    unwrapped: Unwrap
    parameters: dict = field(default_factory=dict)


def bake_scene(path: Path, resolution: float = 8.0, bounces: int = 3,
               shadow_samples: int = 64, emission_scale: float = 1.0,
               progress=None) -> SceneBake:
    with radiosity.heap_kept():  # the bounces' temporaries reuse memory (see there)
        return _bake_scene(path, resolution, bounces, shadow_samples, emission_scale, progress)


def _bake_scene(path: Path, resolution: float, bounces: int, shadow_samples: int,
                emission_scale: float, progress) -> SceneBake:
    start = time.perf_counter()
    steps = _Stages(progress)
    scene = read_scene(path, emission_scale)
    steps("unwrap (xatlas)")
    unwrapped = unwrap(scene, resolution)
    steps("rasterise texels")
    found = texels(scene, unwrapped)
    tracer = SceneTracer(scene)
    steps("direct light")
    irradiance = direct(scene, found.receivers, tracer, shadow_samples)
    steps("gather rays")
    hits = at_uv2(radiosity.gather_rays(found.receivers, tracer), unwrapped) if bounces \
        else None
    light = irradiance
    albedo = texel_albedo(scene, unwrapped, found)
    for bounce in range(bounces):
        steps(f"bounce {bounce + 1} of {bounces}")
        reflected = _image(unwrapped, found, albedo * light).astype(np.float32)
        light = irradiance + radiosity.indirect(hits, LightmapField(reflected))
    steps("dilate and stitch seams")
    atlas = _image(unwrapped, found, light)
    seams = seam_samples(scene, unwrapped)
    before = seam_figures(atlas, found.covered, seams)
    atlas = stitch(atlas, seams)  # after the dilation: it moves gutter texels too
    after = seam_figures(atlas, found.covered, seams)
    lit = scene.emission[found.triangle].max(axis=1) <= 0
    lit = lit if lit.any() else ~lit  # everything glows: expose by all of it
    values = atlas[found.rows, found.columns]
    exposure = 1.0 / max(float(np.percentile(values[lit] @ LUMINANCE, EXPOSURE_PERCENTILE)),
                         1e-12)
    parameters = {"scene": str(path), "resolution": resolution, "bounces": bounces,
                  "shadow_samples": shadow_samples, "gather_rays": radiosity.GATHER_RAYS,
                  "emission_scale": emission_scale, "triangles": int(len(scene.faces)),
                  "charts": unwrapped.charts, "atlas": list(unwrapped.size),
                  "texels": int(len(found.rows)), "exposure": exposure,
                  "seams": {"edges": int(len(seams[0])), "before": before, "after": after},
                  "seconds": round(time.perf_counter() - start, 2)}
    return SceneBake((atlas * exposure).astype(np.float32), exposure, unwrapped, parameters)


class _Stages:
    """The bake's stages as progress steps (the estimate of the time left follows)."""

    def __init__(self, progress):
        self.progress = progress

    def __call__(self, name: str) -> None:
        if self.progress is not None:
            self.progress(name)


STAGES = 5  # the steps besides the bounces: unwrap, rasterise, direct, rays, seams


def _image(unwrapped: Unwrap, found: Texels, values: np.ndarray) -> np.ndarray:
    """Texel values into the atlas, dilated into the gutters (bilinear reads near a chart's
    edge then read its own light)."""
    width, height = unwrapped.size
    image = np.zeros((height, width, 3))
    image[found.rows, found.columns] = values
    return dilate(image, found.covered, PADDING + 1)


def seam_samples(scene: Scene, unwrapped: Unwrap):
    """Points along the mesh edges that lie in two charts, between faces that meet smoothly
    (at a crease the light itself jumps): their uv2 on either side (S x 2 each), SEAM_SAMPLES
    per edge."""
    faces = unwrapped.faces
    scene_vertex = unwrapped.vertex[faces]
    edges, sides, owners = [], [], []
    for k in range(3):
        a, b = scene_vertex[:, k], scene_vertex[:, (k + 1) % 3]
        ua, ub = faces[:, k], faces[:, (k + 1) % 3]
        swap = a > b
        edges.append(np.stack([np.where(swap, b, a), np.where(swap, a, b)], axis=1))
        sides.append(np.stack([np.where(swap, ub, ua), np.where(swap, ua, ub)], axis=1))
        owners.append(np.arange(len(faces)))
    edges, sides, owners = (np.concatenate(a) for a in (edges, sides, owners))
    order = np.lexsort((edges[:, 1], edges[:, 0]))
    edges, sides, owners = edges[order], sides[order], owners[order]
    same_edge = np.all(edges[1:] == edges[:-1], axis=1)
    uv, normals = unwrapped.uv, scene.normals
    first, second = sides[:-1][same_edge], sides[1:][same_edge]
    flat = np.sum(normals[owners[:-1][same_edge]] * normals[owners[1:][same_edge]], 1) > SMOOTH
    split = np.any(np.abs(uv[first] - uv[second]) > 1e-9, axis=(1, 2)) & flat
    first, second = first[split], second[split]
    t = ((np.arange(SEAM_SAMPLES) + 0.5) / SEAM_SAMPLES)[None, :, None]
    on_a = uv[first[:, 0]][:, None] * (1 - t) + uv[first[:, 1]][:, None] * t
    on_b = uv[second[:, 0]][:, None] * (1 - t) + uv[second[:, 1]][:, None] * t
    return on_a.reshape(-1, 2), on_b.reshape(-1, 2)


def seam_figures(atlas: np.ndarray, covered: np.ndarray, seams) -> dict:
    """Median luminance jump across seams (the two sides of the same points) and between
    neighbouring covered texels inside the charts, relative to the mean level."""
    luminance = atlas @ LUMINANCE
    level = max(float(luminance[covered].mean()), 1e-12)
    on_a, on_b = seams
    across = np.abs(bilinear(luminance[..., None], on_a) - bilinear(luminance[..., None], on_b))
    both = covered[:, 1:] & covered[:, :-1]
    inside = np.abs(np.diff(luminance, axis=1))[both]
    return {"seam_jump": float(np.median(across)) / level if len(across) else 0.0,
            "interior_jump": float(np.median(inside)) / level}


def stitch(atlas: np.ndarray, seams, passes: int = STITCH_PASSES) -> np.ndarray:
    """Pull both sides of every seam point to their mean: each pass spreads the difference
    over the four texels of each side's bilinear footprint (least squares: by weight over
    the sum of squared weights)."""
    result = atlas.copy()
    height, width = atlas.shape[:2]
    on_a, on_b = seams
    if len(on_a) == 0:
        return result
    footprints = [_footprint(uv, width, height) for uv in (on_a, on_b)]
    for _ in range(passes):
        values = [bilinear(result, uv) for uv in (on_a, on_b)]
        target = (values[0] + values[1]) / 2
        for (index, weight), value in zip(footprints, values, strict=True):
            scale = weight / np.maximum((weight ** 2).sum(axis=1, keepdims=True), 1e-12)
            change = (target - value)[:, None, :] * scale[..., None]  # S x 4 x 3
            flat = result.reshape(-1, 3)
            for c in range(3):
                flat[:, c] += np.bincount(index.ravel(), change[..., c].ravel(),
                                          minlength=len(flat)) / np.maximum(
                    np.bincount(index.ravel(), minlength=len(flat)), 1)
    return result


def _footprint(uv: np.ndarray, width: int, height: int):
    """The four texels (flat indices, S x 4) and bilinear weights (S x 4) of each point."""
    x = np.clip(uv[:, 0] * width - 0.5, 0, width - 1)
    y = np.clip((1.0 - uv[:, 1]) * height - 0.5, 0, height - 1)
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    x1, y1 = np.minimum(x0 + 1, width - 1), np.minimum(y0 + 1, height - 1)
    fx, fy = x - x0, y - y0
    index = np.stack([y0 * width + x0, y0 * width + x1, y1 * width + x0, y1 * width + x1], 1)
    weight = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy], 1)
    return index, weight


FILES = ("lightmap.png", "irradiance.npy", "uv2.npz", "lightmap.json")


def write(baked: SceneBake, folder: Path, force: bool) -> list[Path]:
    """The bake's files in `folder`: the 8-bit lightmap, float irradiance, the uv2 set
    (which the lightmaps technique draws the scene with) and the parameters."""
    import io

    from app.imaging.io import write_bytes, write_json, write_png

    folder.mkdir(parents=True, exist_ok=True)
    paths = [folder / name for name in FILES]
    rgb = np.floor(np.clip(baked.irradiance, 0, 1) * 255 + 0.5).astype(np.uint8)
    write_png(paths[0], np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], 2),
              force)
    buffer = io.BytesIO()
    np.save(buffer, baked.irradiance)
    write_bytes(paths[1], buffer.getvalue(), force)
    buffer = io.BytesIO()
    u = baked.unwrapped
    np.savez(buffer, uv=u.uv, faces=u.faces, vertex=u.vertex, size=np.array(u.size))
    write_bytes(paths[2], buffer.getvalue(), force)
    write_json(paths[3], baked.parameters, force)
    return paths


def default_folder(scene: Path) -> Path:
    """Where `texlab bake --scene FILE` writes by default and the lightmaps technique
    reads: FILE's folder, FILE-lightmap/."""
    return scene.with_name(f"{scene.stem}-lightmap")


def read_parameters(folder: Path) -> dict:
    return json.loads((folder / "lightmap.json").read_text())
