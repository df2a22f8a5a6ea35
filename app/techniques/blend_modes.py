"""Blending texture and fragment colours: every glTexEnv mode of GL 2.1 (REPLACE, MODULATE,
DECAL, BLEND, ADD) for every base format, and GL_COMBINE with its functions, sources,
operands and scales; two texture units chained (PREVIOUS is the stage before's result).

Views:
- scene: a quad whose corners have a colour each and a lit sphere (its vertex colours are the
  diffuse light), both with a decal whose alpha has cut-outs and a soft rim, blended by the
  framebuffer over a checkerboard, so the result's alpha shows (a step after glTexEnv);
- table: every mode (rows) for every base format (columns), the colour and beside it the alpha
  (as grey), the way GL 2.1 tables 3.21 and 3.22 are laid out;
- combine: every COMBINE function (rows) with every operand of Arg0 (columns).
Where the tables leave a result undefined (DECAL of ALPHA, LUMINANCE, LUMINANCE_ALPHA and
INTENSITY textures), magenta stripes say so.
"""

from __future__ import annotations

import numpy as np
from pyglm import glm

from app import textures
from app.core.geometry import quad, sphere
from app.core.memo import memo
from app.core.scene import (
    BASE_FORMATS,
    COMBINE_ALPHA_FUNCTIONS,
    COMBINE_RGB_FUNCTIONS,
    RGB_OPERANDS,
    Camera,
    Combine,
    CombineArg,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Mesh,
    Sampler,
    TexEnvStage,
    TextureUnit,
    model_tuple,
)
from app.techniques.base import Inputs, Option, State, Technique, Vector
from app.techniques.canvas import Canvas
from app.techniques.tolerances import Cap, Rule, Rules, Tolerance

BACKGROUND = (34 / 255, 36 / 255, 44 / 255, 1.0)
ENV_COLOURS = {"orange": (255 / 255, 140 / 255, 0.0, 128 / 255),
               "teal": (0.0, 160 / 255, 150 / 255, 230 / 255)}
MODES = ("REPLACE", "MODULATE", "DECAL", "BLEND", "ADD", "COMBINE")
TABLE_MODES = MODES[:5]
RECIPES = ("custom", "detail", "lightmap-x2", "dot3")
ARG1_SOURCES = ("PREVIOUS", "PRIMARY_COLOR", "CONSTANT")
NEAREST = Sampler("NEAREST", "NEAREST", "REPEAT", "REPEAT")  # texel values, unfiltered
LIGHT = glm.normalize(glm.vec3(-0.5, 0.6, 0.65))  # from the upper left, towards the viewer
QUAD_COLOURS = ((1.0, 0.3, 0.3, 1.0), (0.3, 1.0, 0.3, 1.0), (0.35, 0.45, 1.0, 1.0),
                (1.0, 1.0, 1.0, 1.0))

# The scene's last step, after the texture environment: the HUD says it is not glTexEnv's.
BLEND_NOTES = ("then the framebuffer, outside glTexEnv: glBlendFunc(GL_SRC_ALPHA, "
               "GL_ONE_MINUS_SRC_ALPHA)",
               "over the checkerboard Cd: C * A + Cd * (1 - A), where A < 1 it shows")

# The formula of each table cell as text, with Cs and As read through the base format
# (GL 2.1 table 3.20: L and I fill all three colours, I also alpha; a missing alpha is 1). None is
# undefined. The HUD shows these; a test evaluates them against app.cpu.texenv.
FORMULAS: dict[tuple[str, str], tuple[str, str] | None] = {}
for _format in BASE_FORMATS:
    _colour, _alpha = _format != "ALPHA", _format in ("ALPHA", "LUMINANCE_ALPHA", "INTENSITY",
                                                      "RGBA")
    FORMULAS["REPLACE", _format] = ("Cs" if _colour else "Cp", "As" if _alpha else "Ap")
    FORMULAS["MODULATE", _format] = ("Cp * Cs" if _colour else "Cp",
                                     "Ap * As" if _alpha else "Ap")
    FORMULAS["DECAL", _format] = {"RGB": ("Cs", "Ap"),
                                  "RGBA": ("Cp * (1 - As) + Cs * As", "Ap")}.get(_format)
    FORMULAS["BLEND", _format] = (
        "Cp * (1 - Cs) + Cc * Cs" if _colour else "Cp",
        "Ap * (1 - As) + Ac * As" if _format == "INTENSITY" else ("Ap * As" if _alpha else "Ap"))
    FORMULAS["ADD", _format] = ("Cp + Cs" if _colour else "Cp",
                                "Ap + As" if _format == "INTENSITY" else
                                ("Ap * As" if _alpha else "Ap"))

FUNCTION_TEXT = {"REPLACE": "{0}", "MODULATE": "{0} * {1}", "ADD": "{0} + {1}",
                 "ADD_SIGNED": "{0} + {1} - 0.5", "INTERPOLATE": "{0} * {2} + {1} * (1 - {2})",
                 "SUBTRACT": "{0} - {1}", "DOT3_RGB": "4 * dot({0} - 0.5, {1} - 0.5)",
                 "DOT3_RGBA": "4 * dot({0} - 0.5, {1} - 0.5)"}
SOURCE_SYMBOL = {"TEXTURE": "s", "TEXTURE0": "t0", "TEXTURE1": "t1", "CONSTANT": "c",
                 "PRIMARY_COLOR": "f", "PREVIOUS": "p"}


def combine_formula(combine: Combine) -> tuple[str, str]:
    """GL_COMBINE's result as text, e.g. ("(Cs * Cp) * 2", "As"): Cs the texture, Cp the
    previous stage, Cf the primary (fragment) colour, Cc the environment colour."""
    def argument(arg: CombineArg, alpha: bool) -> str:
        symbol = SOURCE_SYMBOL[arg.source]
        if alpha or "ALPHA" in arg.operand:
            name = f"A{symbol}"
        else:
            name = f"C{symbol}"
        return f"(1 - {name})" if arg.operand.startswith("ONE_MINUS") else name

    def scaled(text: str, scale: float) -> str:
        return text if scale == 1 else f"({text}) * {scale:g}"

    rgb = FUNCTION_TEXT[combine.rgb].format(*(argument(a, False) for a in combine.rgb_args))
    if combine.rgb == "DOT3_RGBA":
        alpha = rgb
    else:
        alpha = FUNCTION_TEXT[combine.alpha].format(*(argument(a, True)
                                                      for a in combine.alpha_args))
    return scaled(rgb, combine.rgb_scale), scaled(alpha, combine.alpha_scale)


def _scene(state: State) -> bool:
    return state["view"] == "scene"


def _basic(state: State) -> bool:
    return _scene(state) and state["mode"] != "COMBINE"


def _custom(state: State) -> bool:
    return _scene(state) and state["mode"] == "COMBINE" and state["recipe"] == "custom"


OPTIONS = (
    Option("view", ("scene", "table", "combine"), "scene", "v",
           "the textured quad and sphere, every mode for every base format, or every COMBINE "
           "function with every operand",
           gl=lambda v: {"scene": "one texture environment",
                         "table": "GL 2.1 tables 3.21 and 3.22: colour, then alpha as grey",
                         "combine": "GL_COMBINE_RGB (rows) by GL_OPERAND0_RGB (columns)"}[v]),
    Option("mode", MODES, "MODULATE", "m", "the texture environment mode",
           gl=lambda v: f"glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_{v})",
           used_when=_scene),
    Option("format", BASE_FORMATS, "RGBA", "b",
           "which channels the texture holds: A, L, LA, I (L and I read red), RGB, RGBA",
           gl=lambda v: f"base internal format GL_{v}", used_when=_basic),
    Option("color", Vector(4, 0, 1, kind="colour", names=ENV_COLOURS,
                           grid=tuple(ENV_COLOURS.values())), ENV_COLOURS["orange"],
           "c", "GL_TEXTURE_ENV_COLOR, which BLEND and CONSTANT read (any RGBA: r,g,b,a)",
           gl=lambda v: "GL_TEXTURE_ENV_COLOR = (" + ", ".join(f"{c:.2f}" for c in v) + ")",
           used_when=lambda s: not _scene(s)
           or (s["mode"] in ("BLEND", "COMBINE") and not _custom(s))),
    Option("recipe", RECIPES, "custom", "k",
           "COMBINE set by the options below, or a classic: detail texture (ADD_SIGNED), "
           "lightmap x2 (MODULATE, scale 2), DOT3 bump mapping (light vector as colour)",
           gl=lambda v: {"custom": "the COMBINE options below",
                         "detail": "unit 1: ADD_SIGNED(PREVIOUS, detail texture)",
                         "lightmap-x2": "unit 1: MODULATE(PREVIOUS, lightmap), RGB_SCALE 2",
                         "dot3": "unit 0: DOT3_RGB(normal map, PRIMARY_COLOR = light)"}[v],
           used_when=lambda s: _scene(s) and s["mode"] == "COMBINE"),
    Option("rgb", COMBINE_RGB_FUNCTIONS, "MODULATE", "g", "GL_COMBINE_RGB",
           gl=lambda v: f"GL_COMBINE_RGB = GL_{v}", used_when=_custom),
    Option("alpha", COMBINE_ALPHA_FUNCTIONS, "MODULATE", "a", "GL_COMBINE_ALPHA",
           gl=lambda v: f"GL_COMBINE_ALPHA = GL_{v}",
           used_when=lambda s: _custom(s) and s["rgb"] != "DOT3_RGBA"),
    Option("operand", RGB_OPERANDS, "SRC_COLOR", "o",
           "GL_OPERAND0_RGB: how Arg0 (the texture) is read",
           gl=lambda v: f"GL_OPERAND0_RGB = GL_{v}", used_when=_custom),
    Option("scale", (1, 2, 4), 1, "s", "GL_RGB_SCALE and GL_ALPHA_SCALE",
           gl=lambda v: f"GL_RGB_SCALE = GL_ALPHA_SCALE = {v}",
           used_when=lambda s: _custom(s) or s["view"] == "combine"),
    Option("source", ARG1_SOURCES, "PREVIOUS", "n",
           "GL_SRC1_RGB of the combine table: the stage before, the vertex colour, or the "
           "environment colour", gl=lambda v: f"GL_SRC1_RGB = GL_{v}",
           used_when=lambda s: s["view"] == "combine"),
)


class BlendModes(Technique):
    name = "blend-modes"
    title = "Blend modes"
    summary = "texture and fragment colour blended: REPLACE, MODULATE, DECAL, BLEND, ADD, COMBINE"
    options = OPTIONS
    grid_models = ("conformance",)  # texels are read unfiltered (NEAREST): no arithmetic
    tolerances = Rules(
        Rule({"rgb": ("DOT3_RGB", "DOT3_RGBA")}, Tolerance(
            2, 0.08, "texels read unfiltered; DOT3's 4 * (a - 1/2)(b - 1/2) quadruples float32's "
                     "last bits (measured: 0 LSB outside ties)")),
        Rule({"recipe": "dot3"}, Tolerance(
            2, 0.08, "texels read unfiltered; DOT3 quadruples float32's last bits (measured: 0 LSB "
                     "outside ties)")),
        default=Tolerance(
            1, 0.08, "texels read unfiltered (NEAREST), so only the texture environment's float32 "
                     "arithmetic differs; ADD_SIGNED of two 8-bit values lands exactly halfway "
                     "between two steps, where float32 may round either way: ties (measured: 0 LSB "
                     "outside ties)"))
    caps = Rules(
        default=Cap(
            0.40, "texels read NEAREST: a pixel within 1/16 texel of a texel edge may read "
                  "either texel, and RGB_SCALE 4 makes most such differences wide (measured: up "
                  "to 33%)"))
    # of llvmpipe's own to model
    showcase = (
        {},
        {"mode": "DECAL"},
        {"mode": "BLEND", "format": "LUMINANCE"},
        {"view": "table"},
        {"view": "combine"},
        {"mode": "COMBINE", "recipe": "detail"},
        {"mode": "COMBINE", "recipe": "lightmap-x2"},
        {"mode": "COMBINE", "recipe": "dot3"},
    )

    draws_mesh_files = True

    def build(self, state: State, inputs: Inputs) -> Frame:
        if state["view"] in ("table", "combine"):
            return table_frame(tuple(state.items()), tuple(inputs.size))
        return scene(state, inputs.size, self.model)

    def notes(self, state: State) -> list[str]:
        """The active formula and the glTexEnv calls behind it, for the HUD."""
        if state["view"] != "scene":
            return ["Cp: colour so far, Cs/As: texture, Cc/Ac: environment colour"]
        stages = _scene_stages(state)
        lines = []
        for index, (unit, _) in enumerate(stages):
            stage, texture = unit.env, unit.texture
            if stage.mode == "COMBINE":
                colour, alpha = combine_formula(stage.combine)
            else:
                formula = FORMULAS[stage.mode, texture.base_format]
                if formula is None:
                    lines.append(f"unit {index}: GL_{stage.mode} of a GL_{texture.base_format} "
                                 "texture is undefined (GL 2.1 table 3.21)")
                    continue
                colour, alpha = formula
            lines.append(f"unit {index}: C = {colour},  A = {alpha}")
        return [*lines, *BLEND_NOTES]


# -- the scene -----------------------------------------------------------------------------

@memo(size=32)
def _texture(name: str, base_format: str = "RGBA") -> ImageTexture:
    """A shipped texture read as `base_format` (its pixels stay RGBA8)."""
    shipped = textures.shipped(name)
    return ImageTexture(shipped.pixels, base_format=base_format, label=shipped.label)


def _stage(mode: str, colour, combine: Combine | None = None) -> TexEnvStage:
    return TexEnvStage(mode, colour, combine or Combine())


def _scene_stages(state: State) -> list[tuple[TextureUnit, bool]]:
    """The texture units of the scene, and whether the sphere is drawn with them."""
    colour = state["color"]
    mode = state["mode"]
    if mode != "COMBINE":
        unit = TextureUnit(_texture("decal", state["format"]), NEAREST, _stage(mode, colour))
        return [(unit, True)]
    recipe = state["recipe"]
    if recipe == "custom":
        args = (CombineArg("TEXTURE", state["operand"]), CombineArg("PREVIOUS", "SRC_COLOR"),
                CombineArg("CONSTANT", "SRC_ALPHA"))
        scale = float(state["scale"])
        combine = Combine(state["rgb"], state["alpha"], args, rgb_scale=scale,
                          alpha_scale=scale)
        return [(TextureUnit(_texture("decal"), NEAREST,
                             _stage("COMBINE", ENV_COLOURS["orange"], combine)), False)]
    return [(unit, True) for unit in RECIPE_UNITS[recipe](colour)]


def _detail(colour) -> tuple[TextureUnit, ...]:
    """A base texture, and a finer grey detail texture added as a signed offset around 0.5."""
    detail = Combine("ADD_SIGNED", "REPLACE",
                     (CombineArg("PREVIOUS", "SRC_COLOR"), CombineArg("TEXTURE", "SRC_COLOR"),
                      CombineArg("CONSTANT", "SRC_ALPHA")),
                     (CombineArg("PREVIOUS", "SRC_ALPHA"),) * 3)
    return (TextureUnit(_texture("bricks"), NEAREST, _stage("MODULATE", colour)),
            TextureUnit(_texture("detail"), NEAREST, _stage("COMBINE", colour, detail),
                        uv_transform=(4.0, 4.0, 0.0, 0.0)))


def _lightmap_x2(colour) -> tuple[TextureUnit, ...]:
    """The surface texture alone, then modulated by a lightmap and doubled: the classic
    overbright recipe (a lightmap of 0.5 leaves the surface as it is)."""
    lit = Combine("MODULATE", "REPLACE",
                  (CombineArg("PREVIOUS", "SRC_COLOR"), CombineArg("TEXTURE", "SRC_COLOR"),
                   CombineArg("CONSTANT", "SRC_ALPHA")),
                  (CombineArg("PREVIOUS", "SRC_ALPHA"),) * 3, rgb_scale=2.0)
    return (TextureUnit(_texture("bricks"), NEAREST, _stage("REPLACE", colour)),
            TextureUnit(_texture("lightmap"), NEAREST, _stage("COMBINE", colour, lit)))


def _dot3(colour) -> tuple[TextureUnit, ...]:
    """Bump mapping before shaders: the normal map's texel (a tangent-space normal) dotted
    with the primary colour, which holds the tangent-space light vector per vertex; then the
    surface texture modulated by that diffuse term."""
    bump = Combine("DOT3_RGB", "REPLACE",
                   (CombineArg("TEXTURE", "SRC_COLOR"), CombineArg("PRIMARY_COLOR", "SRC_COLOR"),
                    CombineArg("CONSTANT", "SRC_ALPHA")),
                   (CombineArg("PRIMARY_COLOR", "SRC_ALPHA"),) * 3)
    shade = Combine("MODULATE", "REPLACE",
                    (CombineArg("PREVIOUS", "SRC_COLOR"), CombineArg("TEXTURE", "SRC_COLOR"),
                     CombineArg("CONSTANT", "SRC_ALPHA")),
                    (CombineArg("PREVIOUS", "SRC_ALPHA"),) * 3)
    return (TextureUnit(_texture("normal-map"), NEAREST, _stage("COMBINE", colour, bump)),
            TextureUnit(_texture("bricks"), NEAREST, _stage("COMBINE", colour, shade)))


RECIPE_UNITS = {"detail": _detail, "lightmap-x2": _lightmap_x2, "dot3": _dot3}


def scene(state: State, size, model=None) -> Frame:
    """The gradient quad and the lit sphere; a model from a file takes the sphere's place,
    its vertex colours the primary colour (lit like the sphere where it has none)."""
    stages = _scene_stages(state)
    units = tuple(unit for unit, _ in stages)
    light_as_colour = state["mode"] == "COMBINE" and state["recipe"] == "dot3"
    # The result's alpha made visible: the quad and sphere are blended over a checkerboard
    # by the framebuffer (glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA)), a step after
    # the texture environment, not one of its modes; where A < 1 the squares show through.
    draws = [Draw(_gradient_quad(light_as_colour), Material(units, blend=True), _QUAD_MODEL)]
    if all(with_sphere for _, with_sphere in stages):
        mesh = _sphere(light_as_colour) if model is None else \
            _model_colours(model, light_as_colour)
        draws.append(Draw(mesh, Material(units, cull_back_faces=True, blend=True),
                          _SPHERE_MODEL))
    draws.append(_checkerboard())  # drawn first all the same: it is opaque
    aspect = size[0] / size[1]
    half_tan = np.tan(np.radians(22.5)) * max(1.0, 1.6 / aspect)
    camera = Camera(eye=(0.0, 0.0, 4.2), fov_y_degrees=float(np.degrees(2 * np.arctan(half_tan))),
                    near=0.5, far=20.0)
    return Frame(camera, tuple(draws), clear_color=BACKGROUND)


CHECKER_GREYS = (107, 158)  # the two squares' 8-bit greys, as paint programs draw them
CHECKER_SQUARES = (64, 64)  # across and up: 1/4 unit each, filling the view from 1:2 to 3:1
# Texels per square side. NEAREST may read either texel within 1/16 texel of an edge
# (conformance's subtexel_bits): with squares of one texel every texel edge is a square's,
# with 8 only one in 8 is. What remains is the squares' own edges, which move with a vertex
# moved 1/16 pixel: at the grid's 128 x 128 (squares 4 pixels wide) 11% of the picture's
# pixels may show either grey (measured), within the technique's cap.
CHECKER_TEXELS = 8


@memo(size=1)
def _checkerboard() -> Draw:
    """The squares behind the scene, 1.5 units behind the quad and the sphere: one quad with
    a two-by-two-squares texture repeated, read NEAREST with REPLACE of an RGB texture
    (A = Ap = 1), so it is the same in every mode and opaque."""
    dark, light = ((grey, grey, grey, 255) for grey in CHECKER_GREYS)
    squares = np.array([[dark, light], [light, dark]], dtype=np.uint8)
    texels = np.repeat(np.repeat(squares, CHECKER_TEXELS, axis=0), CHECKER_TEXELS, axis=1)
    texture = ImageTexture(texels, base_format="RGB", label="checkerboard")
    columns, rows = CHECKER_SQUARES
    half_width, half_height = columns / 8, rows / 8
    corners = ((-half_width, -half_height, -1.5), (half_width, -half_height, -1.5),
               (half_width, half_height, -1.5), (-half_width, half_height, -1.5))
    uv = ((0, 0), (columns / 2, 0), (columns / 2, rows / 2), (0, rows / 2))
    unit = TextureUnit(texture, NEAREST, _stage("REPLACE", (0.0, 0.0, 0.0, 1.0)))
    return Draw(quad(corners, uv=uv, label="checkerboard"), Material((unit,)))


_QUAD_MODEL = model_tuple(glm.translate(glm.vec3(-1.05, 0.0, 0.0)) *
                          glm.rotate(glm.radians(12.0), glm.vec3(0, 1, 0)) *
                          glm.scale(glm.vec3(0.9)))
_SPHERE_MODEL = model_tuple(glm.translate(glm.vec3(1.05, 0.0, 0.0)) * glm.scale(glm.vec3(0.9)))


def _light_in(model: tuple[float, ...]) -> np.ndarray:
    """The light direction in the object space of a model matrix (rotation and scale)."""
    inverse = glm.inverse(glm.mat3(glm.mat4(*model)))
    return np.array(glm.normalize(inverse * LIGHT))


@memo(size=2)
def _gradient_quad(light_as_colour: bool):
    corners = ((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))
    if not light_as_colour:
        return quad(corners, colors=QUAD_COLOURS)
    light = _light_in(_QUAD_MODEL)  # the quad's tangent frame is x, y, z itself
    colours = np.tile([*(light * 0.5 + 0.5), 1.0], (4, 1))
    return quad(corners, colors=colours)


def _sphere(light_as_colour: bool):
    """The sphere with, per vertex, diffuse light as its colour (ambient + N.L), or for DOT3
    the light vector in the vertex's tangent frame encoded as a colour (l * 0.5 + 0.5)."""
    return _coloured(sphere(), light_as_colour)


def _model_colours(model, light_as_colour: bool) -> Mesh:
    """A model's mesh with its own vertex colours, or, without them or for DOT3, the
    sphere's colours computed on it (built once per model)."""
    if model.has_colors and not light_as_colour:
        return model.mesh
    return _coloured(model.mesh, light_as_colour)


@memo(size=4)  # the sphere's two and a model's two
def _coloured(base: Mesh, light_as_colour: bool) -> Mesh:
    light = _light_in(_SPHERE_MODEL)
    normals = base.normals.astype(np.float64)
    if light_as_colour:
        tangents = base.tangents[:, :3].astype(np.float64)
        bitangents = np.cross(normals, tangents) * base.tangents[:, 3:]
        local = np.stack([tangents @ light, bitangents @ light, normals @ light], axis=1)
        colours = np.concatenate([local * 0.5 + 0.5, np.ones((len(local), 1))], axis=1)
    else:
        diffuse = 0.15 + 0.85 * np.clip(normals @ light, 0.0, 1.0)
        colours = np.stack([diffuse, diffuse * 0.96, diffuse * 0.9, np.ones_like(diffuse)], 1)
    return Mesh.build(base.positions, base.indices, base.uv, normals=base.normals,
                      colors=colours, label=base.label)


# -- the tables ----------------------------------------------------------------------------

SHORT_FORMATS = {"ALPHA": "A", "LUMINANCE": "L", "LUMINANCE_ALPHA": "LA", "INTENSITY": "I",
                 "RGB": "RGB", "RGBA": "RGBA"}
SHORT_OPERANDS = {"SRC_COLOR": "C", "ONE_MINUS_SRC_COLOR": "1-C", "SRC_ALPHA": "A",
                  "ONE_MINUS_SRC_ALPHA": "1-A"}
SHOW_ALPHA = Combine("REPLACE", "REPLACE", (CombineArg("PREVIOUS", "SRC_ALPHA"),) * 3,
                     (CombineArg("PREVIOUS", "SRC_ALPHA"),) * 3)


def _grid(size, rows: int, columns: int, squares_per_cell: int):
    """Cell positions for a labelled table on whole pixels: (canvas, square side, x of each
    column, y of each row (top row first), label scale or 0 when too small for labels)."""
    labels = size[0] >= 360 and size[1] >= 200
    label_scale = 1
    left = 66 if labels else 4
    top_room = 14 if labels else 4
    gap = 2
    side = int(min((size[0] - left - 4) / columns / squares_per_cell - gap,
                   (size[1] - top_room - 4) / rows - gap))
    side = max(side, 2)
    xs = [left + c * (squares_per_cell * (side + gap) + 2) for c in range(columns)]
    ys = [size[1] - top_room - (r + 1) * (side + gap) for r in range(rows)]
    canvas = Canvas(size, size[0] / 2, size[1] / 2, size[1] / 2)  # world = pixels
    return canvas, side, xs, ys, label_scale if labels else 0


# Table cells put a whole number of pixels over the texture's 128 texels: without a nudge,
# whole columns of pixel centres would fall exactly on texel edges, where NEAREST may go
# either way. A third of a texel off the grid, they never do.
CELL_UV = tuple((u + 0.37 / 128, v + 0.37 / 128) for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)))


def _cell(x, y, side, units, colours=QUAD_COLOURS):
    corners = ((x, y, 0), (x + side, y, 0), (x + side, y + side, 0), (x, y + side, 0))
    return Draw(quad(corners, uv=CELL_UV, colors=colours, label="cell"), Material(units))


def _inputs_row(canvas, inputs, x0: int, y: int, side: int) -> list[Draw]:
    """The table's inputs, under its last row: each a cell as the table draws it (units, and
    vertex colours) and its name to the right, so a reader can check a cell by eye."""
    draws = [canvas.label("INPUTS", (4, y + side / 2 - 4), (0, 0))]
    stride = side + 40  # a cell and room for its name
    for index, (name, units, colours) in enumerate(inputs):
        x = x0 + index * stride
        draws.append(_cell(x, y, side, units, colours))
        draws.append(canvas.label(name, (x + side, y + side / 2 - 4), (4, 0)))
    return draws


@memo(size=8)
def table_frame(state_items: tuple, size: tuple[int, int]) -> Frame:
    """The tables stand still: 30 to 60 cells built once per state and size, not at every
    frame (building them took 12 ms)."""
    state = dict(state_items)
    if state["view"] == "table":
        return modes_table(state, size)
    return combine_table(state, size)


def modes_table(state: State, size) -> Frame:
    """Every basic mode (rows) for every base format (columns): the colour, and beside it
    the alpha shown as grey by a second stage (COMBINE REPLACE with Arg0 = PREVIOUS alpha)."""
    colour = state["color"]
    canvas, side, xs, ys, label_scale = _grid(size, len(TABLE_MODES) + 1, len(BASE_FORMATS), 2)
    show_alpha = TextureUnit(_texture("decal"), NEAREST, _stage("COMBINE", colour, SHOW_ALPHA))
    draws = []
    if label_scale:  # Cp the vertex colours, Cs the decal (RGBA), Cc the environment colour
        flat = ((*colour[:3], 1.0),) * 4
        draws += _inputs_row(canvas, (
            ("CP", (), QUAD_COLOURS),
            ("CS", (TextureUnit(_texture("decal"), NEAREST, _stage("REPLACE", colour)),),
             QUAD_COLOURS),
            ("CC", (), flat)), xs[0], ys[-1], side)
    for row, mode in enumerate(TABLE_MODES):
        for column, base_format in enumerate(BASE_FORMATS):
            unit = TextureUnit(_texture("decal", base_format), NEAREST, _stage(mode, colour))
            x, y = xs[column], ys[row]
            draws.append(_cell(x, y, side, (unit,)))
            draws.append(_cell(x + side + 2, y, side, (unit, show_alpha)))
            if label_scale and row == 0:
                draws.append(canvas.label(SHORT_FORMATS[base_format], (x, y + side), (1, 3)))
        if label_scale:
            draws.append(canvas.label(mode, (4, ys[row] + side / 2 - 4), (0, 0)))
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


def combine_table(state: State, size) -> Frame:
    """Every COMBINE RGB function (rows) with every operand of Arg0 = the texture (columns);
    Arg1 from the option `source`, Arg2 the environment colour's alpha. Unit 0 lays down the
    lightmap, so PREVIOUS is not the vertex colour."""
    colour = state["color"]
    scale = float(state["scale"])
    canvas, side, xs, ys, label_scale = _grid(size, len(COMBINE_RGB_FUNCTIONS) + 1,
                                              len(RGB_OPERANDS), 1)
    first = TextureUnit(_texture("lightmap"), NEAREST, _stage("REPLACE", colour))
    draws = []
    if label_scale:  # Arg0 the decal, Arg1 the source asked for, Arg2 the constant's alpha
        source = {"PREVIOUS": ((first,), QUAD_COLOURS), "PRIMARY_COLOR": ((), QUAD_COLOURS),
                  "CONSTANT": ((), ((*colour[:3], 1.0),) * 4)}[state["source"]]
        grey = ((colour[3],) * 3 + (1.0,),) * 4
        draws += _inputs_row(canvas, (
            ("A0", (TextureUnit(_texture("decal"), NEAREST, _stage("REPLACE", colour)),),
             QUAD_COLOURS),
            ("A1", *source), ("A2", (), grey)), xs[0], ys[-1], side)
    for row, function in enumerate(COMBINE_RGB_FUNCTIONS):
        for column, operand in enumerate(RGB_OPERANDS):
            combine = Combine(function, "REPLACE",
                              (CombineArg("TEXTURE", operand),
                               CombineArg(state["source"], "SRC_COLOR"),
                               CombineArg("CONSTANT", "SRC_ALPHA")),
                              rgb_scale=scale, alpha_scale=scale)
            unit = TextureUnit(_texture("decal"), NEAREST, _stage("COMBINE", colour, combine))
            x, y = xs[column], ys[row]
            draws.append(_cell(x, y, side, (first, unit)))
            if label_scale and row == 0:
                draws.append(canvas.label(SHORT_OPERANDS[operand], (x, y + side), (1, 3)))
        if label_scale:
            draws.append(canvas.label(function, (4, ys[row] + side / 2 - 4), (0, 0)))
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


TECHNIQUE = BlendModes()
