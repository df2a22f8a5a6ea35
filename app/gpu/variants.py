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
WRAP_REPEAT, ...) from app.core.scene's tuples, and each model's own constants (METHOD_PARALLAX,
the LOD heat map's ramp, ...) from its module's Python values, so no value is written twice.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from app.core.scene import (
    BASE_FORMATS,
    COMBINE_RGB_FUNCTIONS,
    COMBINE_SOURCES,
    MAX_TEXTURE_UNITS,
    PROCEDURAL_PATTERNS,
    RGB_OPERANDS,
    TEXENV_MODES,
    WRAP_MODES,
    Material,
    ShadingModel,
)

# GLSL name prefix -> the Python enumeration its values index (every program's prelude; a
# shading model adds its own in its `defines`).
ENUMERATIONS = (("ENV", TEXENV_MODES), ("FORMAT", BASE_FORMATS), ("FN", COMBINE_RGB_FUNCTIONS),
                ("SRC", COMBINE_SOURCES), ("OP", RGB_OPERANDS), ("WRAP", WRAP_MODES),
                ("PATTERN", PROCEDURAL_PATTERNS))


@dataclass(frozen=True)
class Choice:
    """One choice of a shading model's programs, by its GLSL name and type: a constant in a
    specialised variant, a uniform in the generic one; `per_unit`: an array over the units."""

    name: str
    glsl_type: str
    per_unit: bool = False


def enumeration(prefix: str, values: tuple[str, ...]) -> list[str]:
    """`#define PREFIX_VALUE index` for each value (dashes become underscores)."""
    return [f"#define {prefix}_{value.upper().replace('-', '_')} {index}"
            for index, value in enumerate(values)]


def constant(name: str, value) -> str:
    """A Python number, vector or table of vectors as a GLSL constant of the same value:
    `const float X = 9.0;`, `const vec3 X[6] = vec3[](vec3(...), ...);`, ints as `#define`."""
    if isinstance(value, int):
        return f"#define {name} {value}"
    if isinstance(value, float):
        return f"const float {name} = {_float(value)};"
    if isinstance(value[0], (int, float)):
        return f"const vec{len(value)} {name} = {_vector(tuple(float(x) for x in value))};"
    rows = [tuple(float(x) for x in row) for row in value]
    vectors = ", ".join(_vector(row) for row in rows)
    return f"const vec{len(rows[0])} {name}[{len(rows)}] = vec{len(rows[0])}[]({vectors});"


def _float(value: float) -> str:
    return repr(float(value))  # the shortest text that reads back as the same double


def _vector(values: tuple[float, ...]) -> str:
    return f"vec{len(values)}({', '.join(_float(v) for v in values)})"


def enumeration_defines() -> str:
    """`#define ENV_REPLACE 0` ... for every shared enumeration, and MAX_UNITS."""
    lines = [f"#define MAX_UNITS {MAX_TEXTURE_UNITS}"]
    for prefix, values in ENUMERATIONS:
        lines += enumeration(prefix, values)
    return "\n".join(lines)


@dataclass(frozen=True)
class Variant:
    """A program: its stem, its files (vertex, fragment; none: STEM.vert and STEM.frag),
    its model's defines and the value of every choice ((name, GLSL type, per unit, value),
    per-unit values as one per unit): a constant, or None for a uniform. All None: the
    generic variant; none None: a specialised one; some: a shared one. The key is the
    choices with their values, so variants that compile to different programs differ."""

    stem: str
    choices: tuple[tuple[str, str, bool, object], ...] = ()
    files: tuple[str, ...] = ()
    defines: str = ""
    _hash: int = field(init=False, repr=False, compare=False)
    # The choices this program reads from uniforms, which each draw sets (every draw asks).
    uniform_choices: tuple[str, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        # Every draw looks its program and vertex arrays up by variant: hash it once.
        object.__setattr__(self, "_hash", hash((self.stem, self.choices, self.files,
                                                self.defines)))
        object.__setattr__(self, "uniform_choices", tuple(
            name for name, _, _, value in self.choices if value is None))

    def __hash__(self) -> int:
        return self._hash

    @property
    def generic(self) -> bool:
        """Every choice a uniform (a program of no choices is its own generic variant)."""
        return len(self.uniform_choices) == len(self.choices)

    def prelude(self) -> str:
        lines = [enumeration_defines()] + ([self.defines] if self.defines else [])
        for name, glsl_type, per_unit, value in self.choices:
            array = "[MAX_UNITS]" if per_unit else ""
            if value is None:
                lines.append(f"uniform {glsl_type} {name}{array};")
            elif array:
                items = ", ".join(_literal(glsl_type, item) for item in value)
                lines.append(f"const {glsl_type} {name}{array} = {glsl_type}[]({items});")
            else:
                lines.append(f"const {glsl_type} {name} = {_literal(glsl_type, value)};")
        return "\n".join(lines)

    @property
    def outline(self) -> tuple:
        """What shapes the whole program: its model and its choices that are not per unit
        (how many units, affine or not, the alpha test; the bump method). Variants of one
        outline may share a program (`shared`) that differs only per unit."""
        return (self.stem, self.files, self.defines,
                tuple(value for _, _, per_unit, value in self.choices if not per_unit))

    @property
    def label(self) -> str:
        if self.generic:
            return self.stem
        uniforms = len(self.uniform_choices)
        constants = f"{len(self.choices) - uniforms} constants"
        return f"{self.stem} ({constants}, {uniforms} uniforms)" if uniforms else \
            f"{self.stem} ({constants})"


@lru_cache(maxsize=64)
def generic(program: ShadingModel | str) -> Variant:
    """The variant whose choices are uniforms: of a shading model, or of a program by its
    stem (no choices: just the defines)."""
    if isinstance(program, str):
        return Variant(program)
    return Variant(program.name, tuple((c.name, c.glsl_type, c.per_unit, None)
                                       for c in program.choices),
                   files=program.programs, defines=program.defines)


def specialised(material: Material, columns: dict) -> Variant:
    """The variant of one material: every choice a constant. `columns` holds the per-unit
    uniform arrays (the model's unit_columns) the per-unit choices are read from."""
    model = material.model
    values = dict(model.choice_values(material))
    choices = tuple((c.name, c.glsl_type, c.per_unit,
                     tuple(_plain(v) for v in columns[c.name]) if c.per_unit else values[c.name])
                    for c in model.choices)
    return Variant(model.name, choices, files=model.programs, defines=model.defines)


def shared(variants) -> Variant:
    """One program for several specialised variants of the same shading model: each choice a
    constant where they all hold the same value, a uniform where any two differ (a per-unit
    choice as a whole). Drawing with it, each draw sets those uniforms to its own values."""
    first, *rest = variants
    if any((v.stem, v.files, v.defines) != (first.stem, first.files, first.defines)
           for v in rest):
        raise ValueError("a shared variant serves the variants of one shading model")
    choices = tuple((name, glsl_type, per_unit,
                     value if all(v.choices[index][3] == value for v in rest) else None)
                    for index, (name, glsl_type, per_unit, value) in enumerate(first.choices))
    return Variant(first.stem, choices, files=first.files, defines=first.defines)


def _plain(value):
    return tuple(int(v) for v in value) if isinstance(value, (tuple, list)) else int(value)


def _literal(glsl_type: str, value) -> str:
    if glsl_type == "bool":
        return "true" if value else "false"
    if glsl_type == "int":
        return str(int(value))
    return f"{glsl_type}({', '.join(str(int(v)) for v in value)})"
