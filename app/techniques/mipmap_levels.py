"""Mipmap levels: what the hardware selects, and what the levels hold.

- colours: every level replaced by a solid colour, on the receding ground plane: which level
  is sampled where becomes visible (and, with *_MIPMAP_LINEAR, how two are blended).
- lod: the level of detail itself, per pixel, from textureQueryLod, as a heat map.
- texture: the texture with the chain chosen (hardware, or the CPU box filter averaging the
  stored values or light).
- chain: the levels side by side, t0, t1 = 1/2, t2 = 1/4, ... down to 1 x 1, as on the
  lecture's slide; each drawn with GL_TEXTURE_MIN_LOD = GL_TEXTURE_MAX_LOD = its level.
"""

from __future__ import annotations

import numpy as np

from app import textures
from app.core.geometry import ground, rectangle
from app.core.memo import memo
from app.core.scene import (
    Draw,
    Frame,
    ImageTexture,
    Inset,
    Material,
    Sampler,
    TexEnvStage,
    TextureEnvironment,
    TextureUnit,
)
from app.imaging.mipmap import box_chain, level_sizes
from app.imaging.procedural import fine_checker
from app.shading.lod import LodHeatMap, lod_colour
from app.techniques.base import Inputs, Option, Range, State, Technique
from app.techniques.canvas import Canvas, legend_inset
from app.techniques.minification import SKY, scene_camera
from app.techniques.tolerances import TEXEL_EDGES, Cap, Numbers, Rule, Rules, Tolerance

BACKGROUND = (30 / 255, 32 / 255, 38 / 255, 1.0)
# One colour per level, in whole 8-bit steps: red, orange, yellow, green, cyan, blue,
# purple, magenta, white, grey.
LEVEL_COLOURS = ((230, 40, 40), (245, 140, 30), (240, 220, 40), (60, 190, 70), (40, 200, 210),
                 (40, 90, 230), (130, 60, 210), (220, 60, 190), (245, 245, 245), (120, 120, 120))
SIZES = {"256x256": (256, 256), "200x120": (200, 120)}
MIP_FILTERS = ("NEAREST_MIPMAP_NEAREST", "LINEAR_MIPMAP_NEAREST", "NEAREST_MIPMAP_LINEAR",
               "LINEAR_MIPMAP_LINEAR")
LABELLED_LEVELS = 5  # t0 .. t4 get a label in the chain view; smaller ones are too small


def _on_ground(state: State) -> bool:
    return state["view"] in ("colours", "texture")


def _shows_texture(state: State) -> bool:
    return state["view"] in ("texture", "chain")


def _cpu_chain(state: State) -> bool:
    return _shows_texture(state) and state["source"] == "cpu"


OPTIONS = (
    Option("view", ("colours", "lod", "texture", "chain"), "colours", "v",
           "levels as solid colours, the level of detail as a heat map, the texture, or the "
           "chain itself",
           gl=lambda v: {"colours": "each level a solid colour: which one is sampled where",
                         "lod": "textureQueryLod(sampler, uv).y: blue -1 ... purple 9",
                         "texture": "the texture on the ground plane",
                         "chain": "GL_TEXTURE_MIN_LOD = GL_TEXTURE_MAX_LOD = k per level"}[v],
           needs=lambda v, features: None if v != "lod" or features.query_lod else
           "the heat map needs textureQueryLod (OpenGL 4.0), which this context lacks"),
    Option("filter", MIP_FILTERS, "NEAREST_MIPMAP_NEAREST", "f",
           "the one level the pixel's footprint picks (lambda = log2 of texels per pixel along "
           "its longer axis: slant counts as well as distance), or the two closest blended",
           gl=lambda v: f"GL_TEXTURE_MIN_FILTER = GL_{v}", used_when=_on_ground),
    Option("texture", ("pebbles", "fine", "image"), "pebbles", "t",
           "a photo-like picture, a one-texel black and white checker (its true average is "
           "half the light), or your image at the chosen size (--texture FILE; pebbles when "
           "none is given)", gl=lambda v: "black/white texels: average light 0.5 = sRGB 188, "
           "not 128" if v == "fine" else v,
           used_when=_shows_texture),
    Option("source", ("cpu", "hardware"), "cpu", "m",
           "who builds the chain: texlab's box filter, or glGenerateMipmap",
           gl=lambda v: "glTexImage2D for each level of the CPU chain" if v == "cpu"
           else "glGenerateMipmap(GL_TEXTURE_2D)", used_when=_shows_texture),
    Option("averaging", ("box", "srgb"), "box", "a",
           "the CPU chain averages the stored values, or the light (decode sRGB, average, "
           "encode): naive averaging darkens",
           gl=lambda v: "mean of 2 x 2 stored values" if v == "box"
           else "mean of 2 x 2 in linear light", used_when=_cpu_chain),
    Option("size", tuple(SIZES), "256x256", "z",
           "a power-of-two texture, or 200 x 120 whose odd levels (25 x 15 ...) are averaged "
           "by the area each texel covers",
           gl=lambda v: f"{v}: {len(level_sizes(*SIZES[v]))} levels"),
    # GL 4.6 8.14.3: lambda is clamped to [MIN_LOD, MAX_LOD] (relative to the base level);
    # levels run from BASE_LEVEL, which becomes level 0 of the selection, to
    # q = min(p, MAX_LEVEL). The grid samples either side of level 1's boundary.
    Option("min_lod", Range(-4, 8, 0.25, boundaries=(1.0,)), -4.0, "n",
           "GL_TEXTURE_MIN_LOD: lambda never below it (above 0 nothing is magnified)",
           gl=lambda v: f"GL_TEXTURE_MIN_LOD = {v:g}", used_when=_on_ground),
    Option("max_lod", Range(-4, 8, 0.25, boundaries=(1.0,)), 8.0, "x",
           "GL_TEXTURE_MAX_LOD: lambda never above it: the far ground keeps finer levels",
           gl=lambda v: f"GL_TEXTURE_MAX_LOD = {v:g}", used_when=_on_ground),
    Option("base_level", Range(0, 8, 1, integer=True), 0, "b",
           "GL_TEXTURE_BASE_LEVEL: the finest level used; lambda counts from it",
           gl=lambda v: f"GL_TEXTURE_BASE_LEVEL = {v}", used_when=_on_ground),
    Option("max_level", Range(0, 8, 1, integer=True), 8, "l",
           "GL_TEXTURE_MAX_LEVEL: the coarsest level used (below the base level the "
           "texture is incomplete: black)",
           gl=lambda v: f"GL_TEXTURE_MAX_LEVEL = {v}", used_when=_on_ground),
)


class MipmapLevels(Technique):
    name = "mipmap-levels"
    title = "Mipmap levels"
    summary = "which level the hardware selects where, and what the levels hold"
    options = OPTIONS
    image_option = {"texture": "image", "view": "texture"}
    showcase = (
        {},
        {"filter": "LINEAR_MIPMAP_LINEAR"},
        {"view": "lod"},
        {"view": "chain"},
        {"view": "chain", "texture": "fine"},
        {"view": "chain", "texture": "fine", "averaging": "srgb"},
    )
    tolerances = Rules(
        Rule({"view": "chain"}, Tolerance(
            0, 0.02, "each level drawn at its own LOD with NEAREST: exact")),
        Rule({"view": "lod", "model": "llvmpipe"}, Tolerance(
            1, 0.05, "llvmpipe's lambda modelled exactly; the colour ramp is interpolated in "
                     "float32 and in float64")),
        Rule({"view": "lod"}, Tolerance(
            5, 0.05, "llvmpipe's lambda is within 0.043 of log2 (the spec allows it), and the ramp "
                     "changes by up to 0.38 per unit of lambda: up to 4 steps")),
        Rule({"filter": "NEAREST_MIPMAP_NEAREST"}, Tolerance(
            0, 0.08, "nearest texel of the level chosen; level boundaries within llvmpipe's log2 "
                     "approximation are ties")),
        Rule({"model": "llvmpipe"}, Tolerance(
            0, 0.35, "llvmpipe's fast log2, 8-bit weights and lerps and truncated mip weight, "
                     "modelled exactly; weight steps within the error bounds are ties (many where "
                     "neighbouring levels are different solid colours)")),
        Rule({"filter": "LINEAR_MIPMAP_NEAREST", "max_lod": Numbers(below=3)}, Tolerance(
            1, 0.2, "GL_TEXTURE_MAX_LOD keeps the far ground on a fine level, minified without "
                    "a coarser one: samples on steep slopes there are ties")),
        Rule({"filter": "LINEAR_MIPMAP_NEAREST"}, Tolerance(
            1, 0.08, "8-bit fixed-point bilinear against float64 within the level chosen")),
        Rule({"view": "colours"}, Tolerance(
            12, 0.05, "neighbouring levels are colours up to 255 steps apart, and the blend weight "
                      "frac(lambda) moves with llvmpipe's log2 approximation (0.043): up to 11 "
                      "steps; bounded statistically (measured: 55% within 1 LSB, 60% within 2)",
            min_within_1=0.5, min_within_2=0.55, min_psnr_db=40.0)),
        default=Tolerance(
            10, 0.08, "the blend weight frac(lambda) moves with llvmpipe's log2 approximation; on "
                      "the black and white checker that is up to 9 steps (measured: 95% within 1 "
                      "LSB)", min_within_1=0.93, min_within_2=0.94))
    caps = Rules(
        Rule({"view": ("colours", "lod")}, Cap(
            0.60, "the levels are solid colours (or lambda is shown as a colour ramp), and lambda "
                  "may lie anywhere in [log2 max(mu, mv), log2 (mu + mv)], a whole level on an "
                  "isotropic footprint: about half the pixels may show either of two colours")),
        default=TEXEL_EDGES)

    def build(self, state: State, inputs: Inputs) -> Frame:
        size = SIZES[state["size"]]
        if state["view"] == "chain":
            return chain_view(picture(state["texture"], size, state["source"],
                                      state["averaging"], inputs.user_texture), inputs.size)
        if state["view"] == "texture":
            texture = picture(state["texture"], size, state["source"], state["averaging"],
                              inputs.user_texture)
        else:
            texture = level_colours(size)
        sampler = Sampler(min_filter=state["filter"], mag_filter="LINEAR",
                          min_lod=float(state["min_lod"]), max_lod=float(state["max_lod"]))
        unit = TextureUnit(texture, sampler, TexEnvStage("REPLACE"),
                           base_level=state["base_level"], max_level=state["max_level"])
        material = Material((unit,), shading=LodHeatMap() if state["view"] == "lod" else
                            TextureEnvironment())
        legend = legend_for(state["view"], size, inputs.size)
        return Frame(scene_camera("ground"), (Draw(ground(), material),), clear_color=SKY,
                     insets=() if legend is None else (legend,))


LAMBDAS = range(-1, 10)  # the heat map's scale, one swatch per whole lambda


def legend_for(view: str, texture_size, size) -> Inset | None:
    """What the colours mean, top left: the level of each colour, or lambda's scale. None
    where the picture is too small to hold it."""
    if view == "colours":
        count = len(level_sizes(*texture_size))
        entries = [((*(c / 255 for c in LEVEL_COLOURS[k % len(LEVEL_COLOURS)]), 1.0), f"t{k}")
                   for k in range(count)]
        legend = legend_inset(entries, 8, size[1], BACKGROUND, "LEVEL")
    elif view == "lod":
        colours = lod_colour(np.array(LAMBDAS, dtype=float))  # the heat map's own ramp
        entries = [(tuple(colour), str(value)) for colour, value in zip(colours, LAMBDAS,
                                                                       strict=True)]
        legend = legend_inset(entries, 8, size[1], BACKGROUND, "LAMBDA = LOG2 TEXELS/PIXEL")
    else:
        return None
    fits = legend.rect[2] + 16 <= size[0] and legend.rect[1] >= size[1] // 2
    return legend if fits else None


@memo(size=4)
def level_colours(size: tuple[int, int]) -> ImageTexture:
    """A texture whose every level is one solid colour: level 0 red, level 1 orange, ..."""
    images = [np.full((h, w, 4), (*LEVEL_COLOURS[k % len(LEVEL_COLOURS)], 255), dtype=np.uint8)
              for k, (w, h) in enumerate(level_sizes(*size))]
    return ImageTexture(images[0], mipmaps="chain", levels=tuple(images[1:]),
                        label="level-colours")


@memo(size=16)
def picture(name: str, size: tuple[int, int], source: str, averaging: str,
            user_texture: ImageTexture | None = None) -> ImageTexture:
    if name == "fine":
        pixels = fine_checker(*size)
    elif name == "image" and user_texture is not None:
        pixels = resized(user_texture.pixels, size)
    else:
        pixels = textures.shipped("pebbles").pixels[: size[1], : size[0]]
    label = user_texture.label if name == "image" and user_texture is not None else name
    if source == "hardware":
        return ImageTexture(pixels, mipmaps="hardware", label=label)
    return ImageTexture(pixels, mipmaps="chain", label=label,
                        levels=tuple(box_chain(pixels, srgb=averaging == "srgb")))


def resized(pixels: np.ndarray, size: tuple[int, int]) -> np.ndarray:
    """The user's image at the view's texture size (its levels then have the sizes the size
    option names)."""
    from PIL import Image

    if (pixels.shape[1], pixels.shape[0]) == size:
        return pixels
    return np.asarray(Image.fromarray(pixels).resize(size, Image.Resampling.LANCZOS))


@memo(size=8)
def chain_view(texture: ImageTexture, size: tuple[int, int]) -> Frame:
    """The chain laid out as the classic mipmap figure: t0, and beside it t1, t2, ... stacked
    from the top (their heights sum to less than t0's). Where the picture is big enough the
    scale is a power of two, t0 at 1:1 or larger, so each texel covers whole pixels (at 0.8x
    a one-texel checker moires). Each labelled level carries its name, and its value where
    every texel holds the same one (the one-texel checker's 128 against 188). The same
    figure every frame of a state: built once."""
    levels = level_sizes(*texture.size)
    margin, gap, label_room = 12, 6, 20
    column = levels[1][0] if len(levels) > 1 else 0
    label_width = 8 * 6  # "t1  128": room for the labels right of the column
    fit = min((size[0] - 2 * margin - 2 * gap - label_width) / (levels[0][0] + column),
              (size[1] - 2 * margin - label_room) / levels[0][1])
    scale = 2.0 ** np.floor(np.log2(fit)) if fit >= 1 else fit
    canvas = Canvas(size, size[0] / 2, size[1] / 2, size[1] / 2)  # world = pixels
    label_scale = max(1, size[1] // 240)
    # The column hangs from the top (t0's label room beside it); the levels too small to
    # label sit in a row under the last labelled one.
    x_column = margin + levels[0][0] * scale + gap
    draws, y, x_row = [], size[1] - margin, x_column
    for level, (width, height) in enumerate(levels):
        if level == 0:
            x, bottom = float(margin), float(margin)
        elif level <= LABELLED_LEVELS:
            x, bottom = x_column, y - height * scale
            y = bottom - gap
            x_row = x_column + width * scale + gap
        else:
            x, bottom = x_row, y + gap
            x_row += width * scale + gap
        sampler = Sampler("NEAREST_MIPMAP_NEAREST", "NEAREST", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE",
                          min_lod=float(level), max_lod=float(level))
        unit = TextureUnit(texture, sampler, TexEnvStage("REPLACE"))
        right, level_top = x + width * scale, bottom + height * scale
        draws.append(Draw(rectangle(x, bottom, right, level_top), Material((unit,))))
        if level < LABELLED_LEVELS:
            text = level_label(texture, level)
            anchor, offset = ((x, level_top), (0, 4)) if level == 0 else \
                ((right, level_top), (4, -9 * label_scale))
            draws.append(canvas.label(text, anchor, offset, label_scale))
    return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND)


def level_label(texture: ImageTexture, level: int) -> str:
    """`t1`, or `t1  128` where every texel of the level holds one grey value. Only a CPU
    chain's levels are known here; the hardware's are built on the GPU."""
    name = f"t{level}"
    pixels = texture.pixels if level == 0 else (
        texture.levels[level - 1] if texture.levels else None)
    if pixels is None or level == 0:
        return name
    rgb = pixels[..., :3]
    if (rgb == rgb.flat[0]).all():
        return f"{name}  {int(rgb.flat[0])}"
    return name


TECHNIQUE = MipmapLevels()
