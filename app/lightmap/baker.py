"""Baking the room's lightmaps: radiosity (app.lightmap.radiosity) gathered at every lightmap
texel, then exposed and written as the textures the `lightmaps` technique blends.

What a lightmap texel holds: the irradiance H arriving at that point of the surface, direct
from the lamp and bounced off every other surface, not the light leaving it. At run time the
surface texture supplies the albedo, texture x lightmap = rho H, which is the radiosity the
bake computed (less emission): the light is precomputed, the detail stays in the texture.

Two 8-bit maps: `room-lightmap.png` holds H clamped to 1, for GL_MODULATE; the classic
overbright recipe stores H / 2 (`room-lightmap-overbright.png`) and modulates with
GL_RGB_SCALE 2, so that light can brighten a texture up to twice. The exposure scales H so
that the brightest 2% of the room's texels (the lamp aside) reach 1.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from app.lightmap import bake_defaults, radiosity, room

PATCH_SIZE = 0.5  # metres: the room's grid
SHADOW_SAMPLES = bake_defaults.SHADOW_SAMPLES
FIRST_GATHER_RAYS = 64  # the first of the two texel gathers: its light is averaged again
EXPOSURE_PERCENTILE = 98.0
FILES = ("room-lightmap.png", "room-lightmap-overbright.png", "room-irradiance.npy",
         "room-lightmap.json")


@dataclass(frozen=True)
class Bake:
    """The exposed irradiance atlas (H x W x 3 float32, row 0 on top; unused texels 0) and
    what made it."""

    irradiance: np.ndarray
    exposure: float
    parameters: dict = field(default_factory=dict)

    def lightmap(self) -> np.ndarray:
        return _rgba8(self.irradiance)

    def overbright(self) -> np.ndarray:
        return _rgba8(self.irradiance / 2.0)


def bake(resolution: int = room.DEFAULT_RESOLUTION, bounces: int = bake_defaults.BOUNCES,
         shadow_samples: int = SHADOW_SAMPLES, progress=None) -> Bake:
    with radiosity.heap_kept():
        return _bake(resolution, bounces, shadow_samples, progress)


def _bake(resolution: int, bounces: int, shadow_samples: int, progress) -> Bake:
    start = time.perf_counter()
    surfaces = room.surfaces(room.albedos())
    rectangles = [s.rectangle for s in surfaces]
    plan = room.layout(resolution)
    receivers, where, texels = texel_receivers(rectangles, plan)
    irradiance = light(rectangles, receivers, texels, bounces, shadow_samples, progress)
    lamp = [k for k, s in enumerate(surfaces) if s.material == "lamp"]
    lit = ~np.isin(receivers.owner, lamp)
    luminance = irradiance[lit] @ np.array([0.2126, 0.7152, 0.0722])
    exposure = 1.0 / max(float(np.percentile(luminance, EXPOSURE_PERCENTILE)), 1e-9)
    exposed = irradiance * exposure
    exposed[~lit] = 1.0  # the lamp itself: full white in the lightmap
    atlas = np.zeros((plan.size[1], plan.size[0], 3), np.float32)
    atlas[where] = exposed
    _fill_gutters(atlas, plan)
    parameters = {"resolution": resolution, "bounces": bounces,
                  "shadow_samples": shadow_samples, "patch_size": PATCH_SIZE,
                  "gather_rays": radiosity.GATHER_RAYS,
                  "patches": int(sum(texels_of(r, PATCH_SIZE) for r in rectangles)),
                  "texels": int(len(receivers.owner)),
                  "atlas": list(plan.size), "exposure": exposure,
                  "seconds": round(time.perf_counter() - start, 2)}
    return Bake(atlas, exposure, parameters)


def texels_of(rect: radiosity.Rectangle, spacing: float) -> int:
    count_u, count_v = rect.counts(spacing)
    return count_u * count_v


def light(rectangles: list[radiosity.Rectangle], receivers: radiosity.Receivers,
          texels: radiosity.Grid, bounces: int, shadow_samples: int,
          progress=None) -> np.ndarray:
    """Irradiance at the texels (receivers on the grid `texels`) after `bounces` bounces.

    The patches carry all bounces but the last. A first gather reads their radiosity at
    the texels (FIRST_GATHER_RAYS of the rays); the last bounce is gathered from the texels'
    own reflected radiosity, rho H of that first gather, read between texel centres. So the
    light near contacts and corners, where radiosity changes within a patch, comes from the
    texels there, not from a patch's average."""
    irradiance, hits, reflected = last_bounce(rectangles, receivers, bounces, shadow_samples,
                                              progress)
    if reflected is None:
        return irradiance
    return irradiance + radiosity.indirect(hits, radiosity.Field(texels, reflected))


def last_bounce(rectangles: list[radiosity.Rectangle], receivers: radiosity.Receivers,
                bounces: int, shadow_samples: int, progress=None):
    """What the last gather reads: the direct irradiance at the texels, their gather rays'
    hits, and the texels' reflected radiosity rho H after all bounces but the last (None
    without bounces). Apart from `light`, so the bench can give the same input to another
    gatherer (app.bench.gather)."""
    tracer = radiosity.Tracer(rectangles)
    patches = radiosity.make_patches(rectangles, PATCH_SIZE)
    steps = _Steps(progress, 1 + (bounces > 0), len(receivers.owner))
    irradiance = radiosity.direct(receivers, patches, tracer, shadow_samples, steps.part())
    if bounces == 0:
        return irradiance, None, None
    hits = radiosity.gather_rays(receivers, tracer, progress=steps.part())
    first = irradiance
    if bounces > 1:
        factors = radiosity.patch_form_factors(patches, tracer)
        solved = radiosity.solve(patches, factors, bounces - 1)
        reflected = radiosity.Field(patches.grid, solved - patches.emission)
        first = first + radiosity.indirect(hits, reflected, FIRST_GATHER_RAYS)
    albedo = np.array([r.albedo for r in rectangles])[receivers.owner]
    return irradiance, hits, albedo * first


class _Steps:
    """One progress count over several passes over the texels, reported as texels done
    (each pass an equal share)."""

    def __init__(self, progress, passes: int, texels: int):
        self.progress, self.passes, self.texels, self.done = progress, passes, texels, 0

    def part(self):
        if self.progress is None:
            return None
        offset = self.done

        def report(done, count):
            self.done = offset + done
            self.progress(self.done // self.passes, self.texels)
        return report


def texel_receivers(rectangles, plan: room.Layout):
    """The centres of every rectangle's lightmap texels as receivers, where each lies in the
    atlas (row and column index arrays), and their grid (texels rectangle by rectangle)."""
    positions, normals, owners, rows, columns = [], [], [], [], []
    for index, rect in enumerate(rectangles):
        left, top, count_u, count_v = plan.blocks[index]
        j, i = np.mgrid[0:count_v, 0:count_u]
        s, t = (i + 0.5) / count_u, (j + 0.5) / count_v
        positions.append(rect.points(s.ravel(), t.ravel()))
        normals.append(np.tile(rect.normal, (s.size, 1)))
        owners.append(np.full(s.size, index))
        rows.append((top + count_v - 1 - j).ravel())  # t grows up, image rows down
        columns.append((left + i).ravel())
    receivers = radiosity.Receivers(np.concatenate(positions), np.concatenate(normals),
                                    np.concatenate(owners))
    grid = radiosity.Grid.of([(count_u, count_v) for _, _, count_u, count_v in plan.blocks])
    return receivers, (np.concatenate(rows), np.concatenate(columns)), grid


def _fill_gutters(atlas: np.ndarray, plan: room.Layout) -> None:
    """Each block's one-texel gutter repeats its edge texels (corners too)."""
    gutter = room.GUTTER
    for left, top, count_u, count_v in plan.blocks:
        block = atlas[top:top + count_v, left:left + count_u]
        atlas[top - gutter:top + count_v + gutter, left - gutter:left + count_u + gutter] = \
            np.pad(block, ((gutter, gutter), (gutter, gutter), (0, 0)), mode="edge")


def _rgba8(values: np.ndarray) -> np.ndarray:
    rgb = np.floor(np.clip(values, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], axis=2)
