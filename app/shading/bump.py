"""Bump mapping lit with Blinn-Phong: the surface normal perturbed in the tangent frame (the
lecture's bump from height differences, a normal map, parallax or parallax occlusion
mapping), then ambient, diffuse and specular light. The GPU draws it with shaders/bump.vert
and .frag; the reference with app.cpu.shading (the same steps, written again from the
formulas). A Material carries its `Lighting`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.scene import Material, Vec3, _check, register_shading
from app.gpu.variants import Choice, enumeration
from app.shading import texture_environment
from app.shading.model import Model

METHODS = ("off", "bump", "normal-map", "parallax", "occlusion")
OUTPUTS = ("lit", "normals")
CHOICES = (Choice("u_method", "int"), Choice("u_show_normals", "bool"),
           Choice("u_albedo_texture", "bool"), Choice("u_specular", "bool"))
DEFINES = "\n".join(enumeration("METHOD", METHODS))


@dataclass(frozen=True)
class Lighting:
    """Per-fragment local illumination: Blinn-Phong (ambient, diffuse, specular; 0 turns a
    term off) of the surface normal perturbed by `method` (off; bump from unit 0's heights
    with the lecture's differences; unit 1's normal map; parallax or occlusion parallax
    mapping over unit 0's heights, then bump). `output` "normals" shows the perturbed normal
    as a colour instead of the light. With `albedo_texture` (method off) unit 0 holds the
    surface's texture, and albedo is that texel times `albedo`. The light is the frame's
    first: directional (w = 0) or a point (w = 1, no attenuation)."""

    method: str = "off"
    strength: float = 1.0
    parallax_depth: float = 0.05  # how deep the heights reach, in texture coordinates
    layers: int = 16  # parallax occlusion mapping's layers
    albedo: Vec3 = (0.8, 0.8, 0.8)
    ambient: float = 0.15
    diffuse: float = 0.85
    specular: float = 0.35
    shininess: float = 32.0
    output: str = "lit"
    albedo_texture: bool = False

    def __post_init__(self):
        _check(self.method, METHODS, "bump method")
        _check(self.output, OUTPUTS, "lighting output")
        if self.albedo_texture and self.method != "off":
            raise ValueError("a textured albedo takes unit 0, which bump methods read heights from")


def choice_values(material: Material) -> tuple[tuple[str, object], ...]:
    lighting = material.shading
    return (("u_method", METHODS.index(lighting.method)),
            ("u_show_normals", lighting.output == "normals"),
            ("u_albedo_texture", lighting.albedo_texture),
            # specular 0 (the dynamic lightmap): no half vector, no pow per fragment
            ("u_specular", lighting.specular != 0.0))


def uniforms(frame, draw) -> dict:
    """Model and normal matrices, the height map's texel, light, eye, Blinn-Phong."""
    lighting, units = draw.material.shading, draw.material.units
    width, height = units[0].texture.size
    return {"u_model": draw.model_matrix(), "u_normal_matrix": frame.normal_matrix(draw),
            "u_strength": lighting.strength, "u_parallax_depth": lighting.parallax_depth,
            "u_layers": lighting.layers, "u_texel": (1.0 / width, 1.0 / height),
            "u_light": frame.light_vector(), "u_eye": frame.camera.eye,
            "u_albedo": lighting.albedo,
            "u_terms": (lighting.ambient, lighting.diffuse, lighting.specular,
                        lighting.shininess)}


def varyings(frame, draw) -> dict[str, np.ndarray]:
    """The world-space position, normal (by the normal matrix) and tangent (by the model
    matrix) with its handedness; no primary colour (the shader does not read it)."""
    mesh = draw.mesh
    model = np.array(draw.model_matrix(), dtype=np.float64)
    normal_matrix = np.array(frame.normal_matrix(draw), dtype=np.float64)
    positions = mesh.positions.astype(np.float64)
    return {"position": positions @ model[:3, :3].T + model[:3, 3],
            "normal": mesh.normals.astype(np.float64) @ normal_matrix.T,
            "tangent": mesh.tangents[:, :3].astype(np.float64) @ model[:3, :3].T,
            "handedness": mesh.tangents[:, 3:].astype(np.float64)}


# The numpy fragment stages below import the reference (app.cpu) when first called: a
# start-up that only draws on the GPU (texlab shot) never loads it.
def shade(material: Material, fragments, device, textures, frame):
    """Bump mapping and Blinn-Phong (app.cpu.shading); unit 0 holds heights (or, for a
    textured albedo, the surface texture), unit 1 the normal map."""
    from app.cpu import sampling, shading, trace

    lighting = material.shading
    footprint = fragments.footprint("coord0")
    error = footprint.error
    trace.record("unit", unit=0, st=footprint.st, ddx=footprint.ddx, ddy=footprint.ddy,
                 error=error)

    def channels_of(index, channels):
        return textures.levels(material.units[index].texture, channels)

    def field(index, channels):
        return shading.HeightField(channels_of(index, channels), material.units[index].sampler,
                                   error, device.model)

    normal_map = field(1, 3) if lighting.method == "normal-map" else None
    albedo = None
    if lighting.albedo_texture:  # texture() with the quad's derivatives, as GLSL
        albedo = sampling.sample_image(channels_of(0, 3), material.units[0].sampler,
                                       footprint, device.model, device.max_anisotropy)
    values = {**fragments.values, "handedness": fragments.values["handedness"][:, 0]}
    return shading.shade_bump(lighting, values, error, field(0, 1), normal_map,
                              np.asarray(frame.light_vector()), np.asarray(frame.camera.eye),
                              albedo)


def span(material: Material, fragments, device, textures, frame):
    """shade as ranges where the normal is the interpolated one (method "off"): the albedo
    texel a Span, the lighting of a normal within its interpolation error (the diffuse and
    specular terms move by at most their weights times the normal's error, specular times
    its exponent), float32's `shader_lsb`. The methods that perturb the normal from
    filtered heights have no interval model (`bounded`): every value, each pixel
    unconstrained, and app.compare judges those states statistically against the spec
    model."""
    from app.cpu import intervals, shading
    from app.cpu.renderer import conformance_footprint, varying_error
    from app.cpu.span import Span

    count, lighting, precision = len(fragments), material.shading, device.precision
    if not bounded(material):
        return Span(np.zeros((count, 4)), np.ones((count, 4)))
    albedo = None
    if lighting.albedo_texture:
        levels = textures.levels(material.units[0].texture, 3)
        footprint = conformance_footprint(fragments, "coord0", precision)
        lod = intervals.lod_bounds(footprint, levels.size(0), material.units[0].sampler,
                                   precision)
        albedo = (intervals.sample_span(levels, material.units[0].sampler, footprint, lod,
                                        precision), None)
    values = {**fragments.values, "handedness": fragments.values["handedness"][:, 0]}
    colour = Span.of(shading.shade_bump(lighting, values, None, None, None,
                                        np.asarray(frame.light_vector()),
                                        np.asarray(frame.camera.eye), albedo)[0])
    normal = fragments.values["normal"]
    turn = np.linalg.norm(varying_error(fragments, "normal", precision), axis=1) / \
        np.linalg.norm(normal, axis=1)
    slack = (precision.shader_lsb / 255.0 + (lighting.diffuse + lighting.specular *
                                              lighting.shininess) * 2.0 * turn)[:, None]
    return Span(np.clip(colour.lo - slack, 0, 1), np.clip(colour.hi + slack, 0, 1))


def bounded(material: Material) -> bool:
    """Whether the conformance model has intervals for it: only the interpolated normal."""
    return material.shading.method == "off"


# The vertex stage transforms unit 0's coordinates with the units' uv arrays.
MODEL = Model(name="bump", programs=("bump.vert", "bump.frag"), defines=DEFINES,
              choices=CHOICES, choice_values=choice_values,
              unit_columns=texture_environment.unit_columns, uniforms=uniforms,
              varyings=varyings, shade=shade, span=span, bounded=bounded)
register_shading(Lighting, MODEL)
