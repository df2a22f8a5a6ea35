"""Texture mapping: (u, v) per vertex, interpolated while rasterising, and the texel found
there blended with the fragment's colour.

The scene holds a quad tilted back like a floor (the lecture's glTexCoord/glVertex example,
with a red, green, blue and white corner) and a cube whose six faces each carry the whole
texture. The texture-space view shows the other side of the mapping: the (u, v) plane with
the texture laid out by the wrap mode, and the quad's texture coordinates drawn on it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from pyglm import glm

from app import textures
from app.core.geometry import cube, quad, rectangle, strokes
from app.core.memo import memo
from app.core.scene import (
    IDENTITY,
    WRAP_MODES,
    Camera,
    Draw,
    Frame,
    Material,
    ProceduralTexture,
    Sampler,
    TexEnvStage,
    TextureUnit,
    model_tuple,
)
from app.cpu.sampling import FIXED_POINT_WRAPS
from app.techniques.base import Inputs, Option, Range, State, Technique, Vector
from app.techniques.canvas import Canvas
from app.techniques.tolerances import Cap, Rule, Rules, Tolerance

BACKGROUND = (26 / 255, 28 / 255, 34 / 255, 1.0)  # whole 8-bit steps: no rounding ties
BORDER_COLOR = (242 / 255, 217 / 255, 51 / 255, 1.0)  # whole steps too (see app.cpu.sampling)
SHIPPED = {"checker": "checker", "bricks": "bricks", "image": "pebbles"}
FORMULAS = {
    "MODULATE": "C = Cp * Cs, A = Ap * As",
    "REPLACE": "C = Cs, A = As",
}


def _image_texture(state: State) -> bool:
    return state["texture"] != "procedural"


def _scene(state: State) -> bool:
    return state["view"] == "scene"


def _border(state: State) -> bool:
    return state["wrap"] == "CLAMP_TO_BORDER"


# The quad's corners, bottom-left first and counter-clockwise, as in the lecture's example.
QUAD_COLORS = ((1.0, 0.35, 0.35, 1.0), (0.35, 1.0, 0.35, 1.0), (0.4, 0.55, 1.0, 1.0),
               (1.0, 1.0, 1.0, 1.0))
QUAD_UV = ((0, 0), (1, 0), (1, 1), (0, 1))
UNIT_UV = tuple(float(x) for corner in QUAD_UV for x in corner)
MAGENTA_BORDER = (230 / 255, 40 / 255, 200 / 255, 1.0)


OPTIONS = (
    Option("texture", ("checker", "bricks", "procedural", "image"), "checker", "t",
           "what is mapped: a numbered checker, bricks, a pattern computed in GLSL, or an "
           "image (--texture FILE; pebbles when none is given)",
           gl=lambda v: "no texels: rings(s, t) computed per fragment"
           if v == "procedural" else "glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, ...)"),
    Option("interpolation", ("perspective", "affine"), "perspective", "i",
           "perspective-correct (u, v), or affine: linear on screen, which bends the texture "
           "along each triangle's diagonal",
           gl=lambda v: "smooth: u/w, v/w, 1/w interpolated, then divided"
           if v == "perspective" else "noperspective: u = sum b_i u_i on screen",
           used_when=_scene),
    Option("filter", ("NEAREST", "LINEAR"), "LINEAR", "f",
           "texel lookup: the nearest texel, or bilinear between the four around (u, v)",
           gl=lambda v: f"GL_TEXTURE_MAG_FILTER, GL_TEXTURE_MIN_FILTER = GL_{v}",
           used_when=_image_texture),
    Option("wrap", WRAP_MODES, "REPEAT", "w",
           "what (u, v) outside [0, 1] reads: repeat, mirror, the edge texel, or the border",
           gl=lambda v: f"GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T = GL_{v}"),
    Option("scale", Range(0.25, 4, 0.5, log=True, grid=(1.0, 2.0, 3.0)), 1.0, "s",
           "texture coordinates scaled about the centre: 3 maps the quad to [-1, 2]",
           gl=lambda v: f"GL_TEXTURE matrix: glScalef({v:g}, {v:g}, 1) about the centre"),
    Option("rotate", Range(-180, 180, 15), 0.0, "o",
           "texture coordinates rotated about the centre, in degrees (counter-clockwise)",
           gl=lambda v: f"GL_TEXTURE matrix: glRotatef({v:g}, 0, 0, 1) about the centre"),
    Option("translate_u", Range(-1, 1, 0.125), 0.0, "x",
           "texture coordinates moved along u, after scaling and rotating",
           gl=lambda v: f"GL_TEXTURE matrix: glTranslatef({v:g}, 0, 0)"),
    Option("translate_v", Range(-1, 1, 0.125), 0.0, "y",
           "texture coordinates moved along v, after scaling and rotating",
           gl=lambda v: f"GL_TEXTURE matrix: glTranslatef(0, {v:g}, 0)"),
    Option("centre", Vector(2, -1, 2, kind="uv", names={"middle": (0.5, 0.5),
                                                        "origin": (0.0, 0.0)}),
           (0.5, 0.5), "c", "the point (u, v) that scaling and rotating keep in place",
           gl=lambda v: f"glTranslatef({v[0]:g}, {v[1]:g}, 0) ... glTranslatef(-{v[0]:g}, "
                        f"-{v[1]:g}, 0)"),
    Option("border", Vector(4, 0, 1, kind="colour", names={"yellow": BORDER_COLOR,
                                                           "magenta": MAGENTA_BORDER}),
           BORDER_COLOR, "b", "the colour CLAMP_TO_BORDER reads outside [0, 1]",
           gl=lambda v: "GL_TEXTURE_BORDER_COLOR = (" + ", ".join(f"{x:.3g}" for x in v) + ")",
           used_when=_border),
    Option("uv", Vector(8, -4, 4, kind="uv", names={"unit": UNIT_UV}), UNIT_UV, "u",
           "the quad's four (u, v), bottom-left first, counter-clockwise (drag them in the "
           "texture-space view)",
           gl=lambda v: "glTexCoord2f per vertex: " + "  ".join(
               f"({v[i]:g}, {v[i + 1]:g})" for i in range(0, 8, 2))),
    Option("env", ("MODULATE", "REPLACE"), "MODULATE", "e",
           "texture environment: texel times the vertex colour, or the texel alone",
           gl=lambda v: f"GL_TEXTURE_ENV_MODE = GL_{v}: {FORMULAS[v]}",
           used_when=_scene),
    Option("view", ("scene", "texture-space"), "scene", "v",
           "the textured objects, or the (u, v) plane with the quad's texture coordinates",
           gl=lambda v: "perspective camera" if v == "scene"
           else "orthographic view of the (u, v) plane"),
)


class TextureMapping(Technique):
    name = "texture-mapping"
    title = "Texture mapping"
    summary = "per-vertex (u, v) interpolated during rasterisation, texels blended with colour"
    options = OPTIONS
    image_option = {"texture": "image"}
    showcase = (
        {},
        {"interpolation": "affine"},
        {"texture": "bricks", "scale": 2, "wrap": "MIRRORED_REPEAT"},
        {"texture": "procedural"},
        {"view": "texture-space", "scale": 3, "wrap": "CLAMP_TO_EDGE"},
        {"texture": "image", "filter": "NEAREST", "env": "REPLACE"},
    )
    tolerances = Rules(
        Rule({"texture": "procedural"}, Tolerance(
            1, 0.02, "the pattern is evaluated in float32 GLSL and in float64 numpy; it is smooth, "
                     "so they differ by less than one step")),
        Rule({"filter": "NEAREST"}, Tolerance(
            0, 0.02, "nearest sampling and the texture environment are exact; samples on a texel "
                     "edge and results halfway between two steps are ties")),
        Rule({"model": "llvmpipe", "wrap": FIXED_POINT_WRAPS}, Tolerance(
            0, 0.15, "llvmpipe's 8-bit bilinear weights and lerps, modelled exactly; a weight "
                     "within the coordinates' error of a rounding step is a tie, which is common "
                     "where texels and pixels line up at small ratios (texture-space views)")),
        default=Tolerance(
            1, 0.02, "llvmpipe weighs bilinear samples in 8-bit fixed point (REPEAT, "
                     "CLAMP_TO_EDGE) or float32, the reference in float64: at most one step "
                     "apart; minified without mipmaps, more samples sit on steep slopes and are "
                     "ties"))
    caps = Rules(
        Rule({"view": "texture-space"}, Cap(
            0.45, "the texture flat and repeated up to 3 times across the view, without mipmaps: "
                  "several texels a pixel, and a vertex 1/16 pixel away (4 sub-pixel bits) moves "
                  "a sample by a texel's fraction, so high-contrast texels may be either "
                  "(measured: up to 40% at scale 3)")),
        default=Cap(
            0.30, "a NEAREST sample within 1/16 texel of a texel edge may take either texel; the "
                  "floor is minified without mipmaps towards the back (measured: up to 16% with "
                  "the shipped textures, 26% with a user's texture of random noise at 64 x 40, "
                  "where every texel edge has high contrast)"))

    draws_mesh_files = True

    def build(self, state: State, inputs: Inputs) -> Frame:
        unit = texture_unit(state, inputs)
        model_unit = _model_unit(unit, self.model)
        if state["view"] == "texture-space":
            return texture_space(state, model_unit, inputs.size, self.model)
        return scene(state, unit, inputs, self.model, model_unit)


def _model_unit(unit: TextureUnit, model) -> TextureUnit:
    """A model from a file wears its own texture where it has one (with the state's
    sampler and environment), else the state's."""
    if model is None or model.texture is None:
        return unit
    return replace(unit, texture=model.texture)


def texture_unit(state: State, inputs: Inputs) -> TextureUnit:
    if state["texture"] == "procedural":
        texture = ProceduralTexture("rings")
    elif state["texture"] == "image":
        texture = textures.user_image(inputs.user_texture)
    else:
        texture = textures.shipped(SHIPPED[state["texture"]])
    filter_, wrap = state["filter"], state["wrap"]
    sampler = Sampler(filter_, filter_, wrap, wrap, border_color=state["border"])
    (su, b, ou), (c, sv, ov), _ = texture_matrix(state)
    return TextureUnit(texture, sampler, TexEnvStage(state["env"]),
                       uv_transform=(su, sv, ou, ov), uv_skew=(b, c))


def texture_matrix(state: State) -> np.ndarray:
    """GL_TEXTURE's matrix as the lecture's calls build it, 3 x 3 on (u, v, 1):
    glTranslatef(t) glTranslatef(c) glRotatef(a) glScalef(s) glTranslatef(-c)."""
    (cu, cv), angle = state["centre"], math.radians(state["rotate"])
    scale = state["scale"]
    cos, sin = math.cos(angle) * scale, math.sin(angle) * scale
    linear = np.array([[cos, -sin], [sin, cos]])
    centre = np.array([cu, cv])
    offset = centre - linear @ centre + (state["translate_u"], state["translate_v"])
    return np.array([[*linear[0], offset[0]], [*linear[1], offset[1]], [0.0, 0.0, 1.0]])


def quad_coordinates(state: State) -> tuple[tuple[float, float], ...]:
    """The quad's four (u, v) through the texture matrix: where the texture-space view
    draws them (the vertex stage applies the same matrix to them)."""
    corners = _transformed(np.reshape(state["uv"], (4, 2)), texture_matrix(state))
    return tuple((float(u), float(v)) for u, v in corners)


def _transformed(uv: np.ndarray, matrix: np.ndarray) -> np.ndarray:
    return uv @ matrix[:2, :2].T + matrix[:2, 2]


# -- the scene -----------------------------------------------------------------------------

def scene(state: State, unit: TextureUnit, inputs: Inputs, model=None,
          model_unit: TextureUnit | None = None) -> Frame:
    """The floor quad and the cube, or in the cube's place a model from a file (fitted to
    the unit sphere, so drawn a little larger than the cube's -1..1)."""
    material = Material((unit,), interpolation=state["interpolation"])
    uv = tuple(zip(state["uv"][0::2], state["uv"][1::2], strict=True))
    floor = Draw(_floor_quad(uv), material, FLOOR_MODEL)
    mesh, scale = (cube(), 1.0) if model is None else (model.mesh, MODEL_SCALE)
    box = Draw(mesh, Material((model_unit or unit,), interpolation=state["interpolation"],
                              cull_back_faces=True), _cube_model(inputs.time, scale))
    return Frame(_scene_camera(inputs.size), (floor, box), clear_color=BACKGROUND)


MODEL_SCALE = 1.35  # the unit sphere against the cube's corners at sqrt(3)


@memo(size=8)
def _floor_quad(uv):
    corners = ((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))
    return quad(corners, uv=uv, colors=QUAD_COLORS, label="floor")


# Tilted back 70 degrees with its near edge brought towards the camera: w changes by half
# across it, so affine interpolation visibly bends the texture along the diagonal.
FLOOR_MODEL = model_tuple(glm.translate(glm.vec3(-1.0, -0.38, 0.9))
                          * glm.rotate(glm.radians(-70.0), glm.vec3(1, 0, 0))
                          * glm.scale(glm.vec3(0.92)))


def _cube_model(time: float, scale: float = 1.0):
    spin = glm.radians(35.0) + 0.4 * time
    return model_tuple(glm.translate(glm.vec3(1.15, 0.05, 0.0))
                       * glm.rotate(glm.radians(24.0), glm.vec3(1, 0, 0))
                       * glm.rotate(spin, glm.vec3(0, 1, 0))
                       * glm.scale(glm.vec3(0.62 * scale)))


def _scene_camera(size) -> Camera:
    """A camera that keeps both objects in view at any aspect ratio: the vertical field of
    view widens when the viewport is narrower than 16:10."""
    aspect = size[0] / size[1]
    half_tan = glm.tan(glm.radians(22.5)) * max(1.0, 1.6 / aspect)
    return Camera(eye=(0.0, 0.5, 4.6), target=(0.0, 0.12, 0.0),
                  fov_y_degrees=2.0 * glm.degrees(glm.atan(half_tan)), near=0.5, far=20.0)


# -- the texture-space view ----------------------------------------------------------------

AXIS_U, AXIS_V = (1.0, 0.4, 0.4, 1.0), (0.45, 1.0, 0.45, 1.0)
POLYGON, BORDER = (1.0, 0.85, 0.2, 1.0), (1.0, 1.0, 1.0, 1.0)


def texture_space(state: State, unit: TextureUnit, size, model=None) -> Frame:
    """The (u, v) plane around the quad's texture coordinates: the texture drawn over it with
    the chosen wrap mode and filter, the axes, the unit square [0, 1]^2 where the image itself
    lies, and the quad's two triangles at their (u, v) after the texture matrix; for a model
    from a file, its triangles (its UV layout) instead of the quad's."""
    corners = quad_coordinates(state)
    canvas = uv_canvas(state, size)
    left, right, bottom, top = canvas.bounds
    plane = rectangle(left, bottom, right, top, uv=((left, bottom), (right, bottom),
                                                    (right, top), (left, top)))
    flat = TextureUnit(unit.texture, unit.sampler, TexEnvStage("REPLACE"))
    label_scale = max(1, size[1] // 240)
    inner_left, inner_right, inner_bottom, inner_top = canvas.inset(4.0)
    draws = [
        Draw(plane, Material((flat,)), IDENTITY),
        canvas.lines([((inner_left, 0), (inner_right, 0))], AXIS_U, layer=1),
        canvas.lines([((0, inner_bottom), (0, inner_top))], AXIS_V, layer=2),
        canvas.lines(_outline(((0, 0), (1, 0), (1, 1), (0, 1))), BORDER, layer=3),
        canvas.lines(_outline(corners) + [(corners[0], corners[2])], POLYGON, 3.0, layer=4)
        if model is None else Draw(_layout_strokes(
            model.mesh, _matrix_key(texture_matrix(state)), canvas.units_per_pixel,
            canvas.depth(4)), Material()),
        canvas.label("u", (right, 0), (-6, 4), label_scale),
        canvas.label("v", (0, top), (4, -6), label_scale),
        canvas.label("(0,0)", (0, 0), (-4, -4), label_scale),
        canvas.label("(1,1)", (1, 1), (4, 4), label_scale),
    ]
    if corners != QUAD_UV:
        for corner, offset in ((corners[0], (-4, -4)), (corners[2], (4, 4))):
            text = f"({_number(corner[0])},{_number(corner[1])})"
            draws.append(canvas.label(text, corner, offset, label_scale))
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


LAYOUT_TRIANGLES = 20_000  # drawn in the UV layout view; more would be a solid blot


def _matrix_key(matrix: np.ndarray) -> tuple:
    return tuple(map(tuple, matrix))


@memo(size=8)  # a model's layout, per texture matrix and window size
def _layout_strokes(mesh, matrix: tuple, units_per_pixel: float, depth: float):
    """The UV layout's edges as 1-pixel strokes (Canvas.lines' meshes, built from arrays)."""
    return strokes(uv_layout(mesh, np.array(matrix)), units_per_pixel, POLYGON, z=depth)


def uv_layout(mesh, matrix: np.ndarray) -> np.ndarray:
    """The edges of a mesh's triangles at their (u, v) after the texture matrix (each edge
    once), at most LAYOUT_TRIANGLES triangles' worth (an even sample of a larger mesh), as
    an E x 2 x 2 array of (start, end): numpy throughout, no Python per edge."""
    faces = mesh.indices[::max(1, len(mesh.indices) // LAYOUT_TRIANGLES)].astype(np.int64)
    edges = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), 1)
    edges = np.unique(edges[:, 0] * len(mesh.uv) + edges[:, 1])  # each edge once, in order
    uv = _transformed(mesh.uv.astype(np.float64), matrix)
    return np.stack([uv[edges // len(mesh.uv)], uv[edges % len(mesh.uv)]], axis=1)


def uv_canvas(state: State, size) -> Canvas:
    """The texture-space view's (u, v) rectangle: the unit square and every corner in view."""
    corners = quad_coordinates(state)
    reach = max(0.5, *(abs(c - 0.5) for corner in corners for c in corner))
    half_height = 1.7 * reach
    # Centred a fraction of a pixel off (0.5, 0.5): with round view bounds whole columns of
    # pixel centres would fall exactly on texel edges, where NEAREST may go either way.
    nudge = 0.618 * 2.0 * half_height / size[1]
    return Canvas(size, 0.5 + nudge, 0.5 + nudge, half_height)


HANDLE_REACH = 12  # pixels: how near a corner a press must be to pick it up


def corner_near(state: State, size, x: float, y: float) -> int | None:
    """The quad corner whose handle is at window pixel (x, y) (y down), or None."""
    canvas = uv_canvas(state, size)
    best, nearest = None, HANDLE_REACH
    for index, corner in enumerate(quad_coordinates(state)):
        px, py = canvas.to_pixel(*corner)
        distance = math.hypot(px - x, size[1] - py - y)
        if distance <= nearest:
            best, nearest = index, distance
    return best


def with_corner_at(state: State, size, index: int, x: float, y: float,
                   canvas: Canvas | None = None) -> tuple[float, ...]:
    """The `uv` value with corner `index` moved to window pixel (x, y): the point in the
    view, back through the texture matrix to the (u, v) the vertex carries. `canvas`: the
    view as it was when the drag began (it rescales as corners move)."""
    canvas = canvas or uv_canvas(state, size)
    shown = canvas.to_world(x, size[1] - y)
    u, v = np.linalg.solve(texture_matrix(state), [shown[0], shown[1], 1.0])[:2]
    limit = 4.0  # the uv option's range
    uv = list(state["uv"])
    uv[2 * index:2 * index + 2] = [round(min(max(float(c), -limit), limit), 3) for c in (u, v)]
    return tuple(uv)


def _outline(points):
    return [(points[i], points[(i + 1) % len(points)]) for i in range(len(points))]


def _number(value: float) -> str:
    return f"{round(value, 3):g}"


TECHNIQUE = TextureMapping()
