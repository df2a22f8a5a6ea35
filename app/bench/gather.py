"""Bench item: the two ways to gather a texel's indirect light, on the same room, the same
texels and the same reflected radiosity: rays through Embree (what both bakers do:
radiosity.gather_rays and .indirect, 256 cosine rays a texel) and GPU hemicubes in
moderngl (lightmapper.h's way: app.lightmap.hemicube, at 64 and 32 pixels across).

Each gathers, at TEXELS texels drawn over the room (the lamp aside), the room bake's last
bounce: the texels' reflected radiosity rho H after the direct light and the bounces before
it (app.lightmap.baker.last_bounce). Measured for each: the time per texel (casting or
drawing included, the median of two runs interleaved) and the error of the gathered
irradiance against a reference of REFERENCE_RAYS cosine rays a texel, median and 90th
percentile; and the furnace: with B = 1 on every surface a texel that sees only fronts must
gather exactly H = 1.
"""

from __future__ import annotations

import time

import numpy as np

TEXELS = 512
REFERENCE_RAYS = 1 << 14
HEMICUBE_SIZES = (64, 32)
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def gather(renderer, options=None) -> dict:
    from app.lightmap import baker, hemicube, radiosity, room

    surfaces = room.surfaces(room.albedos())
    rectangles = [s.rectangle for s in surfaces]
    plan = room.layout(room.DEFAULT_RESOLUTION)
    receivers, where, texels = baker.texel_receivers(rectangles, plan)
    _, _, reflected = baker.last_bounce(rectangles, receivers, 3, baker.SHADOW_SAMPLES)
    lamp = [k for k, s in enumerate(surfaces) if s.material == "lamp"]
    lit = np.nonzero(~np.isin(receivers.owner, lamp))[0]
    chosen = np.sort(np.random.default_rng(17).choice(lit, TEXELS, replace=False))
    sample = radiosity.Receivers(receivers.position[chosen], receivers.normal[chosen],
                                 receivers.owner[chosen])
    tracer = radiosity.Tracer(rectangles)
    field, ones = radiosity.Field(texels, reflected), radiosity.Field(
        texels, np.ones_like(reflected))
    atlas = np.zeros((plan.size[1], plan.size[0], 3), np.float32)
    atlas[where] = reflected
    baker._fill_gutters(atlas, plan)
    white = np.ones_like(atlas)
    exact = radiosity.gather_rays(sample, tracer, REFERENCE_RAYS)
    reference = radiosity.indirect(exact, field) @ LUMINANCE
    open_sky = radiosity.indirect(exact, ones)[:, 0] > 1 - 1e-9  # sees only fronts
    measured = reference > 1e-6 * reference.max()  # not shut under a box

    def rays(values):
        return radiosity.indirect(radiosity.gather_rays(sample, tracer), values)

    gatherers = {"embree rays (256 a texel)": (rays, field, ones)}
    cubes = {size: hemicube.room_gatherer(renderer.gl.ctx, rectangles, plan, size)
             for size in HEMICUBE_SIZES}
    for size, cube in cubes.items():
        gatherers[f"GPU hemicubes ({size} px)"] = (
            lambda image, cube=cube: cube.gather(image, sample.position, sample.normal),
            atlas, white)
    seconds = {name: [] for name in gatherers}
    found = {}
    for _ in range(2):  # interleaved
        for name, (run, values, _) in gatherers.items():
            start = time.perf_counter()
            found[name] = run(values)
            seconds[name].append(time.perf_counter() - start)
    furnaces = {name: run(uniform) for name, (run, _, uniform) in gatherers.items()}
    for cube in cubes.values():
        cube.release()
    result = {"texels": TEXELS, "reference_rays": REFERENCE_RAYS,
              "open_texels": int(open_sky.sum()), "renderer": renderer.gl.renderer,
              "gatherers": {}}
    for name, irradiance in found.items():
        error = np.abs(irradiance @ LUMINANCE - reference)[measured] / reference[measured]
        furnace = furnaces[name]
        result["gatherers"][name] = {
            "ms_per_texel": float(np.median(seconds[name])) / TEXELS * 1000.0,
            "median": float(np.median(error)), "p90": float(np.percentile(error, 90)),
            "furnace_max": float(np.abs(furnace[open_sky, 0] - 1).max())}
    return result


def rows(result: dict) -> list[str]:
    found = []
    for name, figures in result["gatherers"].items():
        found.append(f"| indirect gather of the room's last bounce, {name} | time per texel; "
                     f"error against {result['reference_rays']:,} rays (median / p90); "
                     f"furnace: H = 1 where only fronts are seen | "
                     f"{figures['ms_per_texel']:.2f} ms; {figures['median']:.2%} / "
                     f"{figures['p90']:.2%}; furnace worst off 1: {figures['furnace_max']:.1e} "
                     f"({result['texels']} texels) |")
    return found
