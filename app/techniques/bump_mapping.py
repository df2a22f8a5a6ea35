"""Bump mapping: the lecture's altered surface normal, and the steps beyond it.

Why rough surfaces look rough: their normals change across the bumps. Instead of changing
the geometry, change the normal: from the height map's differences
bU = T(x-1, y) - T(x+1, y), bV = T(x, y-1) - T(x, y+1) (brighter = higher, y up as texture
space), N' = N + bU NU + bV NV with NU, NV the tangent and bitangent. Or read the normal
from a normal map (made by `texlab normalmap`); or shift (u, v) by the height first
(parallax), or march the view ray through the heights (parallax occlusion mapping).

Surfaces: a quad, a sphere, and a torus whose second half mirrors the texture (left-handed
tangent frames there). The light orbits with time; the view shows the lit surface, its
normals as colours, the height map itself (the lecture's 9 x 9 example with its numbers),
or the tangent frames as lines.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from pyglm import glm

from app import textures
from app.core.geometry import facing_strips as _strips
from app.core.geometry import rectangle, sphere
from app.core.memo import memo
from app.core.scene import (
    BUMP_METHODS,
    Draw,
    Frame,
    ImageTexture,
    Inset,
    Light,
    Lighting,
    Material,
    Mesh,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.imaging.procedural import LECTURE_HEIGHTS, LECTURE_STEP
from app.techniques.base import Inputs, Option, Range, State, Technique, Vector
from app.techniques.canvas import Canvas, label_inset, legend_inset
from app.techniques.tolerances import Cap, Rule, Rules, Tolerance
from app.tools import normalmap
from app.tools.preview import (
    ALBEDO,
    BACKGROUND,
    CAMERA,
    LIGHTS,
    LINEAR,
    SURFACE_MODELS,
    SURFACE_REPEATS,
    SURFACES,
    TERMS,
    camera_for,
    light_towards,
    surface_draw,
)

HEIGHTS = {"nine": "lecture-heights", "bricks": "brick-heights", "pebbles": "pebble-heights"}
NEAREST = Sampler("NEAREST", "NEAREST", "REPEAT", "REPEAT")  # the 9 x 9: one normal per texel
# The lecture's slide marks four texels with their (bU, bV): (x, y) with y up.
MARKED = {(3, 7): (0, 0), (5, 7): (4, 0), (5, 5): (2, 2), (3, 2): (-2, -4)}


def _lit(state: State) -> bool:
    return state["view"] in ("lit", "normals")


def _perturbed(state: State) -> bool:
    return _lit(state) and state["method"] != "off"


def _slide_units_matter(state: State) -> bool:
    """The 9 x 9 bumped as the lecture does: where its heights' unit changes the picture."""
    return _lit(state) and state["height"] == "nine" and state["method"] == "bump"


# The 9 x 9 is stored as h * LECTURE_STEP / 255 (4 -> 0.39): its differences are that much
# smaller than the slide's. In the slide's units bU = 4 tilts N' by atan(4) = 76 degrees;
# scaled, by atan(4 * 25 / 255) = 21 degrees.
UNITS = {"scaled": 1.0, "slide": 255.0 / LECTURE_STEP}


def _parallax(state: State) -> bool:
    return _lit(state) and state["method"] in ("parallax", "occlusion")


OPTIONS = (
    Option("surface", ("quad", "sphere", "torus"), "sphere", "o",
           "flat, curved, or curved with a mirrored texture (left-handed tangent frames)",
           gl=lambda v: {"quad": "one tangent frame", "sphere": "frames turn with the surface",
                         "torus": "half the frames left-handed (w = -1)"}[v],
           used_when=lambda s: s["view"] not in ("height", "vectors")),
    Option("height", ("nine", "bricks", "pebbles", "image"), "bricks", "t",
           "the height map: the lecture's 9 x 9, bricks, pebbles, or an image's luminance "
           "(--texture FILE; the pebbles photo when none is given)",
           gl=lambda v: "heights in red, brighter = higher",
           used_when=lambda s: s["view"] not in ("frames", "vectors")),
    Option("method", BUMP_METHODS, "bump", "m",
           "off, bump (the lecture's differences), normal map, parallax, parallax occlusion",
           gl=lambda v: {"off": "N' = N",
                         "bump": "N' = N + s (bU T + bV B), bU = h(x-1) - h(x+1)",
                         "normal-map": "N' = T n.x + B n.y + N n.z, n from the map",
                         "parallax": "uv += V.xy / V.z * (h - 1/2) depth, then bump",
                         "occlusion": "march V through the height layers, then bump"}[v],
           used_when=_lit),
    Option("strength", Range(0, 10, 0.5, grid=(1.0, 3.0)), 1.0, "s",
           "how far the bumps tilt the normal",
           gl=lambda v: f"s = {v:g}", used_when=_perturbed),
    Option("depth", Range(0, 0.2, 0.01), 0.05, "d",
           "parallax scale: how deep the heights reach, in texture coordinates",
           gl=lambda v: f"uv shift up to {v:g} * V.xy / V.z", used_when=_parallax),
    Option("layers", Range(1, 64, 1, log=True, integer=True), 16, "y",
           "parallax occlusion mapping's layers: fewer march faster and show steps",
           gl=lambda v: f"{v} layers of {1 / v:.3g}",
           used_when=lambda s: _lit(s) and s["method"] == "occlusion"),
    Option("light", Vector(2, -180, 180, kind="direction", names=LIGHTS,
                           grid=tuple(LIGHTS.values())), LIGHTS["high"], "l",
           "the light's direction: azimuth (it orbits with time) and elevation in degrees; "
           "low light shows bumps",
           gl=lambda v: f"azimuth {v[0]:g} + 20 t, elevation {v[1]:g} degrees",
           used_when=lambda s: s["view"] == "lit"),
    Option("terms", tuple(TERMS), "all", "i",
           "Blinn-Phong: ambient + diffuse + specular, ambient + diffuse, or specular alone",
           gl=lambda v: "ka + kd (N.L) + ks (N.H)^32" if v == "all" else
           ("ka + kd (N.L)" if v == "diffuse" else "ks (N.H)^32"),
           used_when=lambda s: s["view"] == "lit"),
    Option("view", ("lit", "normals", "height", "frames", "vectors"), "lit", "v",
           "the lit surface, its normals as colours, the height map, the tangent frames, or "
           "the slide's vector diagram for one of the 9 x 9's marked texels",
           gl=lambda v: {"lit": "Blinn-Phong", "normals": "N' * 0.5 + 0.5",
                         "height": "the height map, texel by texel",
                         "frames": "T red, B green, N blue at each vertex",
                         "vectors": "N' = N + bU NU + bV NV, drawn"}[v]),
    Option("units", tuple(UNITS), "scaled", "u",
           "the 9 x 9's heights as stored (h x 25 / 255: bU = 4 tilts N' by 21 degrees), or "
           "in the slide's units, 4 to 10 (bU = 4 tilts N' by 76 degrees)",
           gl=lambda v: "heights h x 25 / 255, as the texture stores them" if v == "scaled"
           else "heights 4 ... 10 as on the slide: s x 255 / 25",
           used_when=lambda s: _slide_units_matter(s) or s["view"] == "vectors"),
    Option("mesh", ("smooth", "displaced"), "smooth", "e",
           "the sphere as it is (bump mapping changes only its normals), or truly displaced: "
           "tessellated finely and each vertex moved out by its height, shaded by its own "
           "normals; the shading matches the bumped sphere, the silhouette does not",
           gl=lambda v: "the sphere's 16 x 8 quads" if v == "smooth" else
           f"{DISPLACED_GRID[0]} x {DISPLACED_GRID[1]} quads, p' = p + d h(u, v) N",
           used_when=lambda s: s["view"] == "lit" and s["method"] == "off"
           and s["surface"] == "sphere"),
    Option("texel", tuple(f"{x},{y}" for x, y in MARKED), "5,7", "k",
           "the marked texel of the 9 x 9 whose N' the vector diagram draws",
           gl=lambda v: f"texel ({v}): (bU, bV) = {MARKED[tuple(map(int, v.split(',')))]}",
           used_when=lambda s: s["view"] == "vectors"),
)


class BumpMapping(Technique):
    name = "bump-mapping"
    title = "Bump mapping"
    summary = "the normal altered by a height map in tangent space, then parallax"
    image_option = {"height": "image"}
    options = OPTIONS
    # Under the spec model the filter's precision is open and bump multiplies it, so those
    # rules are loose and statistical; the exact llvmpipe model is the one that catches
    # mistakes, over every state, on llvmpipe. Elsewhere the grid checks the conformance
    # model (statistical where the normal is perturbed); `texlab compare` runs any model.
    grid_models = ("llvmpipe", "conformance")
    # Every rule counts every pixel (ties too), as the "99.9% within 2 LSB" does.
    # Measured at 128 x 128 over all 763 states.
    tolerances = Rules(
        Rule({"view": ("height", "frames")}, Tolerance(
            1, 1.0, "flat textures and unlit lines: one step of float32 against float64 "
                    "(measured: max 1)", statistical=True)),
        Rule({"method": "off"}, Tolerance(
            1, 1.0, "the interpolated normal lit in float32 and in float64 (measured: max 1)",
            statistical=True)),
        Rule({"model": "llvmpipe", "method": ("bump", "normal-map")}, Tolerance(
            16, 1.0, "llvmpipe's 8-bit filtering modelled exactly: outside the rare samples "
                     "whose 8-bit weight is a tie, equal; such a tie moves bU by 1/255, and "
                     "strength 3 and the (N.H)^32 highlight make that up to 10 steps (measured: "
                     "99.99% within 2 LSB, max 10)", min_within_2=0.999, min_psnr_db=65.0,
            statistical=True)),
        Rule({"model": "llvmpipe"}, Tolerance(
            255, 1.0, "parallax moves (u, v) by the height, and occlusion mapping stops its march "
                      "at the first layer below the surface: at grazing angles a float32 "
                      "difference in the view ray moves the sample to another texel, or the "
                      "march to another layer, a different colour altogether; bounded looser "
                      "than the others (measured: 99.93% within 2 LSB for parallax, 99.85% for "
                      "occlusion, PSNR 47.8 dB or more)", min_within_2=0.998, min_psnr_db=45.0,
            statistical=True)),
        Rule({"method": "normal-map"}, Tolerance(
            255, 1.0, "float bilinear normals against llvmpipe's 8-bit ones: a step in a normal's "
                      "channel, sharpened by the (N.H)^32 highlight (measured: 97.3% within 2 "
                      "LSB, max 8, PSNR 51.4 dB)", min_within_2=0.96, min_psnr_db=48.0,
            statistical=True)),
        default=Tolerance(
            255, 1.0, "the heights' float bilinear samples against llvmpipe's 8-bit ones differ "
                      "by up to a step, and bump differences multiply that by the strength; "
                      "parallax and occlusion move (u, v) by it too (measured: 90.4% within 2 "
                      "LSB or more, PSNR 40.6 dB or more)", min_within_2=0.89, min_psnr_db=39.0,
            statistical=True))
    caps = Rules(
        default=Cap(
            0.75, "lit without perturbation: a vertex may move 1/16 pixel, and with it the "
                  "interpolated normal, which the (N.H)^32 highlight multiplies by 32; the torus "
                  "turns fast (measured: up to 68%)"))
    showcase = (
        {"method": "off"},
        {},
        {"method": "normal-map"},
        {"method": "parallax", "surface": "quad"},
        {"method": "occlusion", "surface": "quad", "strength": 3.0},
        {"surface": "torus", "height": "pebbles", "light": "low"},
        {"view": "height", "height": "nine"},
        {"view": "frames", "surface": "torus"},
        {"view": "normals", "surface": "torus", "height": "pebbles"},
    )

    draws_mesh_files = True

    def build(self, state: State, inputs: Inputs) -> Frame:
        if state["view"] == "height":
            return height_view(state, inputs)
        if state["view"] == "vectors":
            return vector_diagram(state, inputs.size)
        surface = state["surface"]
        heights = height_map(state["height"], inputs.user_texture)
        if self.model is not None:
            return model_frame(state, inputs, self.model, heights)
        method = "off" if state["view"] == "frames" else state["method"]
        terms = TERMS[state["terms"]] if state["view"] == "lit" else TERMS["all"]
        strength = float(state["strength"]) * UNITS[state["units"]]
        lighting = Lighting(method=method, strength=strength, albedo=ALBEDO,
                            parallax_depth=float(state["depth"]), layers=state["layers"],
                            ambient=terms[0], diffuse=terms[1], specular=terms[2],
                            output="normals" if state["view"] == "normals" else "lit")
        sampler = NEAREST if state["height"] == "nine" else LINEAR
        draws = [surface_draw(surface, heights, normal_map(heights, float(state["strength"])),
                              sampler, lighting)]
        if state["mesh"] == "displaced":
            draws = [replace(draws[0], mesh=displaced_sphere(heights))]
        if state["view"] == "frames":
            draws += frame_lines(SURFACES[surface](), SURFACE_MODELS[surface], CAMERA.eye)
        light = light_towards(*state["light"], inputs.time)
        legend = frames_legend(inputs.size) if state["view"] == "frames" else \
            units_label(state, inputs.size)
        return Frame(camera_for(inputs.size), tuple(draws), lights=(Light((*light, 0.0)),),
                     clear_color=BACKGROUND, insets=() if legend is None else (legend,))


def units_label(state: State, size) -> Inset | None:
    """On the 9 x 9 bumped, which heights it is: as stored, or in the slide's units."""
    if not _slide_units_matter(state) or size[0] < 280 or size[1] < 60:
        return None
    text = ("HEIGHTS IN THE SLIDE UNITS, 4 TO 10 - BU = 4 TILTS N BY 76 DEGREES"
            if state["units"] == "slide" else
            "HEIGHTS AS STORED, H X 25/255 - BU = 4 TILTS N BY 21 DEGREES")
    if textures.label(text, 1).size[0] + 16 > size[0]:
        text = "SLIDE UNITS 4 TO 10" if state["units"] == "slide" else "HEIGHTS X 25/255"
    return label_inset(text, 8, size[1], BACKGROUND)


def frames_legend(size) -> Inset | None:
    """What the frames' colours are, top left (where the picture holds it)."""
    names = ("T TANGENT (U GROWS)", "B BITANGENT (V GROWS)", "N NORMAL")
    legend = legend_inset([((*colour[:3], 1.0), name) for colour, name
                           in zip(FRAME_COLOURS, names, strict=True)], 8, size[1], BACKGROUND)
    return legend if legend.rect[2] + 16 <= size[0] and legend.rect[1] >= size[1] // 2 else None


DISPLACED_GRID = (160, 80)  # quads around and from pole to pole: enough for bricks' edges


@memo(size=4)
def displaced_sphere(heights: ImageTexture) -> Mesh:
    """The sphere tessellated finely, each vertex moved out along N by its height (texel
    nearest its (u, v), with the sphere's texture repeats). The displacement is the one bump
    mapping imitates at strength 1: bU = h(x-1) - h(x+1) tilts N' as a slope of that height
    over two texels does, so d = 2 h x (one texel's length on the sphere)."""
    mesh = sphere(*DISPLACED_GRID)
    repeats = np.array(SURFACE_REPEATS["sphere"])
    grey = heights.pixels[..., 0].astype(np.float64) / 255.0
    rows, columns = grey.shape
    uv = mesh.uv.astype(np.float64) * repeats
    x = np.floor(uv[:, 0] * columns).astype(int) % columns
    y = (rows - 1 - np.floor(uv[:, 1] * rows).astype(int)) % rows  # row 0 is the image's top
    texel = 2.0 * np.pi / (columns * repeats[0])  # one texel's length around the equator
    lift = 2.0 * texel * grey[y, x]
    positions = mesh.positions * (1.0 + lift)[:, None]
    return Mesh.build(positions, mesh.indices, mesh.uv, label="displaced sphere")


def model_frame(state: State, inputs: Inputs, model, heights: ImageTexture) -> Frame:
    """A model from a file in the sphere's place: its own normal map for normal-map (else
    the map of the heights), its base colour's luminance as the heights where it has a
    texture and the state asks for an image's. Its tangents are generated per vertex from
    its UVs (app.core.meshmath.tangents_from_uv), w = -1 where its UVs are mirrored."""
    if state["height"] == "image" and model.texture is not None:
        heights = _luminance(model.texture)
    method = "off" if state["view"] == "frames" else state["method"]
    normals = model.normal_map if model.normal_map is not None and method == "normal-map" \
        else normal_map(heights, float(state["strength"]))
    terms = TERMS[state["terms"]] if state["view"] == "lit" else TERMS["all"]
    lighting = Lighting(method=method, strength=float(state["strength"]), albedo=ALBEDO,
                        parallax_depth=float(state["depth"]), layers=state["layers"],
                        ambient=terms[0], diffuse=terms[1], specular=terms[2],
                        output="normals" if state["view"] == "normals" else "lit")
    draws = [surface_draw("sphere", heights, normals, LINEAR, lighting, model.mesh)]
    if state["view"] == "frames":
        draws += frame_lines(model.mesh, SURFACE_MODELS["sphere"], CAMERA.eye)
    light = light_towards(*state["light"], inputs.time)
    return Frame(camera_for(inputs.size), tuple(draws), lights=(Light((*light, 0.0)),),
                 clear_color=BACKGROUND)


def height_map(name: str, user_texture: ImageTexture | None) -> ImageTexture:
    """The heights to bump with: a shipped height map, or an image's luminance."""
    if name != "image":
        return textures.shipped(HEIGHTS[name])
    source = user_texture or textures.shipped("pebbles")
    return _luminance(source)


@memo(size=8)
def _luminance(source: ImageTexture) -> ImageTexture:
    grey = np.round(normalmap.height_from_image(source.pixels) * 255).astype(np.uint8)
    pixels = np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)
    return ImageTexture(pixels, label=f"{source.label}:luminance")


@memo(size=32)
def normal_map(heights: ImageTexture, strength: float) -> ImageTexture:
    """The normal map `texlab normalmap` makes of these heights (its default bands, wrapping):
    the fine slopes bump mapping takes, and the wider, softer ones, so the two differ."""
    height = heights.pixels[..., 0].astype(np.float32) / 255.0
    encoded = normalmap.encode(normalmap.normals(height, intensity=strength,
                                                 bands=normalmap.DEFAULT_BANDS))
    return ImageTexture(encoded, label=f"{heights.label}:normals")


# -- the tangent frames as lines -----------------------------------------------------------

FRAME_COLOURS = ((1.0, 0.25, 0.25, 1.0), (0.3, 1.0, 0.3, 1.0), (0.35, 0.5, 1.0, 1.0))


def frame_lines(mesh: Mesh, model, eye) -> list[Draw]:
    """T (red), B (green) and N (blue) as short camera-facing strips from each vertex."""
    return [Draw(mesh_, Material()) for mesh_ in _frame_meshes(mesh, model, tuple(eye))]


@memo(size=8)
def _frame_meshes(mesh: Mesh, model, eye) -> list[Mesh]:
    matrix = np.array(glm.mat4(*model), dtype=np.float64)
    normal_matrix = np.linalg.inv(matrix[:3, :3]).T
    positions = mesh.positions @ matrix[:3, :3].T + matrix[:3, 3]
    n = _unit(mesh.normals @ normal_matrix.T)
    t = _unit(mesh.tangents[:, :3] @ matrix[:3, :3].T)
    t = _unit(t - n * np.sum(n * t, axis=1, keepdims=True))
    b = np.cross(n, t) * mesh.tangents[:, 3:]
    step = max(1, len(positions) // 160)  # about 160 frames at most: lines, not a forest
    meshes = []
    for axis, colour in zip((t, b, n), FRAME_COLOURS, strict=True):
        starts = positions[::step] + n[::step] * 0.01
        meshes.append(_strips(starts, starts + axis[::step] * 0.16, 0.012, colour,
                              np.asarray(eye)))
    return meshes


def _unit(vectors):
    return vectors / np.linalg.norm(vectors, axis=1, keepdims=True)


# -- the height map, texel by texel --------------------------------------------------------

def height_view(state: State, inputs: Inputs) -> Frame:
    """The height map flat, as big as fits; the lecture's 9 x 9 with its numbers and the four
    texels the slide marks (yellow) with their (bU, bV)."""
    heights = height_map(state["height"], inputs.user_texture)
    size = inputs.size
    width, height = heights.size
    side = int(min(size[0] * 0.55, size[1] * 0.9) // width * width) or min(size) * 9 // 10
    canvas = Canvas(size, size[0] / 2, size[1] / 2, size[1] / 2)  # world = pixels
    x0 = 24 if size[0] > 2 * side + 24 else (size[0] - side) // 2
    y0 = (size[1] - side) // 2
    sampler = NEAREST if state["height"] == "nine" else LINEAR
    unit = TextureUnit(heights, sampler, TexEnvStage("REPLACE"))
    draws = [Draw(rectangle(x0, y0, x0 + side, y0 + side), Material((unit,)))]
    if state["height"] == "nine" and side >= 9 * 14:
        draws += _lecture_numbers(canvas, x0, y0, side / 9)
        if x0 >= 20 and y0 >= 20:
            draws += _axes(canvas, x0, y0, side / 9)
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


def _axes(canvas: Canvas, x0: int, y0: int, cell: float) -> list[Draw]:
    """Texture space's axes along the grid's bottom and left edges: x right, y up, (0, 0) the
    bottom-left texel."""
    colour = (0.6, 0.8, 1.0, 1.0)
    ox, oy = x0 - 6, y0 - 6
    tip = 2 * cell
    arrows = [((ox, oy), (ox + tip, oy)), ((ox + tip, oy), (ox + tip - 5, oy + 4)),
              ((ox + tip, oy), (ox + tip - 5, oy - 4)),
              ((ox, oy), (ox, oy + tip)), ((ox, oy + tip), (ox - 4, oy + tip - 5)),
              ((ox, oy + tip), (ox + 4, oy + tip - 5))]
    return [canvas.lines(arrows, colour, 2.0, layer=3),
            canvas.label("X", (ox + tip, oy), (4, -4)),
            canvas.label("Y", (ox, oy + tip), (-3, 4)),
            canvas.label("(0,0)", (ox, oy), (-4, -4))]


def _lecture_numbers(canvas: Canvas, x0: int, y0: int, cell: float) -> list[Draw]:
    draws = []
    for row, values in enumerate(LECTURE_HEIGHTS):  # row 0 is the top of the picture
        y = 8 - row  # texture space: y = 0 at the bottom
        for x, value in enumerate(values):
            centre = (x0 + (x + 0.5) * cell, y0 + (y + 0.5) * cell)
            draws.append(canvas.label(str(value), centre, (-5, -4)))
    # The marked texels in yellow boxes, their (bU, bV) in a column right of the grid, each
    # joined to its box by a line (two marked texels share the top row: side by side).
    lines = []
    legend_x = x0 + 9 * cell + 10
    placed: dict[int, int] = {}
    for (x, y), (bu, bv) in MARKED.items():
        left, bottom = x0 + x * cell, y0 + y * cell
        lines += _square(left, bottom, cell)
        column = placed.get(y, 0)
        placed[y] = column + 1
        anchor = (legend_x + column * 44, bottom + cell / 2)
        lines.append(((left + cell, bottom + cell / 2), anchor))
        draws.append(canvas.label(f"({bu},{bv})", anchor, (2, -4)))
    draws.append(canvas.lines(lines, (1.0, 0.85, 0.2, 1.0), 2.0, layer=2))
    return draws


# -- the slide's vector diagram -------------------------------------------------------------

VECTOR_COLOURS = {"N": (0.35, 0.5, 1.0, 1.0), "NU": (1.0, 0.25, 0.25, 1.0),
                  "NV": (0.3, 1.0, 0.3, 1.0), "N'": (1.0, 0.85, 0.2, 1.0)}
# The oblique drawing of tangent space: NU to the right, N up, NV into the picture.
AXES_2D = {"NU": (1.0, 0.0), "N": (0.0, 1.0), "NV": (0.45, 0.3)}


def vector_diagram(state: State, size) -> Frame:
    """The slide's steps for one marked texel: the unit vectors NU and NV orthogonal to N,
    the bump vectors bU NU and bV NV added at N's tip, and N' = N + bU NU + bV NV; with the
    numbers, in the heights' units the state says."""
    x, y = map(int, state["texel"].split(","))
    bu, bv = MARKED[(x, y)]
    scale = UNITS[state["units"]] * LECTURE_STEP / 255.0  # stored: h x 25 / 255
    su, sv = bu * scale, bv * scale
    canvas = Canvas(size, size[0] / 2, size[1] / 2, size[1] / 2)  # world = pixels

    def at(u, n, v):  # a tangent-space point, drawn
        return (origin[0] + length * (u * AXES_2D["NU"][0] + n * AXES_2D["N"][0]
                                      + v * AXES_2D["NV"][0]),
                origin[1] + length * (u * AXES_2D["NU"][1] + n * AXES_2D["N"][1]
                                      + v * AXES_2D["NV"][1]))

    reach = 1.0 + abs(su) + abs(sv) * AXES_2D["NV"][0]
    length = min(size[0] * 0.8 / (2 * reach), size[1] * 0.55)
    origin = (size[0] / 2 - length * (su + sv * AXES_2D["NV"][0]) / 2, size[1] * 0.18)
    tip = at(su, 1.0, sv)
    arrows = {"N": (at(0, 0, 0), at(0, 1, 0)), "NU": (at(0, 0, 0), at(1, 0, 0)),
              "NV": (at(0, 0, 0), at(0, 0, 1)), "N'": (at(0, 0, 0), tip)}
    draws = []
    layers = {"N": 1, "NU": 2, "NV": 3, "N'": 8}  # one depth each: crossings never tie
    for name, (start, end) in arrows.items():
        draws.append(canvas.lines(_arrow(start, end), VECTOR_COLOURS[name], 2.0,
                                  layer=layers[name]))
    # The bump vectors bU NU and bV NV, thicker, tip to tail from N's tip to N''s.
    bumps = [(at(0, 1, 0), at(su, 1, 0), "NU"), (at(su, 1, 0), tip, "NV")]
    for layer, (start, end, colour) in enumerate(bumps, start=5):
        if start != end:
            draws.append(canvas.lines(_arrow(start, end), VECTOR_COLOURS[colour], 3.0,
                                      layer=layer))
    tilt = math.degrees(math.atan(math.hypot(su, sv)))
    unit = "IN THE SLIDE UNITS, 4 TO 10" if state["units"] == "slide" else "AS STORED, H X 25/255"
    lines = [f"TEXEL ({x},{y}) OF THE 9 X 9: BU = T(X-1,Y) - T(X+1,Y) = {bu}, "
             f"BV = T(X,Y-1) - T(X,Y+1) = {bv}".replace(":", ","),
             f"HEIGHTS {unit}: BUMP VECTORS BU NU = {su:.2f} NU, BV NV = {sv:.2f} NV"
             .replace(":", ","),
             f"N' = N + BU NU + BV NV, TILTED {tilt:.0f} DEGREES FROM N"]
    for row, text in enumerate(lines):
        if textures.label(text, 1).size[0] + 16 <= size[0]:  # a line that fits, or none
            draws.append(canvas.label(text, (8, size[1] - 8 - 12 * row), (0, -9)))
    names = {"N": "N", "NU": "NU (U GROWS)", "NV": "NV (V GROWS)", "N'": "N'"}
    legend = legend_inset([(VECTOR_COLOURS[k], name) for k, name in names.items()], 8,
                          size[1] - 12 * len(lines) - 12, BACKGROUND)
    fits = legend.rect[2] + 16 <= size[0] and legend.rect[1] >= size[1] // 2
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND,
                 insets=(legend,) if fits else ())


def _arrow(start, end, head: float = 7.0) -> list:
    """A segment with a two-stroke arrowhead at `end`."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    norm = math.hypot(dx, dy) or 1.0
    ux, uy = dx / norm, dy / norm
    left = (end[0] - head * (ux - 0.5 * uy), end[1] - head * (uy + 0.5 * ux))
    right = (end[0] - head * (ux + 0.5 * uy), end[1] - head * (uy - 0.5 * ux))
    return [(start, end), (end, left), (end, right)]


def _square(left, bottom, side):
    right, top = left + side, bottom + side
    return [((left, bottom), (right, bottom)), ((right, bottom), (right, top)),
            ((right, top), (left, top)), ((left, top), (left, bottom))]


TECHNIQUE = BumpMapping()

