"""The fixed-function texture environment (GL 2.1 section 3.8.13, glTexEnv): every unit's
texel, then the primary colour through each unit's environment in turn. The GPU draws it
with shaders/fixed_function.vert and .frag (include/texenv.glsl); the reference with
app.cpu.texenv over app.cpu.sampling's texels. Its parameters are the units' own
(app.core.scene.TextureEnvironment holds nothing more)."""

from __future__ import annotations

import numpy as np

from app.core.scene import (
    BASE_FORMATS,
    COMBINE_RGB_FUNCTIONS,
    COMBINE_SOURCES,
    MAX_TEXTURE_UNITS,
    PROCEDURAL_PATTERNS,
    RGB_OPERANDS,
    RINGS_COUNT,
    RINGS_DARK,
    RINGS_LIGHT,
    TEXENV_MODES,
    WRAP_MODES,
    Combine,
    ImageTexture,
    Material,
    TextureEnvironment,
    TextureUnit,
    register_shading,
)
from app.gpu.variants import Choice, constant, enumeration
from app.shading.model import Model

# Where a unit's texel comes from: an image through its sampler, or a pattern computed per
# fragment (app.core.scene.ProceduralTexture).
TEXTURE_SOURCES = ("image", "procedural")
# What texlab draws where the GL tables leave the result undefined (DECAL of an ALPHA,
# LUMINANCE, LUMINANCE_ALPHA or INTENSITY texture): magenta stripes, squares of
# UNDEFINED_CELL pixels alternating in window coordinates.
UNDEFINED_CELL = 4
UNDEFINED_LIGHT = (1.0, 0.0, 1.0, 1.0)
UNDEFINED_DARK = (0.25, 0.0, 0.25, 1.0)

# Per-unit choices (arrays over MAX_UNITS) with their GLSL types; the values come from
# unit_uniforms, under the same names. lod draws with the same vertex stage and choices.
UNIT_CHOICES = tuple(Choice(name, glsl_type, per_unit=True) for name, glsl_type in (
    ("u_uv_set", "int"), ("u_source", "int"), ("u_pattern", "int"), ("u_wrap", "ivec2"),
    ("u_env_mode", "int"), ("u_base_format", "int"), ("u_combine_rgb", "int"),
    ("u_combine_alpha", "int"), ("u_rgb_sources", "ivec3"), ("u_rgb_operands", "ivec3"),
    ("u_alpha_sources", "ivec3"), ("u_alpha_operands", "ivec3")))
CHOICES = (Choice("u_unit_count", "int"), Choice("u_affine", "bool"),
           Choice("u_alpha_tested", "bool"), *UNIT_CHOICES)
DEFINES = "\n".join([*enumeration("SOURCE", TEXTURE_SOURCES),
                     constant("UNDEFINED_CELL", UNDEFINED_CELL),
                     constant("UNDEFINED_LIGHT", UNDEFINED_LIGHT),
                     constant("UNDEFINED_DARK", UNDEFINED_DARK),
                     constant("RINGS_COUNT", RINGS_COUNT), constant("RINGS_DARK", RINGS_DARK),
                     constant("RINGS_LIGHT", RINGS_LIGHT)])


def choice_values(material: Material) -> tuple[tuple[str, object], ...]:
    """The per-draw choices (name, value), for the variant or its uniforms."""
    return (("u_unit_count", len(material.units)),
            ("u_affine", material.interpolation == "affine"),
            ("u_alpha_tested", material.alpha_test is not None))


# -- uniforms --------------------------------------------------------------------------------

def unit_uniforms(unit: TextureUnit) -> dict:
    """The fixed_function shader's per-unit uniforms for one texture unit."""
    texture, sampler = unit.texture, unit.sampler
    image = isinstance(texture, ImageTexture)
    return {
        "u_uv_transform": unit.uv_transform,
        "u_uv_skew": unit.uv_skew,
        "u_uv_set": unit.uv_set,
        "u_source": TEXTURE_SOURCES.index("image" if image else "procedural"),
        "u_pattern": 0 if image else PROCEDURAL_PATTERNS.index(texture.pattern),
        "u_wrap": (WRAP_MODES.index(sampler.wrap_s), WRAP_MODES.index(sampler.wrap_t)),
        "u_border": sampler.border_color,
        "u_env_mode": TEXENV_MODES.index(unit.env.mode),
        "u_base_format": BASE_FORMATS.index(texture.base_format if image else "RGBA"),
        "u_env_color": unit.env.color,
        **combine_uniforms(unit.env.combine),
    }


def combine_uniforms(combine: Combine) -> dict:
    """GL_COMBINE's state as the fixed_function shader's per-unit uniforms (enum indices)."""
    def sources(args):
        return tuple(COMBINE_SOURCES.index(arg.source) for arg in args)

    def operands(args):
        return tuple(RGB_OPERANDS.index(arg.operand) for arg in args)

    return {"u_combine_rgb": COMBINE_RGB_FUNCTIONS.index(combine.rgb),
            "u_combine_alpha": COMBINE_RGB_FUNCTIONS.index(combine.alpha),
            "u_rgb_sources": sources(combine.rgb_args),
            "u_rgb_operands": operands(combine.rgb_args),
            "u_alpha_sources": sources(combine.alpha_args),
            "u_alpha_operands": operands(combine.alpha_args),
            "u_combine_scale": (combine.rgb_scale, combine.alpha_scale)}


_UNUSED_UNIT = {"u_uv_transform": (1.0, 1.0, 0.0, 0.0), "u_uv_skew": (0.0, 0.0),
                "u_uv_set": 0, "u_source": 0,
                "u_pattern": 0, "u_wrap": (0, 0), "u_border": (0.0, 0.0, 0.0, 0.0),
                "u_env_mode": 0, "u_base_format": BASE_FORMATS.index("RGBA"),
                "u_env_color": (0.0, 0.0, 0.0, 0.0), **combine_uniforms(Combine())}


def unit_columns(units: tuple[TextureUnit, ...]) -> tuple[tuple[str, list], ...]:
    """The per-unit uniform arrays for a material's units (unused units padded)."""
    rows = [unit_uniforms(unit) for unit in units]
    rows += [_UNUSED_UNIT] * (MAX_TEXTURE_UNITS - len(units))
    return tuple((name, [row[name] for row in rows]) for name in _UNUSED_UNIT)


_NO_UNIFORMS: dict = {}


def uniforms(frame, draw) -> dict:
    """Nothing beyond the units' arrays (and the alpha test, which app.gpu sets)."""
    return _NO_UNIFORMS


def varyings(frame, draw) -> dict[str, np.ndarray]:
    """The vertex stage's own output: the primary colour (each unit's coordinates are the
    renderer's)."""
    return {"color": draw.mesh.colors.astype(np.float64)}


# -- the fragment stage in numpy ---------------------------------------------------------------
# The numpy fragment stages below import the reference (app.cpu) when first called: a
# start-up that only draws on the GPU (texlab shot) never loads it.

def shade(material: Material, fragments, device, textures, frame):
    """The fixed-function fragment stage: every unit's texel first (a COMBINE stage may read
    any unit), then the primary colour through each unit's environment in turn."""
    from app.cpu import sampling, trace

    primary = np.clip(fragments.values["color"], 0.0, 1.0)
    ties = np.zeros(len(fragments), dtype=bool)
    texels, formats = [], []
    for index, unit in enumerate(material.units):
        footprint = fragments.footprint(f"coord{index}")
        trace.record("unit", unit=index, st=footprint.st, ddx=footprint.ddx,
                     ddy=footprint.ddy, error=footprint.error)
        if isinstance(unit.texture, ImageTexture):
            texel, unit_ties = sampling.sample_image(textures.unit_levels(unit), unit.sampler,
                                                     footprint, device.model,
                                                     device.max_anisotropy)
            formats.append(unit.texture.base_format)
        else:
            texel, unit_ties = sampling.sample_procedural(unit.texture, unit.sampler,
                                                          footprint.st, footprint.error)
            formats.append("RGBA")
        texels.append(texel)
        ties |= unit_ties
    colour, undefined = _environments(material, primary, texels, formats, len(fragments))
    colour = np.clip(colour, 0.0, 1.0)
    colour[undefined] = undefined_pattern(fragments.x[undefined], fragments.y[undefined])
    trace.record("fixed function", primary=primary, colour=colour, undefined=undefined)
    return colour, ties


def _environments(material: Material, primary, texels, formats, count: int):
    """The primary colour through each unit's environment in turn (colours or Spans), and
    where the tables leave the result undefined."""
    from app.cpu import texenv

    colour, undefined = primary, np.zeros(count, dtype=bool)
    for index, unit in enumerate(material.units):
        colour, stage_undefined = texenv.apply(unit.env, index, colour, primary, texels,
                                               formats)
        undefined |= stage_undefined
    return colour, undefined


def undefined_pattern(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """texlab's magenta stripes at window pixels (x, y) (shaders/fixed_function.frag draws
    them from the same constants)."""
    light = ((x // UNDEFINED_CELL + y // UNDEFINED_CELL) % 2 == 0)[:, None]
    return np.where(light, UNDEFINED_LIGHT, UNDEFINED_DARK)


def span(material: Material, fragments, device, textures, frame):
    """shade as ranges: each unit's texel a Span (app.cpu.intervals), the primary colour
    within its interpolation error, the environment's formulas on Spans."""
    from app.cpu import intervals, sampling
    from app.cpu.renderer import conformance_footprint, varying_error
    from app.cpu.span import Span

    precision = device.precision
    colour = fragments.values["color"]
    slack = varying_error(fragments, "color", precision)
    primary = Span(np.clip(colour - slack, 0.0, 1.0), np.clip(colour + slack, 0.0, 1.0))
    texels, formats = [], []
    for index, unit in enumerate(material.units):
        footprint = conformance_footprint(fragments, f"coord{index}", precision)
        if isinstance(unit.texture, ImageTexture):
            levels = textures.unit_levels(unit)
            # no level at the base: incomplete whatever lambda is (sample_span says so)
            base = levels.size(0) if levels.base_defined else (1, 1)
            lod = (intervals.lod_bounds(footprint, base, unit.sampler, precision)
                   if intervals.needs_lod(unit.sampler, footprint) else None)
            anisotropy = min(unit.sampler.max_anisotropy, device.max_anisotropy)
            texels.append(intervals.sample_span(levels, unit.sampler, footprint, lod, precision,
                                                anisotropy))
            formats.append(unit.texture.base_format)
        else:
            texels.append(intervals.procedural_span(
                lambda coords, unit=unit: sampling.procedural_at(unit.texture, unit.sampler,
                                                                 coords), footprint.st,
                footprint.error, precision))
            formats.append("RGBA")
    result, undefined = _environments(material, primary, texels, formats, len(fragments))
    result = np.clip(Span.of(result), 0.0, 1.0)
    if undefined.any():
        result[undefined] = undefined_pattern(fragments.x[undefined], fragments.y[undefined])
    return result


MODEL = Model(name="fixed_function", programs=("fixed_function.vert", "fixed_function.frag"),
              defines=DEFINES, choices=CHOICES, choice_values=choice_values,
              unit_columns=unit_columns, uniforms=uniforms, varyings=varyings, shade=shade,
              span=span)
register_shading(TextureEnvironment, MODEL)
