"""Bench item: the baker's irradiance against an independent path tracer (Mitsuba 3).

The same rectangles go to Mitsuba as one-sided diffuse rectangles (albedo rho), the
emitters as area lights of radiance E / pi (radiosity E of a Lambertian emitter). At each
sampled texel sits a white Lambertian 2 mm square, lifted 0.1 mm off its surface, and a
radiance meter looks straight at it: the square sends L = H / pi, with the lamp sampled at
the square (next-event estimation; an irradiance meter would have to hit the lamp by chance,
measured 4x noisier). A path tracer with at most `bounces + 2` path vertices (the square is
one) gathers exactly the light the bake counts (direct, plus `bounces` reflections), so the
two compare texel by texel. Mitsuba (`pip install mitsuba`, the `reference` extra) is used only
here; without it the item says so and is skipped.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import numpy as np

from app.lightmap.radiosity import Rectangle

SAMPLES_PER_TEXEL = 1 << 12
TEXELS = 240  # sampled over the room's lit texels
METER_SIZE = 2e-3  # metres
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
TARGETS = {"median": 0.05, "p90": 0.15}  # |relative error| of the irradiance's luminance


def available() -> bool:
    try:
        import mitsuba  # noqa: F401
    except ImportError:
        return False
    return True


def _frame(origin, edge_u, edge_v, normal):
    """The transform taking Mitsuba's rectangle ([-1, 1]^2 at z = 0, facing +z) onto ours."""
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    origin, edge_u, edge_v = (np.asarray(a, dtype=np.float64) for a in (origin, edge_u, edge_v))
    matrix = np.eye(4)
    matrix[:3, 0], matrix[:3, 1], matrix[:3, 2] = edge_u / 2, edge_v / 2, normal
    matrix[:3, 3] = origin + (edge_u + edge_v) / 2
    return mi.ScalarTransform4f(matrix.tolist())


def reference_irradiance(rectangles: list[Rectangle], points: np.ndarray, normals: np.ndarray,
                         bounces: int, samples: int = SAMPLES_PER_TEXEL) -> np.ndarray:
    """Irradiance (N x 3) at each point of a scene of rectangles, path traced by Mitsuba 3."""
    shapes = {}
    for index, rect in enumerate(rectangles):
        shapes[f"rectangle{index:04d}"] = {
            "type": "rectangle", "to_world": _frame(rect.origin, rect.edge_u, rect.edge_v,
                                                    rect.normal),
            **_material(rect.albedo, rect.emission)}
    return _render_meters(shapes, points, normals, bounces, samples)


def _material(albedo, emission, texture: Path | None = None) -> dict:
    """Mitsuba's one-sided diffuse BSDF, and an area light of radiance E / pi where E > 0.
    With `texture` (a PNG of the albedo), the reflectance is that bitmap, its bytes taken as
    stored (raw: no sRGB decoding, as the bake reads them), bilinear."""
    reflectance = {"type": "rgb", "value": [float(a) for a in albedo]}
    if texture is not None:
        reflectance = {"type": "bitmap", "filename": str(texture), "raw": True,
                       "filter_type": "bilinear"}
    material = {"bsdf": {"type": "diffuse", "reflectance": reflectance}}
    if max(emission) > 0:
        material["emitter"] = {"type": "area", "radiance": {
            "type": "rgb", "value": [float(e) / np.pi for e in emission]}}
    return material


def _render_meters(shapes: dict, points, normals, bounces: int, samples: int) -> np.ndarray:
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    scene = {"type": "scene", "integrator": {"type": "path", "max_depth": bounces + 2},
             **shapes}
    result = np.zeros((len(points), 3))
    for index, (point, normal) in enumerate(zip(points, normals, strict=True)):  # a scene each
        helper = np.array([1.0, 0, 0]) if abs(normal[0]) < 0.9 else np.array([0, 1.0, 0])
        edge_u = np.cross(helper, normal)
        edge_u *= METER_SIZE / np.linalg.norm(edge_u)
        edge_v = np.cross(normal, edge_u)
        corner = point + normal * 1e-4 - (edge_u + edge_v) / 2
        scene["meter"] = {
            "type": "rectangle", "to_world": _frame(corner, edge_u, edge_v, normal),
            "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [1, 1, 1]}}}
        scene["sensor"] = {
            "type": "radiancemeter", "origin": (point + normal * 1e-3).tolist(),
            "direction": (-normal).tolist(),
            "film": {"type": "hdrfilm", "width": 1, "height": 1, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"}}
        loaded = mi.load_dict(scene)
        radiance = np.array(mi.render(loaded, spp=samples, seed=index)).ravel()[:3]
        result[index] = np.pi * radiance  # a white Lambertian square sends H / pi
    return result


def mesh_shapes(scene, folder: Path) -> dict:
    """A baker's Scene (triangles with albedo and emission) as Mitsuba PLY shapes, one per
    material, written to `folder` (flat normals: the baker's own). A material with a base
    colour texture goes with its UVs and the texture times its factor, so the path tracer
    bounces the same albedo per point as the bake."""
    import trimesh
    from PIL import Image

    shapes = {}
    textured = dict(scene.textured("texture")) if scene.material is not None else {}
    keys = np.concatenate([scene.albedo, scene.emission], axis=1)
    if textured:  # textured materials apart, by index
        index = np.where(np.isin(scene.material, list(textured)), scene.material, -1)
        keys = np.concatenate([keys, index[:, None]], axis=1)
    for number, key in enumerate(np.unique(keys, axis=0)):
        chosen = np.all(keys == key, axis=1)
        path = folder / f"part{number}.ply"
        material = textured.get(int(key[6])) if len(key) > 6 else None
        if material is None:
            part = trimesh.Trimesh(scene.positions, scene.faces[chosen], process=False)
            path.write_bytes(part.export(file_type="ply"))
            texture = None
        else:
            _write_ply_with_uv(path, scene.positions, scene.faces[chosen], scene.uv)
            texture = folder / f"part{number}.png"
            pixels = np.clip(material.texture / 255.0 * material.factor, 0, 1) * 255 + 0.5
            Image.fromarray(pixels.astype(np.uint8)).save(texture)
        shapes[f"part{number:03d}"] = {"type": "ply", "filename": str(path),
                                       "face_normals": True,
                                       **_material(key[:3], key[3:6], texture)}
    return shapes


def _write_ply_with_uv(path: Path, positions, faces, uv) -> None:
    """An ASCII PLY with u, v per vertex, v flipped: Mitsuba reads a PLY's (0, 0) at the
    texture's top-left, the bake's uv has v up."""
    lines = ["ply", "format ascii 1.0", f"element vertex {len(positions)}",
             "property float x", "property float y", "property float z",
             "property float u", "property float v", f"element face {len(faces)}",
             "property list uchar int vertex_indices", "end_header"]
    lines += [f"{x:.9g} {y:.9g} {z:.9g} {u:.9g} {1.0 - v:.9g}"
              for (x, y, z), (u, v) in zip(positions, uv, strict=True)]
    lines += [f"3 {a} {b} {c}" for a, b, c in faces]
    path.write_text("\n".join(lines) + "\n")


def relative_errors(baked: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """|baked - reference| / reference of the luminance, per texel."""
    ours, theirs = baked @ LUMINANCE, reference @ LUMINANCE
    return np.abs(ours - theirs) / np.maximum(theirs, 1e-12)


def _figures(errors: np.ndarray) -> dict:
    if len(errors) == 0:
        return {"texels": 0}
    return {"texels": int(len(errors)), "median": float(np.median(errors)),
            "p90": float(np.percentile(errors, 90)), "max": float(errors.max())}


def room(resolution: int = 16, bounces: int = 3, shadow_samples: int = 36) -> dict:
    """The default room: the bake's irradiance at TEXELS texels drawn evenly (a fixed seed)
    from every lit surface, against Mitsuba's, overall and for the boxes' faces."""
    from app.lightmap import baker
    from app.lightmap import room as room_scene

    surfaces = room_scene.surfaces(room_scene.albedos())
    rectangles = [s.rectangle for s in surfaces]
    receivers, _, texels = baker.texel_receivers(rectangles, room_scene.layout(resolution))
    start = time.perf_counter()
    baked = baker.light(rectangles, receivers, texels, bounces, shadow_samples)
    bake_s = time.perf_counter() - start
    lamp = [k for k, s in enumerate(surfaces) if s.material == "lamp"]
    lit = ~np.isin(receivers.owner, lamp) & (baked @ LUMINANCE > 0)
    rng = np.random.default_rng(17)
    chosen = np.sort(rng.choice(np.nonzero(lit)[0], TEXELS, replace=False))
    near = np.nonzero(lit & (_gap(rectangles, receivers) < CONTACT_M))[0]
    contacts = np.sort(rng.choice(near, min(CONTACT_TEXELS, len(near)), replace=False))
    start = time.perf_counter()
    reference = reference_irradiance(rectangles, receivers.position[chosen],
                                     receivers.normal[chosen], bounces)
    at_contacts = reference_irradiance(rectangles, receivers.position[contacts],
                                       receivers.normal[contacts], bounces)
    errors = relative_errors(baked[chosen], reference)
    on_box = np.array([surfaces[o].name.startswith("box") for o in receivers.owner[chosen]])
    return {"resolution": resolution, "bounces": bounces, "bake_s": round(bake_s, 2),
            "reference_s": round(time.perf_counter() - start, 2),
            "samples_per_texel": SAMPLES_PER_TEXEL, "all": _figures(errors),
            "boxes": _figures(errors[on_box]), "room": _figures(errors[~on_box]),
            "contacts": _figures(relative_errors(baked[contacts], at_contacts)),
            "targets": TARGETS}


CONTACT_M = 0.07  # texels this close to another surface: contacts and corners
CONTACT_TEXELS = 80


def _gap(rectangles: list[Rectangle], receivers) -> np.ndarray:
    """Each receiver's distance to the nearest rectangle other than its own."""
    gap = np.full(len(receivers.position), np.inf)
    for index, rect in enumerate(rectangles):
        origin, edge_u, edge_v = (np.asarray(a) for a in (rect.origin, rect.edge_u, rect.edge_v))
        local = receivers.position - origin
        s = np.clip(local @ edge_u / (edge_u @ edge_u), 0, 1)
        t = np.clip(local @ edge_v / (edge_v @ edge_v), 0, 1)
        nearest = origin + s[:, None] * edge_u + t[:, None] * edge_v
        distance = np.linalg.norm(receivers.position - nearest, axis=1)
        gap = np.where(receivers.owner == index, gap, np.minimum(gap, distance))
    return gap


def file_scene(resolution: int = 16, bounces: int = 3, checker_floor: bool = False) -> dict:
    """`texlab bake --scene` on the lit room from a file (app.tools.models.lit_room: its
    boxes and a ball; with `checker_floor`, its floor textured dark and light), against
    Mitsuba at TEXELS of its texels, which traces the same textured albedo."""
    from app.lightmap import scenebake
    from app.tools import models

    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "room.glb"
        path.write_bytes(models.lit_room(0, checker_floor=checker_floor).export(file_type="glb"))
        start = time.perf_counter()
        baked = scenebake.bake_scene(path, resolution, bounces)
        bake_s = time.perf_counter() - start
        scene = scenebake.read_scene(path)
        found = scenebake.texels(scene, baked.unwrapped)
        irradiance = baked.irradiance[found.rows, found.columns] / baked.exposure
        lit = np.nonzero((scene.emission[found.triangle].max(axis=1) <= 0)
                         & (irradiance @ LUMINANCE > 0))[0]
        chosen = np.sort(np.random.default_rng(17).choice(lit, TEXELS, replace=False))
        start = time.perf_counter()
        reference = _render_meters(mesh_shapes(scene, Path(folder)),
                                   found.receivers.position[chosen],
                                   found.receivers.normal[chosen], bounces, SAMPLES_PER_TEXEL)
    errors = relative_errors(irradiance[chosen], reference)
    return {"resolution": resolution, "bounces": bounces, "bake_s": round(bake_s, 2),
            "reference_s": round(time.perf_counter() - start, 2),
            "samples_per_texel": SAMPLES_PER_TEXEL, "all": _figures(errors),
            "targets": TARGETS}


def pathtrace(renderer=None, options=None) -> dict:
    if not available():
        return {"skipped": "Mitsuba 3 is not installed (pip install mitsuba)"}
    return {"room": room(), "file scene": file_scene(),
            "file scene, checker floor": file_scene(checker_floor=True)}


def rows(result: dict) -> list[str]:
    if "skipped" in result:
        return [f"| irradiance against a path tracer | skipped: {result['skipped']} | |"]
    found = []
    for name, figures in result.items():
        for part in ("all", "room", "boxes", "contacts"):
            if not figures.get(part, {}).get("texels"):
                continue
            f = figures[part]
            found.append(f"| irradiance against Mitsuba 3, {name} ({part}, {f['texels']} texels)"
                         f" | median / p90 target <= {TARGETS['median']:.0%} / "
                         f"{TARGETS['p90']:.0%} | {f['median']:.1%} / {f['p90']:.1%} "
                         f"(max {f['max']:.1%}) |")
    return found
