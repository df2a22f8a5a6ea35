"""The lightmap room: its rectangles and materials, its lightmap layout (uv2), and meshes.

A room 4 m wide, 3 m high and 5 m deep, lit by a 1 m square lamp under the ceiling, with a
red wall on the left and a green one on the right (so that colour bleeds onto the floor,
the ceiling and the boxes) and two boxes on the floor. Everything sits on a 0.5 m grid, the
radiosity patches' size (the form factors clip what lies behind a receiver, so the grid is a
convenience, not a requirement).

The lightmap: every rectangle gets its own block of texels, `resolution` per metre, with a
one-texel gutter around it (filled with the block's edge texels, so bilinear filtering at a
block's edge reads its own light), packed in rows into one texture. uv2 maps each
rectangle's corners to its block's outer edges, so texel centres sit at (i + 1/2) / n along
the surface: the points the baker lit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.memo import memo
from app.core.scene import Mesh
from app.imaging.io import asset_image, asset_photo
from app.lightmap import bake_defaults
from app.lightmap.radiosity import Rectangle

WIDTH, HEIGHT, DEPTH = 4.0, 3.0, 5.0
GUTTER = 1  # texels around each lightmap block
DEFAULT_RESOLUTION = bake_defaults.RESOLUTION  # lightmap texels per metre
LAMP_EMISSION = (1.0, 0.94, 0.84)  # warm white; the bake's exposure scales the whole map

# name, origin, edge_u, edge_v (normal = edge_u x edge_v, into the room), material,
# texture repeats along (u, v).
SURFACES = (
    ("floor", (0, 0, DEPTH), (WIDTH, 0, 0), (0, 0, -DEPTH), "floor", (4, 5)),
    ("ceiling", (0, HEIGHT, 0), (WIDTH, 0, 0), (0, 0, DEPTH), "plaster", (2, 2.5)),
    ("back", (0, 0, 0), (WIDTH, 0, 0), (0, HEIGHT, 0), "bricks", (4, 3)),
    ("front", (WIDTH, 0, DEPTH), (-WIDTH, 0, 0), (0, HEIGHT, 0), "plaster", (2, 1.5)),
    ("left", (0, 0, DEPTH), (0, 0, -DEPTH), (0, HEIGHT, 0), "red", (2.5, 1.5)),
    ("right", (WIDTH, 0, 0), (0, 0, DEPTH), (0, HEIGHT, 0), "green", (2.5, 1.5)),
    ("lamp", (1.5, HEIGHT - 0.02, 2.0), (1, 0, 0), (0, 0, 1), "lamp", (1, 1)),
)
# Boxes: x range, z range, height, material.
BOXES = (((0.5, 1.5), (1.0, 2.0), 1.5, "box-bricks"), ((2.5, 3.5), (2.5, 3.5), 1.0, "box-pebbles"))


@dataclass(frozen=True)
class Surface:
    name: str
    rectangle: Rectangle
    material: str
    repeats: tuple[float, float]


def surfaces(albedos: dict[str, tuple[float, float, float]]) -> tuple[Surface, ...]:
    """Every rectangle of the room with its material's albedo (the lamp emits)."""
    found = []
    for name, origin, edge_u, edge_v, material, repeats in SURFACES + _box_faces():
        emission = LAMP_EMISSION if material == "lamp" else (0.0, 0.0, 0.0)
        albedo = (0.0, 0.0, 0.0) if material == "lamp" else albedos[material]
        found.append(Surface(name, Rectangle(tuple(map(float, origin)), tuple(map(float, edge_u)),
                                             tuple(map(float, edge_v)), albedo, emission),
                             material, repeats))
    return tuple(found)


def _box_faces():
    faces = []
    for index, ((x0, x1), (z0, z1), height, material) in enumerate(BOXES):
        w, d = x1 - x0, z1 - z0
        tag = f"box{index}"
        faces += [
            (f"{tag}-top", (x0, height, z1), (w, 0, 0), (0, 0, -d), material, (w, d)),
            (f"{tag}-front", (x0, 0, z1), (w, 0, 0), (0, height, 0), material, (w, height)),
            (f"{tag}-back", (x1, 0, z0), (-w, 0, 0), (0, height, 0), material, (w, height)),
            (f"{tag}-left", (x0, 0, z0), (0, 0, d), (0, height, 0), material, (d, height)),
            (f"{tag}-right", (x1, 0, z1), (0, 0, -d), (0, height, 0), material, (d, height)),
        ]
    return tuple(faces)


# -- materials ------------------------------------------------------------------------------

TINTS = {"plaster": (0.92, 0.9, 0.86), "red": (0.85, 0.22, 0.18), "green": (0.25, 0.7, 0.3)}
TEXTURES = {"floor": "checker", "bricks": "bricks", "box-bricks": "bricks",
            "box-pebbles": "pebbles"}


@memo(size=16)
def material_pixels(material: str) -> np.ndarray:
    """The surface texture of a material (RGBA8): shipped textures, or plaster (the gravel
    photo, flattened to a faint grain) tinted white, red or green; the lamp is white."""
    if material == "lamp":
        return np.full((4, 4, 4), 255, np.uint8)
    if material in TEXTURES:
        return asset_image(TEXTURES[material])
    grain = asset_photo("gravel")[:256, :256, :1].astype(np.float64) / 255.0
    plaster = (0.88 + 0.24 * (grain - grain.mean())) * np.array(TINTS[material])
    rgb = np.clip(np.round(plaster * 255), 0, 255).astype(np.uint8)
    return np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], axis=2)


def albedos() -> dict[str, tuple[float, float, float]]:
    """Each material's mean colour: the albedo the bake gives its surfaces, so that light
    bounces off the red wall red."""
    names = {s[4] for s in SURFACES + _box_faces()} - {"lamp"}
    return {name: tuple(float(c) for c in material_pixels(name)[..., :3].mean(axis=(0, 1))
                        / 255.0) for name in sorted(names)}


# -- the lightmap layout ---------------------------------------------------------------------

@dataclass(frozen=True)
class Layout:
    """Per rectangle, its block: (left, top) of the texels inside the gutter, and the block's
    texel counts along u and v; and the atlas size (width, height)."""

    blocks: tuple[tuple[int, int, int, int], ...]
    size: tuple[int, int]

    def uv2(self, index: int, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Lightmap coordinates of surface points (s, t in 0..1), v up."""
        left, top, count_u, count_v = self.blocks[index]
        width, height = self.size
        u = (left + s * count_u) / width
        v = 1.0 - (top + (1.0 - t) * count_v) / height
        return np.stack([u, v], axis=-1)


@memo(size=8)
def layout(resolution: int = DEFAULT_RESOLUTION) -> Layout:
    """Blocks packed in rows (tallest first) into a texture whose width is a power of two."""
    counts = [tuple(max(1, round(length * resolution)) for length in s.rectangle.size)
              for s in surfaces(_GREY)]
    area = sum((u + 2 * GUTTER) * (v + 2 * GUTTER) for u, v in counts)
    width = 1 << int(np.ceil(np.log2(np.sqrt(area * 1.3))))
    if max(u for u, _ in counts) + 2 * GUTTER > width:
        width = 1 << int(np.ceil(np.log2(max(u for u, _ in counts) + 2 * GUTTER)))
    order = sorted(range(len(counts)), key=lambda k: -counts[k][1])
    blocks: list = [None] * len(counts)
    x = y = row_height = 0
    for k in order:
        u, v = counts[k]
        if x + u + 2 * GUTTER > width:
            x, y, row_height = 0, y + row_height, 0
        blocks[k] = (x + GUTTER, y + GUTTER, u, v)
        x += u + 2 * GUTTER
        row_height = max(row_height, v + 2 * GUTTER)
    height = y + row_height
    return Layout(tuple(blocks), (width, int(np.ceil(height / 4) * 4)))


_GREY = {name: (0.5, 0.5, 0.5) for name in ("floor", "plaster", "bricks", "red", "green",
                                            "box-bricks", "box-pebbles")}


# -- meshes ---------------------------------------------------------------------------------

def meshes(resolution: int = DEFAULT_RESOLUTION) -> dict[str, Mesh]:
    """One mesh per material: its rectangles as quads with uv (the texture, repeated) and uv2
    (the lightmap), normals into the room."""
    return _meshes(resolution)


@memo(size=4)
def _meshes(resolution: int) -> dict[str, Mesh]:
    grouped: dict[str, list] = {}
    plan = layout(resolution)
    corners_s, corners_t = np.array([0.0, 1.0, 1.0, 0.0]), np.array([0.0, 0.0, 1.0, 1.0])
    for index, surface in enumerate(surfaces(_GREY)):
        rect = surface.rectangle
        positions = rect.points(corners_s, corners_t)
        uv = np.stack([corners_s * surface.repeats[0], corners_t * surface.repeats[1]], axis=1)
        parts = grouped.setdefault(surface.material, [])
        parts.append((positions, uv, plan.uv2(index, corners_s, corners_t),
                      np.tile(rect.normal, (4, 1))))
    result = {}
    for material, parts in grouped.items():
        positions = np.concatenate([p[0] for p in parts])
        indices = [(4 * k, 4 * k + 1, 4 * k + 2) for k in range(len(parts))]
        indices += [(4 * k, 4 * k + 2, 4 * k + 3) for k in range(len(parts))]
        result[material] = Mesh.build(positions, indices, np.concatenate([p[1] for p in parts]),
                                      normals=np.concatenate([p[3] for p in parts]),
                                      uv2=np.concatenate([p[2] for p in parts]), label=material)
    return result
