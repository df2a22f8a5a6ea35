"""The bump shader's fragment stage in numpy: the tangent frame, the lecture's bump from
height differences, normal maps, parallax and parallax occlusion mapping, and Blinn-Phong.
The same steps as shaders/bump.frag, written again from the formulas."""

from __future__ import annotations

import numpy as np

from app.core.scene import Lighting
from app.cpu import sampling, trace

# A layer test of occlusion mapping whose two sides differ by less than this is a tie. A
# height filtered with float weights, or one whose 8-bit weight is itself a tie, may differ
# from the GPU's by a step (1/255); otherwise the heights agree and only float32 rounding of
# the march is in doubt.
STEP_DOUBT = 2.0 / 255.0
ROUNDING_DOUBT = 1e-5


def _normalise(vectors: np.ndarray) -> np.ndarray:
    return vectors / np.linalg.norm(vectors, axis=-1, keepdims=True)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sum(a * b, axis=-1)


class HeightField:
    """Unit 0's heights (red) sampled where the shader samples them: level 0 through the
    sampler's filter (the technique's textures have no mipmaps, and their minification and
    magnification filters agree, so lambda does not matter)."""

    def __init__(self, levels, sampler, error, model):
        self.levels, self.sampler, self.error, self.model = levels, sampler, error, model
        self.ties = np.zeros(len(error), dtype=bool)

    def sample(self, st: np.ndarray) -> np.ndarray:
        """Colours at `st`; their ties count against every fragment's result."""
        colour, ties = self.sample_doubting(st)
        self.ties |= ties
        return colour

    def sample_doubting(self, st: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Colours and ties at `st`, for the caller to judge whether the ties matter."""
        return sampling.sample_base_level(self.levels, self.sampler, st, self.error,
                                          self.model)

    def doubt(self, ties: np.ndarray) -> np.ndarray:
        """How far a sampled height may be from the GPU's."""
        exact = self.model.fixed_point & ~ties
        return np.where(exact, ROUNDING_DOUBT, STEP_DOUBT)


def shade_bump(lighting: Lighting, values: dict, error: np.ndarray, heights: HeightField,
               normal_map: HeightField | None, light: np.ndarray, eye: np.ndarray,
               albedo: tuple[np.ndarray, np.ndarray] | None = None):
    """Colours (N x 4) and ties of fragments with interpolated world `position`, `normal`,
    `tangent`, `handedness` and texture coordinates `coord0`. `light` is (x, y, z, w): a
    direction (w = 0) or a position (w = 1); `albedo`, sampled texels and their ties."""
    n = _normalise(values["normal"])
    tangent = values["tangent"] - n * _dot(n, values["tangent"])[:, None]
    t = _normalise(tangent)
    b = np.cross(n, t) * np.where(values["handedness"] < 0, -1.0, 1.0)[:, None]
    v = _normalise(eye - values["position"])
    view = np.stack([_dot(v, t), _dot(v, b), _dot(v, n)], axis=1)
    uv = values["coord0"]
    trace.record("tangent frame", n=n, t=t, b=b, v=v, view=view, uv=uv)
    ties = np.zeros(len(uv), dtype=bool)
    if lighting.method == "parallax":
        uv = parallax(uv, view, heights, lighting.parallax_depth)
    elif lighting.method == "occlusion":
        uv, ties = occlusion(uv, view, heights, lighting.parallax_depth, lighting.layers)
    if lighting.method == "off":  # heights, normal map and error unused
        normal = n
    elif lighting.method == "normal-map":
        if trace.active():  # unit 1's texels from here on (level 0: no derivatives needed)
            trace.record("unit", unit=1, st=uv, ddx=np.zeros_like(uv), ddy=np.zeros_like(uv),
                         error=None)
        mapped = normal_map.sample(uv)[:, :3] * 2.0 - 1.0
        normal = _normalise(t * mapped[:, :1] + b * mapped[:, 1:2] + n * mapped[:, 2:3])
        trace.record("normal map", uv=uv, mapped=mapped, normal=normal)
        ties |= normal_map.ties
    else:
        normal = bumped(n, t, b, uv, heights, lighting.strength)
    if heights is not None:
        ties |= heights.ties
    if lighting.output == "normals":
        trace.record("normal as colour", normal=normal)
        return np.concatenate([normal * 0.5 + 0.5, np.ones((len(uv), 1))], axis=1), ties
    to_light = (np.broadcast_to(light[:3], normal.shape) if light[3] == 0.0 else
                _normalise(light[:3] - values["position"]))
    colour = np.asarray(lighting.albedo)
    if albedo is not None:  # (texels, ties); texels may be a Span (app.cpu.span)
        texels, albedo_ties = albedo
        colour = colour * texels[:, :3]
        if albedo_ties is not None:
            ties |= albedo_ties
    return blinn_phong(lighting, normal, to_light, v, colour), ties


def bumped(n, t, b, uv, heights: HeightField, strength: float) -> np.ndarray:
    """The lecture's bump: bU = h(x-1, y) - h(x+1, y), bV = h(x, y-1) - h(x, y+1), one texel
    apart (y up, as texture space), and N' = N + strength (bU T + bV B), renormalised."""
    width, height = heights.levels.size(0)
    du, dv = np.array([1.0 / width, 0.0]), np.array([0.0, 1.0 / height])
    left, right = heights.sample(uv - du)[:, 0], heights.sample(uv + du)[:, 0]
    below, above = heights.sample(uv - dv)[:, 0], heights.sample(uv + dv)[:, 0]
    bu, bv = left - right, below - above
    bumped_normal = _normalise(n + strength * (bu[:, None] * t + bv[:, None] * b))
    trace.record("bump", uv=uv, texel=(du[0], dv[1]), heights=(left, right, below, above),
                 bu=bu, bv=bv, strength=strength, normal=bumped_normal)
    return bumped_normal


def parallax(uv, view, heights: HeightField, depth: float) -> np.ndarray:
    """Parallax mapping: (u, v) moved towards the viewer by the height there (around the
    middle height, so the surface neither sinks nor rises on average)."""
    height = heights.sample(uv)[:, 0]
    shifted = uv + view[:, :2] / view[:, 2:3] * ((height - 0.5) * depth)[:, None]
    trace.record("parallax", uv=uv, height=height, depth=depth, view=view, shifted=shifted)
    return shifted


def occlusion(uv, view, heights: HeightField, depth: float, layers: int):
    """Parallax occlusion mapping: the view ray marched down through the height field in
    `layers` steps until it is below the surface, then the crossing interpolated between the
    two layers around it. Returns the (u, v) there and ties (layer tests too close to call)."""
    step = view[:, :2] / view[:, 2:3] * (depth / layers)
    layer = np.zeros(len(uv))
    here = uv.copy()
    sampled, doubtful = heights.sample_doubting(here)
    surface, doubt = 1.0 - sampled[:, 0], heights.doubt(doubtful)
    before, before_gap = here.copy(), layer - surface
    ties = np.zeros(len(uv), dtype=bool)
    for _ in range(layers):
        going = layer < surface
        ties |= np.abs(layer - surface) < doubt
        before = np.where(going[:, None], here, before)
        before_gap = np.where(going, layer - surface, before_gap)
        here = np.where(going[:, None], here - step, here)
        layer = np.where(going, layer + 1.0 / layers, layer)
        sampled, doubtful = heights.sample_doubting(here)
        surface = np.where(going, 1.0 - sampled[:, 0], surface)
        doubt = np.where(going, heights.doubt(doubtful), doubt)
    after_gap = layer - surface
    span = after_gap - before_gap
    weight = np.where(span == 0.0, 0.0, after_gap / np.where(span == 0.0, 1.0, span))
    crossing = here + (before - here) * weight[:, None]
    trace.record("occlusion", uv=uv, step=step, layers=layer * layers, of=layers,
                 before=before, after=here, weight=weight, shifted=crossing, depth=depth)
    return crossing, ties


def blinn_phong(lighting: Lighting, normal, light, v, albedo) -> np.ndarray:
    """albedo (ambient + diffuse (N.L)) + specular (N.H)^shininess where the light reaches;
    `light` and `albedo` per fragment or one for all."""
    diffuse = np.maximum(_dot(normal, light), 0.0)
    half = _normalise(light + v)
    specular = np.where(diffuse > 0.0,
                        np.maximum(_dot(normal, half), 0.0) ** lighting.shininess, 0.0)
    colour = albedo * (lighting.ambient + lighting.diffuse * diffuse)[:, None]
    colour = colour + (lighting.specular * specular)[:, None]
    trace.record("blinn-phong", normal=normal, light=light, half=half, v=v, n_dot_l=diffuse,
                 n_dot_h_power=specular, albedo=albedo, lighting=lighting, colour=colour)
    return np.concatenate([np.clip(colour, 0.0, 1.0), np.ones((len(normal), 1))], axis=1)
