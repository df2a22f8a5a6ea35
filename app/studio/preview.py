"""The studio's lit preview: the maps on a sphere, cube, plane or torus, drawn with bump
mapping's shader and meshes (app.tools.preview), turned and lit from the mouse.

Methods: bump (the lecture's differences of the height map, one texel apart), normal map
(every band, as saved), parallax occlusion (the view ray marched through the heights, then
bump), and displacement: a finely tessellated sphere whose vertices really move along their
normals by the height, so its outline is bumpy too, shaded with the normal map.

`height_scale` is how deep the highest height lies, as a share of the texture's width on the
surface: parallax occlusion's depth in texture coordinates, and for displacement that share
of the sphere's texture width (two repeats around: pi radii).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from pyglm import glm

from app.core.geometry import cube, sphere, torus
from app.core.memo import memo
from app.core.scene import Frame, ImageTexture, Light, Lighting, Mesh, model_tuple
from app.tools import normalmap
from app.tools.preview import (
    ALBEDO,
    BACKGROUND,
    CAMERA,
    LINEAR,
    SURFACE_REPEATS,
    SURFACES,
    TERMS,
    bump_draw,
)

SHAPES = ("sphere", "cube", "plane", "torus")
METHODS = ("bump", "normal-map", "occlusion", "displacement")
METHOD_TITLES = {"bump": "bump", "normal-map": "normal map", "occlusion": "parallax occlusion",
                 "displacement": "displacement (tessellated sphere)"}
# finer than bump-mapping's 16 x 8: the preview is large and turns
SPHERE_STEPS = (64, 32)
DISPLACED_STEPS = (128, 64)  # 8,385 vertices: rebuilt on every change in 22 ms
SHAPE_SCALES = {"sphere": 1.05, "cube": 0.62, "plane": 1.1, "torus": 1.45}
REPEATS = {"sphere": SURFACE_REPEATS["sphere"], "cube": (1.0, 1.0),
           "plane": SURFACE_REPEATS["quad"], "torus": SURFACE_REPEATS["torus"]}
DEGREES_PER_PIXEL = 0.4


def shape_mesh(shape: str) -> Mesh:
    return {"sphere": lambda: sphere(*SPHERE_STEPS), "cube": cube, "plane": SURFACES["quad"],
            "torus": torus}[shape]()


@dataclass(frozen=True)
class View:
    """What the preview shows and from where: the shape, the method, the shape's turn
    (degrees about the vertical, then the horizontal axis) and the direction towards the
    light (unit, in camera space: x right, y up, z towards the viewer)."""

    shape: str = "sphere"
    method: str = "normal-map"
    yaw: float = 0.0
    pitch: float = 20.0
    light: tuple[float, float, float] = (-0.55, 0.55, 0.63)

    def turned(self, dx: float, dy: float) -> View:
        """Dragged by (dx, dy) pixels: right turns the front rightwards, down tips it down."""
        pitch = max(-89.0, min(89.0, self.pitch + dy * DEGREES_PER_PIXEL))
        return replace(self, yaw=(self.yaw + dx * DEGREES_PER_PIXEL) % 360.0, pitch=pitch)

    def lit_from(self, x: float, y: float) -> View:
        """The light put where the pointer is: (x, y) from -1 to 1 across the preview, y up,
        on the hemisphere facing the viewer (past its rim: grazing, from the side)."""
        rim = x * x + y * y
        if rim >= 1.0:
            length = math.sqrt(rim)
            return replace(self, light=(x / length, y / length, 0.0))
        return replace(self, light=(x, y, math.sqrt(1.0 - rim)))

    def model(self) -> tuple[float, ...]:
        turn = (glm.rotate(glm.radians(self.pitch), glm.vec3(1, 0, 0))
                * glm.rotate(glm.radians(self.yaw), glm.vec3(0, 1, 0)))
        return model_tuple(turn * glm.scale(glm.vec3(SHAPE_SCALES[self.shape])))


def preview_frame(view: View, heights: ImageTexture, normals: ImageTexture, intensity: float,
                  height_scale: float) -> Frame:
    """The preview (square) of textures made by the studio."""
    method = "normal-map" if view.method == "displacement" else view.method
    lighting = Lighting(method=method, strength=intensity, parallax_depth=height_scale,
                        albedo=ALBEDO, ambient=TERMS["all"][0], diffuse=TERMS["all"][1],
                        specular=TERMS["all"][2])
    if view.method == "displacement":
        mesh = displaced_sphere(heights, height_scale * math.pi)
        shape = "sphere"
    else:
        mesh, shape = shape_mesh(view.shape), view.shape
    model = replace(view, shape=shape).model()
    draw = bump_draw(mesh, model, REPEATS[shape], heights, normals, LINEAR, lighting,
                     closed=shape != "plane")
    return Frame(CAMERA, (draw,), lights=(Light((*view.light, 0.0)),), clear_color=BACKGROUND)


@memo(size=2)  # built once per set of maps and depth, not at every frame
def displaced_sphere(heights: ImageTexture, depth: float) -> Mesh:
    """The tessellated sphere, each vertex moved out along its normal by depth * (h - 1/2),
    keeping the sphere's own normals: the normal map shades it, the geometry gives the
    outline. h is the height around the vertex: the heights box-filtered over the texels
    between two vertices (a vertex is a sample; finer detail would alias into spikes), then
    read as the shader reads them, bilinear and repeating."""
    base = sphere(*DISPLACED_STEPS)
    repeats = np.array(REPEATS["sphere"])
    grey = heights.pixels[..., 0].astype(np.int32)
    spacing = grey.shape[1] * repeats[0] / DISPLACED_STEPS[0]  # texels from vertex to vertex
    radius = int(spacing // 2)
    smooth = normalmap.box_sums(grey, radius, wrap=True) / (2 * radius + 1) ** 2
    height = heights_at(smooth, base.uv * repeats)
    radius = 1.0 + depth * (height - 0.5)
    return Mesh.build(base.positions * radius[:, None], base.indices, base.uv,
                      normals=base.normals, label="displaced sphere")


def heights_at(grey: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Bilinear samples (0..1) of 8-bit values at (u, v), wrapping around as GL_REPEAT does:
    texel centres at (i + 1/2) / size, v = 0 at the image's bottom row."""
    rows, columns = grey.shape
    x = uv[:, 0] * columns - 0.5
    y = (1.0 - uv[:, 1]) * rows - 0.5  # image row 0 is the top, v = 1
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = x - x0, y - y0
    x0, y0 = x0.astype(np.int64), y0.astype(np.int64)
    values = grey.astype(np.float64) / 255.0

    def at(dx, dy):
        return values[(y0 + dy) % rows, (x0 + dx) % columns]

    top = at(0, 0) * (1 - fx) + at(1, 0) * fx
    bottom = at(0, 1) * (1 - fx) + at(1, 1) * fx
    return top * (1 - fy) + bottom * fy
