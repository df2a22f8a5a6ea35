"""The shading models: how a material's fragments become a colour, one module each.

- texture_environment: the fixed-function texture units and their environments (glTexEnv),
- lod: unit 0's level of detail as a heat map (textureQueryLod),
- bump: bump, normal and parallax mapping, lit with Blinn-Phong.

A module defines its parameters (a frozen dataclass a Material holds as `shading`, or
app.core.scene.TextureEnvironment for the fixed-function one), and one `Model`, registered with
app.core.scene once, that owns everything the renderers need of it: its programs, the defines
and choices of their prelude, its uniforms (plain values, set by app.gpu.renderer), its
varyings and its numpy fragment stages (app.cpu.renderer; they import the reference when
first run, so a process that only draws on the GPU never loads it). The renderers dispatch
through `material.model` and import nothing from here. The layer: above app.cpu and
app.gpu.variants (it reads the reference's samplers and writes the variants' prelude), below
the techniques that build materials with it.
"""

from app.shading import bump, lod, texture_environment
from app.shading.model import Model

__all__ = ["Model", "MODELS", "FIXED_FUNCTION", "LOD_HEAT_MAP", "BUMP"]

FIXED_FUNCTION = texture_environment.MODEL
LOD_HEAT_MAP = lod.MODEL
BUMP = bump.MODEL
MODELS = (FIXED_FUNCTION, LOD_HEAT_MAP, BUMP)
