"""Meshes and seams: where texture edges meet, and how to hide them.

- wall: a photo tiled 2 x 2 shows its borders, because its right edge does not continue
  into its left one. Beside it, the same photo made seamless by `texlab seamless`; the
  overlay draws the tile borders.
- cube: six materials in one texture atlas. Each face maps its own region, so every cube
  edge is a UV seam. Without gutters, bilinear filtering and, much more, the coarse mipmap
  levels average texels across region borders: the neighbour's colour bleeds along the
  edges. Gutters filled by dilation keep it out until the levels get coarser than them.
  Far away, the cube is small; beside it the same cube is drawn 8 times larger with a LOD
  bias of +3, so it reads the very levels the small one reads, where the bleeding can be
  seen.
- sphere: the longitude seam, where u wraps from 1 back to 0. With its own vertices and
  REPEAT, bilinear filtering blends the last texel column into the first as everywhere
  else; CLAMP_TO_EDGE stops at the edge texels and shows a hard line. A welded seam (the
  last strip sharing the first column's u = 0 vertices) squeezes the whole texture into one
  strip, backwards.
"""

from __future__ import annotations

import colorsys

import numpy as np
from pyglm import glm

from app import textures
from app.core.geometry import cube, rectangle, sphere
from app.core.memo import memo
from app.core.scene import (
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Inset,
    Material,
    Mesh,
    Sampler,
    TexEnvStage,
    TextureUnit,
    model_tuple,
)
from app.imaging.atlas import pack
from app.imaging.io import asset_photo
from app.techniques.base import Inputs, Option, State, Technique
from app.techniques.canvas import Canvas, label_inset
from app.techniques.tolerances import Cap, Rule, Rules, Tolerance
from app.tools import seamless

BACKGROUND = (26 / 255, 28 / 255, 34 / 255, 1.0)  # whole 8-bit steps: no rounding ties
TILES = 2  # per side of each wall
PHOTOS = ("gravel", "brick-wall", "image")
# The atlas's cells, row by row (3 x 2), and the cell of each cube face (+z, +x, -z, -x, +y,
# -y). The visible faces' edges border cells of other colours in the atlas than on the cube.
ATLAS_MATERIALS = ("checker", "decal", "normal-map", "pebbles", "bricks", "pixel-art")
FACE_CELLS = (4, 0, 3, 5, 2, 1)
ATLAS_CELL = 128
GUTTER = 8  # texels: mipmap levels 0 to 3 stay clean
OVERLAY = (1.0, 0.85, 0.2)
CUBE_DISTANCE = {"near": 3.6, "far": 38.4}
MAGNIFIER = 8  # the far cube's magnified copy: 8x larger, LOD bias log2(8) = 3


def _scene(name):
    return lambda state: state["scene"] == name


OPTIONS = (
    Option("scene", ("wall", "cube", "sphere"), "wall", "c",
           "a tiled photo raw and made seamless, an atlas on a cube, or a sphere's seam",
           gl=lambda v: {"wall": f"GL_REPEAT, {TILES} x {TILES} tiles",
                         "cube": "one atlas, six regions",
                         "sphere": "u wraps at the longitude seam"}[v]),
    Option("photo", PHOTOS, "gravel", "t", "the photo tiled: gravel, a brick wall shot "
           "at an angle (its shading and its lines both jump; periodic fixes the shading), or "
           "your image (--texture FILE; pebbles when none is given)",
           gl=lambda v: "--texture FILE" if v == "image" else f"assets/photos/{v}.png",
           used_when=_scene("wall")),
    Option("method", seamless.METHODS, "periodic", "m",
           "how the right wall was made seamless: periodic + smooth decomposition, or a "
           "crossfade with the half-offset copy", gl=lambda v: f"texlab seamless --method {v}",
           used_when=_scene("wall")),
    Option("overlay", ("off", "on"), "off", "o", "the tile borders as lines",
           gl=lambda v: "u, v = whole numbers" if v == "on" else "none",
           used_when=_scene("wall")),
    Option("gutter", ("off", "on"), "off", "g",
           f"atlas regions packed edge to edge, or with {GUTTER}-texel gutters filled by "
           "dilating each region", gl=lambda v: f"gutter {GUTTER if v == 'on' else 0} texels",
           used_when=_scene("cube")),
    Option("filter", ("LINEAR", "LINEAR_MIPMAP_LINEAR"), "LINEAR_MIPMAP_LINEAR", "f",
           "bilinear on level 0 only, or trilinear over the mipmaps",
           gl=lambda v: f"GL_TEXTURE_MIN_FILTER = GL_{v}", used_when=_scene("cube")),
    Option("distance", tuple(CUBE_DISTANCE), "far", "d",
           "the cube near or far: far reads coarser mipmap levels, which bleed more",
           gl=lambda v: f"eye at {CUBE_DISTANCE[v]:g}", used_when=_scene("cube")),
    Option("wrap", ("REPEAT", "CLAMP_TO_EDGE"), "REPEAT", "w",
           "what bilinear filtering does at u = 0 / 1: wrap into the other edge, or clamp",
           gl=lambda v: f"GL_TEXTURE_WRAP_S = GL_{v}", used_when=_scene("sphere")),
    Option("seam", ("split", "welded"), "split", "s",
           "the seam with its own vertices at u = 1, or welded to the u = 0 ones",
           gl=lambda v: "u = 1 vertices of their own" if v == "split" else
           "last strip reuses u = 0: u runs backwards", used_when=_scene("sphere")),
)


class Seams(Technique):
    name = "seams"
    title = "Seams"
    summary = "tiled raw vs seamless, atlas bleeding across UV seams, the sphere's seam"
    options = OPTIONS
    image_option = {"photo": "image"}
    showcase = (
        {},
        {"overlay": "on"},
        {"method": "crossfade"},
        {"photo": "brick-wall"},
        {"scene": "cube", "gutter": "off"},
        {"scene": "cube", "gutter": "on"},
        {"scene": "sphere", "wrap": "CLAMP_TO_EDGE"},
        {"scene": "sphere", "seam": "welded"},
    )
    tolerances = Rules(
        Rule({"model": "llvmpipe"}, Tolerance(
            0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                     "modelled exactly (measured: 0 LSB outside ties in all 16 states); weight "
                     "steps within the error bounds are ties (up to 31% on the near cube)")),
        Rule({"scene": "sphere"}, Tolerance(
            1, 0.02, "the 16 x 8 texture is magnified: 8-bit fixed-point bilinear against float64, "
                     "one step (measured: max 1)")),
        Rule({"scene": "cube", "filter": "LINEAR"}, Tolerance(
            1, 0.08, "8-bit fixed-point bilinear against float64 on level 0: one step (measured: "
                     "max 1)")),
        default=Tolerance(
            5, 0.05, "trilinear: the weight between two levels is frac(lambda), and llvmpipe's "
                     "lambda is up to 0.043 from log2 (measured: max 4 LSB, 96.9% within 1, "
                     "99.8% within 2)", min_within_1=0.95, min_within_2=0.99))
    caps = Rules(
        default=Cap(
            0.40, "the near cube's gravel, trilinear: lambda anywhere in its spec range reaches "
                  "a whole level, and the levels of a high-contrast texture differ widely "
                  "(measured: up to 31%)"))

    draws_mesh_files = True

    def build(self, state: State, inputs: Inputs) -> Frame:
        if self.model is not None and state["scene"] == "cube":
            return model_atlas(state, inputs, self.model)
        return SCENES[state["scene"]](state, inputs)


# -- the wall --------------------------------------------------------------------------------

WALL_SAMPLER = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR")


def wall(state: State, inputs: Inputs) -> Frame:
    """Two walls side by side in pixel space: the raw photo, and the seamless one."""
    size = inputs.size
    side = min(size[0] * 0.46, size[1] * 0.82)
    canvas = Canvas(size, size[0] / 2, size[1] / 2, size[1] / 2)
    gap = size[0] * 0.02
    bottom = (size[1] - side) / 2 - size[1] * 0.04
    photo, method = state["photo"], state["method"]
    draws, borders = [], []
    raw = photo_texture(photo, inputs.user_texture)
    for index, (texture, name) in enumerate(((raw, "RAW"),
                                             (seamless_photo(raw, method), method.upper()))):
        left = size[0] / 2 - side - gap / 2 if index == 0 else size[0] / 2 + gap / 2
        unit = TextureUnit(texture, WALL_SAMPLER, TexEnvStage("REPLACE"),
                           uv_transform=(TILES, TILES, 0.0, 0.0))
        wall_quad = rectangle(left, bottom, left + side, bottom + side)
        draws.append(Draw(wall_quad, Material((unit,))))
        draws.append(canvas.label(name, (left, bottom + side), (0, 6)))
        for k in range(1, TILES):  # the inner tile borders, where the copies meet
            x, y = left + side * k / TILES, bottom + side * k / TILES
            borders += [((x, bottom), (x, bottom + side)), ((left, y), (left + side, y))]
    if state["overlay"] == "on":
        draws.append(canvas.lines(borders, (*OVERLAY, 1.0), 1.0))
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


def photo_texture(name: str, user_texture: ImageTexture | None) -> ImageTexture:
    if name == "image":
        return mipmapped(textures.user_image(user_texture))
    return raw_photo(name)


@memo(size=2)
def raw_photo(name: str) -> ImageTexture:
    return ImageTexture(asset_photo(name), mipmaps="hardware", label=name)


@memo(size=2)
def mipmapped(image: ImageTexture) -> ImageTexture:
    return ImageTexture(image.pixels, mipmaps="hardware", label=image.label)


@memo(size=4)
def seamless_photo(raw: ImageTexture, method: str) -> ImageTexture:
    pixels = seamless.make_seamless(raw.pixels, method)
    return ImageTexture(pixels, mipmaps="hardware", label=f"{raw.label}:{method}")


# -- the atlas on a cube -----------------------------------------------------------------------

def atlas_cube(state: State, inputs: Inputs) -> Frame:
    """The cube; far away, also its magnified copy on the right, reading the same levels."""
    return _near_or_magnified(state, inputs.size, CUBE_DISTANCE[state["distance"]],
                              lambda *view: _cube_frame(state, *view))


def _near_or_magnified(state: State, size, distance: float, view) -> Frame:
    """view(size, distance, shift_x, lod_bias) near; far, the same on the left third and,
    on the right, 8 times nearer with a LOD bias of +3: the same mipmap levels, large."""
    if state["distance"] == "near":
        return view(size, distance, 0.0, 0.0)
    width, height = size
    left_width = (width // 3) & ~1  # insets start on even pixels (2 x 2 quads)
    frame = view(size, distance, -width / 3, 0.0)
    magnified = view((width - left_width, height), distance / MAGNIFIER,
                     0.0, float(np.log2(MAGNIFIER)))
    insets = (Inset(magnified, (left_width, 0, width - left_width, height)),
              label_inset(f"X{MAGNIFIER}  LOD BIAS +{np.log2(MAGNIFIER):g}", left_width + 6,
                          height, BACKGROUND))
    return Frame(frame.camera, frame.draws, clear_color=BACKGROUND, insets=insets)


def _cube_frame(state: State, size, distance: float, shift_x: float, lod_bias: float) -> Frame:
    """The atlas cube seen from `distance`, `shift_x` pixels off centre, its sampler biased."""
    gutter = GUTTER if state["gutter"] == "on" else 0
    texture, regions = atlas(gutter)
    sampler = Sampler(state["filter"], "LINEAR", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE",
                      lod_bias=lod_bias)
    return _object_frame(size, atlas_mesh(regions), TextureUnit(texture, sampler,
                                                                TexEnvStage("REPLACE")),
                         distance, shift_x, near=0.5)


def _object_frame(size, mesh: Mesh, unit: TextureUnit, distance: float, shift_x: float,
                  near: float) -> Frame:
    """`mesh` turned by CUBE_MODEL, seen from `distance`, `shift_x` pixels off centre."""
    fov = _fov(size, 45.0)
    # Off centre by shifting the eye and target sideways: the same view, moved on screen.
    world_per_pixel = 2 * distance * np.tan(np.radians(fov / 2)) / size[1]
    offset = -shift_x * world_per_pixel
    camera = Camera(eye=(offset, 0.0, distance), target=(offset, 0.0, 0.0), near=near,
                    far=distance + 5.0, fov_y_degrees=fov)
    draw = Draw(mesh, Material((unit,), cull_back_faces=True), CUBE_MODEL)
    return Frame(camera, (draw,), clear_color=BACKGROUND)


CUBE_MODEL = model_tuple(glm.rotate(glm.radians(28.0), glm.vec3(1, 0, 0))
                         * glm.rotate(glm.radians(-35.0), glm.vec3(0, 1, 0)))


@memo(size=2)
def atlas(gutter: int) -> tuple[ImageTexture, tuple]:
    images = [textures.shipped(name).pixels for name in ATLAS_MATERIALS]
    packed = pack(images, columns=3, cell=ATLAS_CELL, gutter=gutter)
    return ImageTexture(packed.pixels, mipmaps="hardware", label="atlas"), packed.regions


@memo(size=4)
def atlas_mesh(regions) -> Mesh:
    """The cube with face k's (u, v) squeezed into region k of the atlas."""
    base = cube()
    uv = base.uv.astype(np.float64).copy()
    for face, cell in enumerate(FACE_CELLS):
        u0, v0, u1, v1 = regions[cell]
        corners = slice(4 * face, 4 * face + 4)
        uv[corners] = np.array([u0, v0]) + uv[corners] * np.array([u1 - u0, v1 - v0])
    return Mesh.build(base.positions, base.indices, uv, normals=base.normals,
                      colors=base.colors, label="cube")


def _fov(size, degrees: float) -> float:
    """The vertical field of view that keeps `degrees` horizontally on tall viewports."""
    aspect = size[0] / size[1]
    if aspect >= 1.0:
        return degrees
    half = np.tan(np.radians(degrees / 2)) / aspect
    return float(np.degrees(2 * np.arctan(half)))


# -- a model's own atlas ----------------------------------------------------------------------

SEAM_COLOUR = (1.0, 0.85, 0.2, 1.0)


def model_atlas(state: State, inputs: Inputs, model) -> Frame:
    """The cube scene with a model from a file (--mesh) in the cube's place, its own texture
    as the atlas: far, with its magnified copy reading the same coarse levels, the bleeding
    at its real UV seams; near, the seams themselves drawn on it (edges whose two faces give
    their shared corners different UVs). gutter=on dilates its charts into the empty texels
    first."""
    texture = model_texture(model, state["gutter"] == "on")
    distance = CUBE_DISTANCE[state["distance"]] / 1.7  # the unit sphere, not the cube's corners

    def view(size, at, shift_x, lod_bias):
        sampler = Sampler(state["filter"], "LINEAR", "REPEAT", "REPEAT", lod_bias=lod_bias)
        return _object_frame(size, model.mesh, TextureUnit(texture, sampler,
                                                           TexEnvStage("REPLACE")),
                             at, shift_x, near=0.3)

    frame = _near_or_magnified(state, inputs.size, distance, view)
    if state["distance"] != "near":
        return frame
    seams = Draw(seam_strips(model.mesh, _eye_in_model(distance)), Material(), CUBE_MODEL)
    return Frame(frame.camera, (*frame.draws, seams), clear_color=BACKGROUND)


def _eye_in_model(distance: float) -> tuple:
    inverse = glm.inverse(glm.mat4(*CUBE_MODEL))
    return tuple(glm.vec3(inverse * glm.vec4(0.0, 0.0, distance, 1.0)))


def model_texture(model, gutter: bool) -> ImageTexture:
    """The model's texture with hardware mipmaps (a grey checker where it has none); with
    `gutter`, its charts dilated GUTTER texels into the texels no triangle covers."""
    return _charted_texture(model.mesh, model.texture or textures.shipped("checker"), gutter)


@memo(size=2)  # one model at a time, with and without gutters
def _charted_texture(mesh: Mesh, source: ImageTexture, gutter: bool) -> ImageTexture:
    from app.imaging.uvraster import dilate, rasterise

    pixels = source.pixels
    if gutter:
        height, width = pixels.shape[:2]
        covered = rasterise(mesh.uv.astype(np.float64) % 1.0, mesh.indices,
                            (width, height)).covered
        pixels = np.round(dilate(pixels, covered, GUTTER)).astype(np.uint8)
        pixels[..., 3] = 255
    return ImageTexture(pixels, mipmaps="hardware", label=source.label)


def uv_seams(mesh: Mesh) -> np.ndarray:
    """The mesh's UV seams: edges (E x 2 vertex indices) whose two ends, as points in space,
    carry different UVs on the faces either side (the corners are split vertices). Points
    are the same to 5 decimals, UVs to 6. Integer keys and one sort, no np.unique over rows
    (a million triangles' three million edges: seconds that way, a fraction of one here)."""
    point = _welded(mesh.positions)
    faces = mesh.indices.astype(np.int64)
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    flip = point[edges[:, 0]] > point[edges[:, 1]]
    edges[flip] = edges[flip][:, ::-1]  # each edge from its lower point to its higher
    pair = point[edges[:, 0]] * (int(point.max()) + 1) + point[edges[:, 1]]
    uv = np.rint(mesh.uv.astype(np.float64) * 1e6).astype(np.int64)
    order = np.argsort(pair, kind="stable")
    starts = np.flatnonzero(np.diff(pair[order], prepend=-1))  # each pair's first edge
    group = np.cumsum(np.diff(pair[order], prepend=-1) != 0) - 1
    ends = edges[order]
    first = ends[starts][group]  # the edge each one is compared with: its pair's first
    differs = np.any(uv[ends[:, 0]] != uv[first[:, 0]], axis=1) | \
        np.any(uv[ends[:, 1]] != uv[first[:, 1]], axis=1)
    seam = np.bincount(group, differs, minlength=len(starts)) > 0
    return ends[starts[seam]]


def _welded(positions: np.ndarray) -> np.ndarray:
    """Per vertex, the index of its point: vertices at the same place to 5 decimals share
    one (a point written twice, once per UV it carries)."""
    steps = np.rint(positions.astype(np.float64) * 1e5).astype(np.int64)
    steps -= steps.min(axis=0) if len(steps) else 0
    sides = steps.max(axis=0) + 1 if len(steps) else np.ones(3, np.int64)
    if float(sides[0]) * float(sides[1]) * float(sides[2]) < 2.0 ** 62:  # one int64 key
        key = (steps[:, 0] * sides[1] + steps[:, 1]) * sides[2] + steps[:, 2]
        return np.unique(key, return_inverse=True)[1].ravel()
    return np.unique(steps, axis=0, return_inverse=True)[1].ravel()


@memo(size=1)  # one model at a time, seen from one eye
def seam_strips(mesh: Mesh, eye) -> Mesh:
    """The seams as thin strips turned towards the eye, a hair off the surface."""
    from app.core.geometry import facing_strips

    edges = uv_seams(mesh)
    lift = mesh.normals[edges].mean(axis=1) * 0.004
    starts, ends = mesh.positions[edges[:, 0]] + lift, mesh.positions[edges[:, 1]] + lift
    return facing_strips(starts, ends, 0.012, SEAM_COLOUR, np.asarray(eye))


# -- the sphere's seam ------------------------------------------------------------------------

def sphere_seam(state: State, inputs: Inputs) -> Frame:
    sampler = Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR", state["wrap"], "CLAMP_TO_EDGE")
    unit = TextureUnit(hue_bands(), sampler, TexEnvStage("REPLACE"))
    welded = state["seam"] == "welded"
    mesh = sphere(shared_seam=welded)
    # u = 0 lies along +x: turned a quarter about y, the seam faces the camera.
    model = model_tuple(glm.rotate(glm.radians(15.0), glm.vec3(1, 0, 0))
                        * glm.rotate(glm.radians(-90.0), glm.vec3(0, 1, 0))
                        * glm.scale(glm.vec3(1.25)))
    camera = Camera(eye=(0.0, 0.0, 3.6), near=0.5, far=10.0,
                    fov_y_degrees=_fov(inputs.size, 45.0))
    draw = Draw(mesh, Material((unit,), cull_back_faces=True), model)
    return Frame(camera, (draw,), clear_color=BACKGROUND)


@memo(size=1)
def hue_bands() -> ImageTexture:
    """16 x 8 texels whose hue goes once round the colour wheel along u, so that the last
    column continues smoothly into the first: only a wrong seam can show."""
    pixels = np.zeros((8, 16, 4), dtype=np.uint8)
    for column in range(16):
        for row in range(8):
            value = 0.45 + 0.55 * (row + 0.5) / 8
            rgb = colorsys.hsv_to_rgb(column / 16, 0.75, value)
            pixels[row, column] = (*(round(255 * c) for c in rgb), 255)
    return ImageTexture(pixels, mipmaps="hardware", label="hue-bands")


SCENES = {"wall": wall, "cube": atlas_cube, "sphere": sphere_seam}
TECHNIQUE = Seams()
