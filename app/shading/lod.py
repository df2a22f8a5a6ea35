"""The LOD heat map: textureQueryLod(unit 0, coords).y as a colour, the level of detail the
hardware computes before it is clamped to the levels the texture has (GL 4.6 section
8.14.1). The GPU draws it with shaders/lod.frag (after fixed_function.vert, with its
choices); the reference computes lambda with app.cpu.sampling. The ramp and its range are
this module's values, the prelude's LOD_RAMP, LOD_LOW and LOD_HIGH; each side has its own
formula over them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.scene import Material, register_shading
from app.gpu.variants import constant
from app.shading import texture_environment
from app.shading.model import Model

# lod_colour's range: lambda from -1 (magnified twice) to 9 (a 512-texel footprint).
LOD_RANGE = (-1.0, 9.0)
LOD_RAMP = np.array([[0.10, 0.15, 0.60], [0.05, 0.65, 0.85], [0.35, 0.85, 0.25],
                     [0.98, 0.85, 0.15], [0.90, 0.30, 0.10], [0.55, 0.05, 0.35]])
DEFINES = "\n".join([constant("LOD_LOW", LOD_RANGE[0]), constant("LOD_HIGH", LOD_RANGE[1]),
                     constant("LOD_RAMP_SIZE", len(LOD_RAMP)), constant("LOD_RAMP", LOD_RAMP)])


@dataclass(frozen=True)
class LodHeatMap:
    """The LOD heat map's parameters: none (unit 0 is the texture whose lambda it shows)."""


def lod_colour(lod: np.ndarray) -> np.ndarray:
    """The heat map: lambda through a ramp of six colours over LOD_RANGE, linear between
    them."""
    position = np.clip((lod - LOD_RANGE[0]) / (LOD_RANGE[1] - LOD_RANGE[0]), 0.0, 1.0)
    scaled = position * (len(LOD_RAMP) - 1)
    low = np.minimum(np.floor(scaled).astype(int), len(LOD_RAMP) - 2)
    fraction = (scaled - low)[:, None]
    rgb = LOD_RAMP[low] * (1 - fraction) + LOD_RAMP[low + 1] * fraction
    return np.concatenate([rgb, np.ones((len(lod), 1))], axis=1)


# The numpy fragment stages below import the reference (app.cpu) when first called: a
# start-up that only draws on the GPU (texlab shot) never loads it.
def shade(material: Material, fragments, device, textures, frame):
    """textureQueryLod(unit 0, coords).y as a colour."""
    from app.cpu import sampling, trace

    unit = material.units[0]
    levels = textures.unit_levels(unit)
    footprint = fragments.footprint("coord0")
    trace.record("unit", unit=0, st=footprint.st, ddx=footprint.ddx, ddy=footprint.ddy,
                 error=None)
    lod = sampling.unclamped_lod(footprint, levels.size(0), unit.sampler, device.model)
    colour = lod_colour(lod)
    trace.record("lod colour", lod=lod, colour=colour, range=LOD_RANGE)
    return colour, np.zeros(len(fragments), dtype=bool)


def span(material: Material, fragments, device, textures, frame):
    """shade as ranges: the ramp's hull over [lambda_lo, lambda_hi] (lambda before the
    MIN_LOD / MAX_LOD clamp), at both ends and at each of the ramp's knots between."""
    from app.cpu import intervals
    from app.cpu.renderer import conformance_footprint
    from app.cpu.span import Span

    unit = material.units[0]
    levels = textures.unit_levels(unit)
    footprint = conformance_footprint(fragments, "coord0", device.precision)
    lod = intervals.lod_bounds(footprint, levels.size(0), unit.sampler, device.precision,
                               clamp=False)
    lam_lo, lam_hi = lod.lo, lod.hi
    result = Span(lod_colour(lam_lo)).hull(lod_colour(lam_hi))
    knots = np.linspace(*LOD_RANGE, len(LOD_RAMP))
    for knot in knots:
        inner = (lam_lo < knot) & (knot < lam_hi)
        if inner.any():
            result = result.hull(np.where(inner[:, None], lod_colour(np.full(len(inner), knot)),
                                          result.lo))
    slack = device.precision.shader_lsb / 255.0
    return Span(result.lo - slack, result.hi + slack)


# Drawn after the fixed-function vertex stage, so with its choices, arrays and varyings.
MODEL = Model(name="lod", programs=("fixed_function.vert", "lod.frag"), defines=DEFINES,
              choices=texture_environment.CHOICES,
              choice_values=texture_environment.choice_values,
              unit_columns=texture_environment.unit_columns,
              uniforms=texture_environment.uniforms, varyings=texture_environment.varyings,
              shade=shade, span=span)
register_shading(LodHeatMap, MODEL)
