"""A shading model as one object (see app.shading)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True, eq=False)
class Model:
    """A shading model (app.core.scene.ShadingModel): its data and its functions. Compared by
    identity: there is one of each, and variants are hashed by its name."""

    name: str
    programs: tuple[str, str]  # vertex and fragment file under shaders/
    defines: str  # GLSL constants of its Python values, for the prelude
    choices: tuple  # app.gpu.variants.Choice: what a variant specialises
    choice_values: Callable  # (material) -> ((name, value), ...) of the per-draw choices
    unit_columns: Callable  # (units) -> ((name, per-unit values), ...) uniform arrays
    uniforms: Callable  # (frame, draw) -> {name: value}: the draw's other uniforms
    varyings: Callable  # (frame, draw) -> {name: per-vertex array}: the vertex stage
    shade: Callable  # (material, fragments, device, textures, frame) -> colour, ties
    span: Callable  # the same as a Span (the conformance model)
    bounded: Callable = lambda material: True  # whether span's intervals say anything
