"""The lightmaps technique on a scene from a file (`--scene FILE.glb`): the scene drawn with
the second UV set and the lightmap `texlab bake --scene FILE.glb` made, in the room's modes.

The scene's materials are plain colours (the albedo the bake used), so its "surface
texture" is one white texel modulated by the albedo as the vertex colour: texture = rho,
lightmap = H, both = rho H. The camera frames the scene's bounding box from its +z side,
looking in (back faces culled, so a closed room shows its inside).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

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
    TexEnvStage,
    TextureUnit,
)
from app.errors import UsageError

WHITE = ImageTexture(np.full((1, 1, 4), 255, np.uint8), label="white")


@dataclass(frozen=True, eq=False)
class BakedScene:
    """A scene and its bake: the mesh on uv2 (albedo as vertex colours), the lightmap and
    its overbright half, the camera and the emitters' centre (the dynamic mode's light)."""

    mesh: Mesh
    lightmap: ImageTexture
    overbright: ImageTexture
    camera: Camera
    light_centre: tuple[float, float, float]


def load(scene_path: Path, folder: Path | None = None) -> BakedScene:
    """The scene and the bake in `folder` (default: FILE-lightmap/ beside it), one line if
    it has not been baked."""
    from app.lightmap import scenebake

    folder = folder or scenebake.default_folder(scene_path)
    missing = [name for name in scenebake.FILES if not (folder / name).is_file()]
    if missing:
        raise UsageError(f"{scene_path}: no bake in {folder}/ (run: texlab bake --scene "
                         f"{scene_path})")
    parameters = scenebake.read_parameters(folder)
    scene = scenebake.read_scene(scene_path, parameters.get("emission_scale", 1.0))
    unwrap = np.load(folder / "uv2.npz")
    vertex, faces, uv = unwrap["vertex"], unwrap["faces"], unwrap["uv"]
    if len(faces) != len(scene.faces) or vertex.max() >= len(scene.positions):
        raise UsageError(f"{folder}: baked for another version of {scene_path} (bake again)")
    colours = np.ones((len(uv), 4))
    colours[faces.ravel(), :3] = np.repeat(scene.albedo, 3, axis=0)
    normals = np.zeros((len(uv), 3))
    normals[faces.ravel()] = np.repeat(scene.normals, 3, axis=0)
    positions = scene.positions[vertex]
    mesh = Mesh.build(positions, faces, uv, normals=normals, colors=colours,
                      label=scene_path.name)
    irradiance = np.load(folder / "irradiance.npy")
    lights = scene.emission.max(axis=1) > 0
    centre = scene.corners[lights].reshape(-1, 3).mean(axis=0)
    return BakedScene(mesh, _texture("lightmap", irradiance),
                      _texture("lightmap-overbright", irradiance / 2.0), _frame_camera(positions),
                      tuple(float(c) for c in centre - np.array([0.0, 0.05, 0.0])))


def _texture(label: str, values: np.ndarray) -> ImageTexture:
    rgb = np.floor(np.clip(values, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    return ImageTexture(np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)],
                                       axis=2), label=label)


def _frame_camera(positions: np.ndarray) -> Camera:
    low, high = positions.min(axis=0), positions.max(axis=0)
    centre, extent = (low + high) / 2, float(np.max(high - low))
    eye = (centre[0], centre[1] + 0.05 * extent, high[2] - 0.05 * extent)
    return Camera(eye=tuple(float(e) for e in eye),
                  target=tuple(float(c) for c in (centre[0], centre[1] - 0.1 * extent, low[2])),
                  fov_y_degrees=72.0, near=0.02 * extent, far=4.0 * extent)


def frame(baked: BakedScene, state, times_two, density) -> Frame:
    mode = state["mode"]
    albedo = TextureUnit(WHITE, Sampler("NEAREST", "NEAREST"), TexEnvStage("MODULATE"))
    sampler = Sampler(state["filter"], state["filter"], "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
    if mode == "texture":
        units = (albedo,)
    elif mode == "lightmap":
        units = (TextureUnit(baked.lightmap, sampler, TexEnvStage("REPLACE"), uv_set=1),)
    elif mode == "both":
        units = (albedo, TextureUnit(baked.lightmap, sampler, TexEnvStage("MODULATE"),
                                     uv_set=1))
    elif mode == "overbright":
        units = (albedo, TextureUnit(baked.overbright, sampler,
                                     TexEnvStage("COMBINE", combine=times_two), uv_set=1))
    elif mode == "density":
        units = (TextureUnit(density, Sampler("NEAREST", "NEAREST", "CLAMP_TO_EDGE",
                                              "CLAMP_TO_EDGE"), TexEnvStage("REPLACE"),
                             uv_set=1),)
    else:  # dynamic: per-pixel light from a point at the emitters, no global illumination
        lighting = Lighting(albedo=(1.0, 1.0, 1.0), ambient=0.08, diffuse=0.92, specular=0.0,
                            albedo_texture=True)
        material = Material((albedo,), cull_back_faces=True, shader="bump", lighting=lighting)
        return Frame(baked.camera, (Draw(baked.mesh, material),),
                     lights=(Light((*baked.light_centre, 1.0)),), clear_color=(0, 0, 0, 1))
    return Frame(baked.camera, (Draw(baked.mesh, Material(units, cull_back_faces=True)),),
                 clear_color=(0.0, 0.0, 0.0, 1.0))


@memo(size=2)  # drawn every frame: built (and its digest taken) once
def density_checker(size: tuple[int, int]) -> ImageTexture:
    width, height = size
    y, x = np.mgrid[0:height, 0:width]
    pixels = np.where(((x + y) % 2 == 0)[..., None], (235, 235, 225, 255),
                      (120, 120, 115, 255)).astype(np.uint8)
    return ImageTexture(pixels, label="density")
