"""Shader variants: one program per state, compiled from the same GLSL.

A shading model's choices (how many units, each unit's source, texture-environment mode and
COMBINE function, base format, the bump method, the alpha test, affine or perspective) are
declared by the prelude this module writes after `#version`, never in the shader files. A
specialised variant declares each choice as a constant of the state it draws, so the
compiler folds every branch on it and drops the code the state does not take: the frame
costs what its own formula costs. The generic variant declares the same names as uniforms
and serves frames that show many states at once (the blend-modes tables), where one program
is cheaper than a compile per cell. The formulas read the same names either way.

The prelude also defines the enumerations the shaders branch on (ENV_MODULATE, FN_DOT3_RGB,
WRAP_REPEAT, METHOD_PARALLAX, ...) from app.core.scene's tuples, so no ordinal is written twice.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.core.scene import (
    BASE_FORMATS,
    BUMP_METHODS,
    COMBINE_RGB_FUNCTIONS,
    COMBINE_SOURCES,
    MAX_TEXTURE_UNITS,
    PROCEDURAL_PATTERNS,
    RGB_OPERANDS,
    TEXENV_MODES,
    WRAP_MODES,
    Material,
)

# Where a unit's texel comes from: an image through its sampler, or a pattern computed per
# fragment (app.core.scene.ProceduralTexture).
TEXTURE_SOURCES = ("image", "procedural")

# GLSL name prefix -> the Python enumeration its values index.
ENUMERATIONS = (("ENV", TEXENV_MODES), ("FORMAT", BASE_FORMATS), ("FN", COMBINE_RGB_FUNCTIONS),
                ("SRC", COMBINE_SOURCES), ("OP", RGB_OPERANDS), ("WRAP", WRAP_MODES),
                ("PATTERN", PROCEDURAL_PATTERNS), ("METHOD", BUMP_METHODS),
                ("SOURCE", TEXTURE_SOURCES))

# Per-unit choices of the fixed-function programs (arrays over MAX_UNITS), with their GLSL
# types; the values come from app.gpu.renderer.unit_uniforms, under the same names.
UNIT_CHOICES = (("u_uv_set", "int"), ("u_source", "int"), ("u_pattern", "int"),
                ("u_wrap", "ivec2"), ("u_env_mode", "int"), ("u_base_format", "int"),
                ("u_combine_rgb", "int"), ("u_combine_alpha", "int"),
                ("u_rgb_sources", "ivec3"), ("u_rgb_operands", "ivec3"),
                ("u_alpha_sources", "ivec3"), ("u_alpha_operands", "ivec3"))
_FIXED_FUNCTION_CHOICES = (("u_unit_count", "int"), ("u_affine", "bool"),
                           ("u_alpha_tested", "bool"))
# Per-draw choices of each shading model (stem: (name, GLSL type)).
DRAW_CHOICES = {"fixed_function": _FIXED_FUNCTION_CHOICES, "lod": _FIXED_FUNCTION_CHOICES,
                "bump": (("u_method", "int"), ("u_show_normals", "bool"),
                         ("u_albedo_texture", "bool"))}


def enumeration_defines() -> str:
    """`#define ENV_REPLACE 0` ... for every enumeration, and MAX_UNITS."""
    lines = [f"#define MAX_UNITS {MAX_TEXTURE_UNITS}"]
    for prefix, values in ENUMERATIONS:
        lines += [f"#define {prefix}_{value.upper().replace('-', '_')} {index}"
                  for index, value in enumerate(values)]
    return "\n".join(lines)


def draw_choices(material: Material) -> tuple[tuple[str, object], ...]:
    """A material's per-draw choices (name, value), for the variant or its uniforms."""
    if material.shader == "bump":
        lighting = material.lighting
        return (("u_method", BUMP_METHODS.index(lighting.method)),
                ("u_show_normals", lighting.output == "normals"),
                ("u_albedo_texture", lighting.albedo_texture))
    return (("u_unit_count", len(material.units)),
            ("u_affine", material.interpolation == "affine"),
            ("u_alpha_tested", material.alpha_test is not None))


@dataclass(frozen=True)
class Variant:
    """A program: its stem and, for a specialised variant, the value of every choice
    ((name, GLSL type, value), arrays as lists per unit); values None: the generic one."""

    stem: str
    choices: tuple[tuple[str, str, object], ...] = ()
    generic: bool = True
    _hash: int = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # Every draw looks its program and vertex arrays up by variant: hash it once.
        object.__setattr__(self, "_hash", hash((self.stem, self.choices, self.generic)))

    def __hash__(self) -> int:
        return self._hash

    def prelude(self) -> str:
        lines = [enumeration_defines()]
        for name, glsl_type, value in self.choices:
            array = "[MAX_UNITS]" if name in _UNIT_NAMES else ""
            if self.generic:
                lines.append(f"uniform {glsl_type} {name}{array};")
            elif array:
                items = ", ".join(_literal(glsl_type, item) for item in value)
                lines.append(f"const {glsl_type} {name}{array} = {glsl_type}[]({items});")
            else:
                lines.append(f"const {glsl_type} {name} = {_literal(glsl_type, value)};")
        return "\n".join(lines)

    @property
    def label(self) -> str:
        return self.stem if self.generic else f"{self.stem} ({len(self.choices)} constants)"


_UNIT_NAMES = {name for name, _ in UNIT_CHOICES}


def generic(stem: str) -> Variant:
    """The variant whose choices are uniforms (stems without choices: just the defines)."""
    choices = DRAW_CHOICES.get(stem, ())
    if stem in ("fixed_function", "lod"):
        choices = (*choices, *UNIT_CHOICES)
    return Variant(stem, tuple((name, glsl_type, None) for name, glsl_type in choices))


def specialised(material: Material, columns: dict) -> Variant:
    """The variant of one material: every choice a constant. `columns` holds the per-unit
    uniform arrays (app.gpu.renderer.unit_columns) the unit choices are read from."""
    types = dict(DRAW_CHOICES[material.shader])
    choices = [(name, types[name], value) for name, value in draw_choices(material)]
    if material.shader != "bump":
        choices += [(name, glsl_type, tuple(_plain(v) for v in columns[name]))
                    for name, glsl_type in UNIT_CHOICES]
    return Variant(material.shader, tuple(choices), generic=False)


def _plain(value):
    return tuple(int(v) for v in value) if isinstance(value, (tuple, list)) else int(value)


def _literal(glsl_type: str, value) -> str:
    if glsl_type == "bool":
        return "true" if value else "false"
    if glsl_type == "int":
        return str(int(value))
    return f"{glsl_type}({', '.join(str(int(v)) for v in value)})"
