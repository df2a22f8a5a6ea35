"""The lit preview of a normal map: the bump shader on a sphere, quad or torus, under a
light that orbits from the upper left, seen by a camera that keeps the surface in view.
`texlab normalmap --preview` and the studio draw their maps with it; the bump-mapping
technique draws its surfaces with the same meshes, materials, camera and light."""

from __future__ import annotations

import math

import numpy as np
from pyglm import glm

from app.core.geometry import quad, sphere, torus
from app.core.memo import memo
from app.core.scene import (
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Light,
    Lighting,
    Material,
    Mesh,
    Sampler,
    TextureUnit,
    model_tuple,
)
from app.tools import normalmap

BACKGROUND = (24 / 255, 26 / 255, 32 / 255, 1.0)
# The light's (azimuth, elevation) in degrees: the azimuth turns from the upper left (and
# with time), the elevation is above the surface's plane.
LIGHTS = {"low": (0.0, 20.0), "high": (0.0, 55.0)}
TERMS = {"all": (0.12, 0.88, 0.4), "diffuse": (0.12, 0.88, 0.0), "specular": (0.0, 0.0, 0.9)}
ALBEDO = (0.85, 0.78, 0.7)
LINEAR = Sampler("LINEAR", "LINEAR", "REPEAT", "REPEAT")


@memo(size=1)
def _flat_quad() -> Mesh:
    return quad(((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)))


SURFACES = {"quad": _flat_quad, "sphere": sphere, "torus": torus}
# Texture repeats per surface, so that texels come out about square on each.
SURFACE_REPEATS = {"quad": (1.0, 1.0), "sphere": (2.0, 1.0), "torus": (1.0, 1.3)}
def _tilted(degrees: float, scale: float) -> tuple[float, ...]:
    """Turned about x (towards or away from the camera) and scaled."""
    return model_tuple(glm.rotate(glm.radians(degrees), glm.vec3(1, 0, 0))
                       * glm.scale(glm.vec3(scale)))


SURFACE_MODELS = {"quad": _tilted(-35.0, 1.1), "sphere": _tilted(20.0, 1.05),
                  "torus": _tilted(-55.0, 1.45)}
CAMERA = Camera(eye=(0.0, 0.0, 3.2), near=0.5, far=20.0)


def camera_for(size) -> Camera:
    """Keeps the surface in view whatever the aspect ratio (the field of view widens on
    narrow viewports)."""
    aspect = size[0] / size[1]
    half_tan = math.tan(math.radians(22.5)) / min(1.0, aspect)
    return Camera(CAMERA.eye, fov_y_degrees=2 * math.degrees(math.atan(half_tan)),
                  near=CAMERA.near, far=CAMERA.far)


def light_towards(azimuth: float, elevation: float, time: float) -> tuple[float, float, float]:
    """Towards the light: from the upper left at time 0 and azimuth 0, orbiting at 20
    degrees a second."""
    azimuth = math.radians(135.0 + azimuth + 20.0 * time)
    up = math.radians(elevation)
    return (math.cos(up) * math.cos(azimuth), math.cos(up) * math.sin(azimuth), math.sin(up))


def surface_draw(surface: str, heights: ImageTexture, normals: ImageTexture, sampler: Sampler,
                 lighting: Lighting, mesh: Mesh | None = None) -> Draw:
    """One of the surfaces (or `mesh` in the sphere's place) with the bump shader: heights
    on unit 0, the normal map on 1."""
    repeats = SURFACE_REPEATS[surface] if mesh is None else (1.0, 1.0)
    return bump_draw(SURFACES[surface]() if mesh is None else mesh, SURFACE_MODELS[surface],
                     repeats, heights, normals, sampler, lighting, closed=surface != "quad")


def bump_draw(mesh: Mesh, model, repeats, heights: ImageTexture, normals: ImageTexture,
              sampler: Sampler, lighting: Lighting, closed: bool = True) -> Draw:
    """Any mesh with the bump shader, the textures repeated `repeats` (u, v) times; a closed
    one culls its back faces."""
    units = (TextureUnit(heights, sampler, uv_transform=(*repeats, 0.0, 0.0)),
             TextureUnit(normals, sampler))
    material = Material(units, cull_back_faces=closed, shader="bump", lighting=lighting)
    return Draw(mesh, material, model)


def preview_frame(heights: ImageTexture, normals: ImageTexture, size) -> Frame:
    """`texlab normalmap --preview`: a normal map (OpenGL convention) lit on the sphere, the
    light low from the upper left so that its bumps cast the most shading."""
    lighting = Lighting(method="normal-map", albedo=ALBEDO, ambient=TERMS["all"][0],
                        diffuse=TERMS["all"][1], specular=TERMS["all"][2])
    draw = surface_draw("sphere", heights, normals, LINEAR, lighting)
    light = light_towards(*LIGHTS["low"], 0.0)
    return Frame(camera_for(size), (draw,), lights=(Light((*light, 0.0)),),
                 clear_color=BACKGROUND)


def preview_textures(maps: normalmap.Maps, recipe: normalmap.Recipe):
    """The tool's height and normal maps as 8-bit textures for preview_frame: 16-bit maps
    rounded to 8 bits, DirectX's green turned back up."""
    rgb = eight_bit(maps.normal[..., :3]).copy()
    if recipe.convention == "directx":
        rgb[..., 1] = 255 - rgb[..., 1]
    opaque = np.full(rgb.shape[:2], 255, np.uint8)
    return (ImageTexture(grey_rgba(maps.height), label="heights"),
            ImageTexture(np.dstack([rgb, opaque]), label="normals"))


def eight_bit(image: np.ndarray) -> np.ndarray:
    """An 8- or 16-bit map as 8 bits, rounded to nearest."""
    return image if image.dtype == np.uint8 else ((image.astype(np.uint32) + 128) // 257
                                                  ).astype(np.uint8)


def grey_rgba(image: np.ndarray) -> np.ndarray:
    """A grey 8- or 16-bit map as opaque RGBA8."""
    grey = eight_bit(image)
    return np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)
