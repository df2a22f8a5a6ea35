"""The lightmaps technique on a scene from a file (`--scene FILE.glb`): the scene drawn with
the second UV set and the lightmap `texlab bake --scene FILE.glb` made, in the room's modes.

One draw per material. Unit 0 holds its surface: the base colour texture on the first UV
set (the same bytes the bake read, RGBA8 with no sRGB decoding, trilinear with hardware
mipmaps, repeated as glTF's default sampler is), MODULATE the base colour factor as the
vertex colour; a material without a texture is one white texel times its colour. Unit 1
holds the lightmap on the second UV set, as in the room: texture = rho, lightmap = H, both
= rho H (MODULATE), overbright = rho H/2 x 2 (COMBINE, RGB_SCALE 2). floor=plain draws each
texture as its mean (the colour a bake without textures used). The camera frames the
scene's bounding box from its +z side, looking in (back faces culled, so a closed room
shows its inside).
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
    Material,
    Mesh,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.errors import UsageError

WHITE = ImageTexture(np.full((1, 1, 4), 255, np.uint8), label="white")
WHITE_SAMPLER = Sampler("NEAREST", "NEAREST")
SURFACE_SAMPLER = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR")  # as the room's; REPEAT: glTF's


@dataclass(frozen=True, eq=False)
class Part:
    """The triangles of one material: the mesh (uv: the first set, uv2: the lightmap's;
    the vertex colour: the base colour factor, or the albedo where there is no texture),
    its base colour texture (None: none), that texture's mean (floor=plain), and the
    vertex colour as one RGB (the dynamic mode's albedo, which replaces the vertex colour)."""

    mesh: Mesh
    texture: ImageTexture | None
    mean: ImageTexture | None
    colour: tuple[float, float, float]


@dataclass(frozen=True, eq=False)
class BakedScene:
    """A scene and its bake: its parts (one per material), the lightmap and its overbright
    half, the camera and the emitters' centre (the dynamic mode's light)."""

    parts: tuple[Part, ...]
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
    positions = scene.positions[vertex]
    irradiance = np.load(folder / "irradiance.npy")
    lights = scene.emission.max(axis=1) > 0
    centre = scene.corners[lights].reshape(-1, 3).mean(axis=0)
    return BakedScene(_parts(scene, vertex, faces, uv, scene_path.name),
                      _texture("lightmap", irradiance),
                      _texture("lightmap-overbright", irradiance / 2.0), _frame_camera(positions),
                      tuple(float(c) for c in centre - np.array([0.0, 0.05, 0.0])))


def _parts(scene, vertex: np.ndarray, faces: np.ndarray, uv2: np.ndarray,
            label: str) -> tuple[Part, ...]:
    """One Part per material that has triangles, each with its own vertices (the unwrap's
    vertices it uses: uv2 there, the scene vertex's first-set uv)."""
    owner = np.zeros(len(faces), np.int64) if scene.material is None else scene.material
    materials = scene.materials or (None,)
    normals = scene.normals
    parts = []
    for index, material in enumerate(materials):
        chosen = np.flatnonzero(owner == index)
        if len(chosen) == 0:
            continue
        used, local = np.unique(faces[chosen], return_inverse=True)
        local = local.reshape(-1, 3)
        textured = material is not None and material.texture is not None
        colours = np.ones((len(used), 4))
        if textured:  # texture x factor, as the bake's texel albedo
            colours[:, :3] = material.factor
        else:  # the triangle's albedo (one per material: its mean)
            colours[local.ravel(), :3] = np.repeat(scene.albedo[chosen], 3, axis=0)
        vertex_normals = np.zeros((len(used), 3))
        vertex_normals[local.ravel()] = np.repeat(normals[chosen], 3, axis=0)
        first = scene.uv[vertex[used]] if textured else np.zeros((len(used), 2))
        mesh = Mesh.build(scene.positions[vertex[used]], local, first, normals=vertex_normals,
                          colors=colours, uv2=uv2[used], label=f"{label}:{index}")
        texture = mean = None
        if textured:
            rgb = material.texture
            alpha = np.full((*rgb.shape[:2], 1), 255, np.uint8)
            texture = ImageTexture(np.concatenate([rgb, alpha], axis=2), mipmaps="hardware",
                                   label=f"{label}:base{index}")
            average = np.round(rgb.reshape(-1, 3).mean(axis=0)).astype(np.uint8)
            mean = ImageTexture(np.array([[[*average, 255]]], np.uint8),
                                label=f"{label}:plain{index}")
        parts.append(Part(mesh, texture, mean, tuple(float(c) for c in colours[0, :3])))
    return tuple(parts)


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


def frame(baked: BakedScene, state, lightmapped, density) -> Frame:
    """The scene in the state's mode, each part's material made by `lightmapped` (the
    lightmaps technique's, which the room's surfaces are made by too)."""
    mode = state["mode"]
    lights = ()
    if mode == "dynamic":  # per-pixel light from a point at the emitters, no global light
        lights = (Light((*baked.light_centre, 1.0)),)
    draws = tuple(Draw(part.mesh, _material(part, baked, state, lightmapped, density))
                  for part in baked.parts)
    return Frame(baked.camera, draws, lights=lights, clear_color=(0.0, 0.0, 0.0, 1.0))


def _material(part: Part, baked: BakedScene, state, lightmapped, density) -> Material:
    if part.texture is None:
        surface = TextureUnit(WHITE, WHITE_SAMPLER, TexEnvStage("MODULATE"))
    elif state["floor"] == "plain":
        surface = TextureUnit(part.mean, WHITE_SAMPLER, TexEnvStage("MODULATE"))
    else:
        surface = TextureUnit(part.texture, SURFACE_SAMPLER, TexEnvStage("MODULATE"))
    # dynamic: the lit albedo is the texel times the shader's albedo (not the vertex
    # colour's): the part's colour
    return lightmapped(state, surface,
                       lambda overbright: baked.overbright if overbright else baked.lightmap,
                       lambda: density, part.colour)


@memo(size=2)  # drawn every frame: built (and its digest taken) once
def density_checker(size: tuple[int, int]) -> ImageTexture:
    width, height = size
    y, x = np.mgrid[0:height, 0:width]
    pixels = np.where(((x + y) % 2 == 0)[..., None], (235, 235, 225, 255),
                      (120, 120, 115, 255)).astype(np.uint8)
    return ImageTexture(pixels, label="density")
