"""The CPU reference renderer: a Frame drawn in numpy from the OpenGL specification.

It reads the same Frame as the GPU renderer and nothing else of the GPU path. Along with the
picture it returns a *tie mask*: pixels where the reference itself cannot say which of two
answers a conforming float32 implementation must give (a NEAREST sample on a texel edge, a
colour exactly between two 8-bit values, two surfaces at the same depth). Comparisons hold
every other pixel to the technique's tolerance and report how many were ties.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.cpu import sampling, texenv
from app.cpu.raster import rasterize
from app.scene import Draw, Frame, ImageTexture, Material

# A result this close to the middle between two 8-bit values may round either way on
# float32 hardware (its arithmetic differs from float64 in about the 7th digit). Measured
# over 300 random frames: 1e-3 leaves no disagreement outside the ties, 3e-4 leaves some.
ROUNDING_TIE_LSB = 1e-3
# Two fragments whose window depths differ by less than this may pass the depth test in
# either order (24-bit depth buffer: one step is 6e-8).
DEPTH_TIE = 4e-7


@dataclass
class Reference:
    """The reference picture (RGBA8, row 0 on top) and its tie mask (H x W bool)."""

    image: np.ndarray
    ties: np.ndarray


def render(frame: Frame, size: tuple[int, int]) -> Reference:
    width, height = size
    colour = np.tile(np.asarray(frame.clear_color, dtype=np.float64), (height, width, 1))
    ties = np.zeros((height, width), dtype=bool)
    layers = []
    for index, draw in enumerate(frame.draws):
        fragments, layer = _draw_fragments(frame, draw, index, size)
        tie_x, tie_y = fragments.tie_pixels
        ties[tie_y, tie_x] = True
        if layer is not None:
            layers.append(layer)
    if layers:
        _resolve_depth(layers, colour, ties)
    ties |= _rounding_ties(colour)
    image = np.floor(np.clip(colour, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    # The one row flip of the reference: window row 0 is the bottom, image row 0 the top.
    return Reference(image[::-1].copy(), ties[::-1].copy())


def _draw_fragments(frame: Frame, draw: Draw, draw_index: int, size):
    """Rasterise and shade one draw: its fragments, and (pixel index, depth, order, colour,
    ties) of those that survive the alpha test, or None when there are none."""
    mesh, material = draw.mesh, draw.material
    mvp = np.array(frame.mvp(draw, size), dtype=np.float64)
    positions = np.concatenate([mesh.positions, np.ones((len(mesh.positions), 1))], axis=1)
    clip = positions.astype(np.float64) @ mvp.T
    fragments = rasterize(clip, _varyings(draw), mesh.indices, size,
                          perspective=material.interpolation == "perspective",
                          cull_back_faces=material.cull_back_faces)
    if not len(fragments):
        return fragments, None
    colour, ties = shade(material, fragments)
    keep = np.ones(len(fragments), dtype=bool)
    if material.alpha_test is not None:
        ties |= np.abs(colour[:, 3] - material.alpha_test) < 1e-6
        keep = colour[:, 3] >= material.alpha_test
    pixel = fragments.y * size[0] + fragments.x
    order = draw_index * (1 << 32) + fragments.primitive
    return fragments, tuple(part[keep] for part in (pixel, fragments.depth, order, colour, ties))


def _varyings(draw: Draw) -> dict[str, np.ndarray]:
    """Per-vertex outputs of the fixed-function vertex stage: primary colour, and per texture
    unit its coordinates through the texture matrix."""
    mesh = draw.mesh
    varyings = {"color": mesh.colors.astype(np.float64)}
    for index, unit in enumerate(draw.material.units):
        uv = (mesh.uv if unit.uv_set == 0 else mesh.uv2).astype(np.float64)
        scale_u, scale_v, offset_u, offset_v = unit.uv_transform
        varyings[f"coord{index}"] = uv * (scale_u, scale_v) + (offset_u, offset_v)
    return varyings


def shade(material: Material, fragments) -> tuple[np.ndarray, np.ndarray]:
    """The fixed-function fragment stage: primary colour through each unit's environment."""
    colour = np.clip(fragments.values["color"], 0.0, 1.0)
    ties = np.zeros(len(fragments), dtype=bool)
    for index, unit in enumerate(material.units):
        name = f"coord{index}"
        st, error = fragments.values[name], fragments.error_bound(name)
        if isinstance(unit.texture, ImageTexture):
            texel, unit_ties = sampling.sample_image(unit.texture, unit.sampler, st,
                                                     fragments.ddx[name], fragments.ddy[name],
                                                     error)
            base_format = unit.texture.base_format
        else:
            texel, unit_ties = sampling.sample_procedural(unit.texture, unit.sampler, st, error)
            base_format = "RGBA"
        colour = texenv.apply(unit.env, base_format, colour, texel)
        ties |= unit_ties
    return np.clip(colour, 0.0, 1.0), ties


def _resolve_depth(layers, colour: np.ndarray, ties: np.ndarray) -> None:
    """GL_LESS against a buffer cleared to 1.0, without blending: each pixel keeps its nearest
    fragment, the first drawn among equals, which is what drawing in order leaves behind."""
    pixel, depth, order, shaded, fragment_ties = (np.concatenate(parts)
                                                  for parts in zip(*layers, strict=True))
    passes = depth < 1.0
    pixel, depth, order, shaded, fragment_ties = (a[passes] for a in
                                                  (pixel, depth, order, shaded, fragment_ties))
    ranked = np.lexsort((order, depth, pixel))
    pixel, depth, shaded, fragment_ties = pixel[ranked], depth[ranked], shaded[ranked], \
        fragment_ties[ranked]
    first = np.ones(len(pixel), dtype=bool)
    first[1:] = pixel[1:] != pixel[:-1]
    flat_colour = colour.reshape(-1, 4)
    flat_ties = ties.reshape(-1)
    flat_colour[pixel[first]] = shaded[first]
    flat_ties[pixel[first]] |= fragment_ties[first]
    # A runner-up almost as near as the winner, with another colour, makes the pixel a tie.
    runner_up = np.flatnonzero(~first)
    runner_up = runner_up[~first[runner_up] & first[runner_up - 1]]
    close = (depth[runner_up] - depth[runner_up - 1] < DEPTH_TIE) & \
        np.any(shaded[runner_up] != shaded[runner_up - 1], axis=1)
    flat_ties[pixel[runner_up[close]]] = True


def _rounding_ties(colour: np.ndarray) -> np.ndarray:
    scaled = np.clip(colour, 0.0, 1.0) * 255.0
    return np.any(np.abs(scaled - np.floor(scaled) - 0.5) < ROUNDING_TIE_LSB, axis=-1)
