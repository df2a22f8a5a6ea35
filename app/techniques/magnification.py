"""Magnification: pixels smaller than texels. A 16 x 16 (or 8 x 8) texture on a quad placed
on whole pixels, from 1:1 (texel and pixel grids coincide: every pixel centre is a texel
centre, and both filters give the texture itself) to 32 pixels per texel. NEAREST repeats
each texel as a block; LINEAR blends the four texels around each pixel's sample point.

The magnifier (an inset) looks at 8 x 8 pixels around the centre in texture space: the
texels as blocks with their grid, the pixels' sample points as magenta dots, and for LINEAR
the texel centres that it blends between as yellow squares.
"""

from __future__ import annotations

import math

from app import textures
from app.core.geometry import rectangle
from app.core.memo import memo
from app.core.scene import (
    Draw,
    Frame,
    ImageTexture,
    Inset,
    Material,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.techniques.base import Inputs, Option, Range, State, Technique
from app.techniques.canvas import Canvas
from app.techniques.tolerances import Cap, Numbers, Rule, Rules, Tolerance

BACKGROUND = (40 / 255, 42 / 255, 48 / 255, 1.0)
INSET_BACKGROUND = (16 / 255, 16 / 255, 20 / 255, 1.0)
SAMPLE, TEXEL_CENTRE = (1.0, 0.2, 0.6, 1.0), (1.0, 0.85, 0.2, 1.0)
GRID, OUTLINE = (0.05, 0.05, 0.08, 1.0), (1.0, 0.85, 0.2, 1.0)
TEXTURES = {"pixel-art": "pixel-art", "checker8": "tiny-checker"}
IMAGE_TEXELS = 16  # the user's image: its central 16 x 16 texels, the pixel art's size
MAGNIFIER_PIXELS = 8  # the magnifier shows this many pixels across
# Where the magnifier looks, in texels from the texture's bottom-left corner: a corner where
# colours meet, so the filters differ there (the pixel art's window corner, the checker's
# middle). On a plain colour both filters give that colour and the inset shows nothing.
MAGNIFIER_TEXEL = {"pixel-art": (4.0, 10.0), "checker8": (4.0, 4.0), "image": (8.0, 8.0)}


def _zoom(state: State, time: float, size: tuple[int, int], texels: int) -> float:
    """Pixels per texel. "approach" glides from 1 to 32 and back, 16 s a round trip; "fit"
    is the largest whole zoom at which the texture fills the window's shorter side."""
    if state["zoom"] == "approach":
        return 2.0 ** (5.0 * (1.0 - math.cos(2.0 * math.pi * time / 16.0)) / 2.0)
    if state["zoom"] == "fit":
        return float(max(1, min(size) // texels))
    return float(state["zoom"])


OPTIONS = (
    Option("texture", (*TEXTURES, "image"), "pixel-art", "t",
           "a 16 x 16 picture drawn texel by texel, an 8 x 8 checker, or the central 16 x 16 "
           "texels of your image (--texture FILE; pebbles when none is given)",
           gl=lambda v: "glTexImage2D(..., 8, 8, ...)" if v == "checker8"
           else "glTexImage2D(..., 16, 16, ...)"),
    Option("filter", ("NEAREST", "LINEAR"), "NEAREST", "f",
           "no filter (the texel the pixel maps to) or bilinear between the four around it",
           gl=lambda v: f"GL_TEXTURE_MAG_FILTER = GL_{v}"),
    # Keys double or halve the zoom; between powers of two texel edges fall anywhere on the
    # pixel grid. The grid samples either side of 2 (one texel across two pixels).
    Option("zoom", Range(1, 32, 1, log=True, boundaries=(2.0,), names=("approach", "fit"),
                         grid=(1.0, 2.0, 4.0, 8.0, 16.0, 32.0, "approach")), 8.0, "z",
           "pixels per texel, 1 to 32 (1 is the lucky 1:1 case); approach animates 1 to 32; "
           "fit fills the window",
           gl=lambda v: "1 texel = 1 pixel: the grids coincide" if v == 1
           else ("camera approaching: 1 to 32 pixels per texel" if v == "approach"
                 else "the largest whole zoom that fits the window" if v == "fit"
                 else f"1 texel = {v:g} x {v:g} pixels")),
    Option("magnifier", ("on", "off"), "on", "g",
           "an inset with the texel grid and the pixels' sample points",
           gl=lambda v: "inset: texture space around the centre" if v == "on" else "no inset"),
)


class Magnification(Technique):
    name = "magnification"
    title = "Magnification"
    summary = "pixels smaller than texels: no filter against bilinear"
    options = OPTIONS
    image_option = {"texture": "image"}
    showcase = (
        {"zoom": 1},
        {},
        {"filter": "LINEAR"},
        {"zoom": 32, "filter": "LINEAR"},
        {"texture": "checker8", "zoom": 16},
    )
    tolerances = Rules(
        Rule({"filter": "NEAREST", "zoom": Numbers(fractional=True)}, Tolerance(
            0, 0.06, "at a fractional zoom (1.5, 2.5 pixels per texel) texel edges fall on pixel "
                     "centres every few pixels: ties, still exact elsewhere (measured: 3.5%)")),
        Rule({"filter": "NEAREST"}, Tolerance(
            0, 0.02, "nearest texels are exact; pixel centres on texel edges are ties")),
        Rule({"model": "llvmpipe"}, Tolerance(
            0, 0.15, "llvmpipe's 8-bit bilinear weights and lerps, modelled exactly")),
        default=Tolerance(
            1, 0.15, "8-bit fixed-point bilinear against float64: one step; at 2 pixels per texel "
                     "the weights are 1/4 and 3/4, and a quarter of the results fall exactly "
                     "halfway between two steps: ties"))
    caps = Rules(
        default=Cap(
            0.35, "a texel magnified 8 times: a pixel within 1/16 texel of a texel edge may show "
                  "either texel, and the magnifier's grid lines and crosshair lie on pixel "
                  "centres, either side of which may own them (measured: up to 28%)"))

    def build(self, state: State, inputs: Inputs) -> Frame:
        width, height = inputs.size
        texture = magnified_texture(state["texture"], inputs.user_texture)
        texels = texture.size[0]
        zoom = _zoom(state, inputs.time, inputs.size, texels)
        side = texels * zoom
        # On whole pixels when the zoom allows: at 1:1 each pixel centre is a texel centre.
        x0, y0 = math.floor((width - side) / 2), math.floor((height - side) / 2)
        canvas = Canvas(inputs.size, width / 2, height / 2, height / 2)  # world = pixels
        sampler = Sampler(state["filter"], state["filter"], "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
        unit = TextureUnit(texture, sampler, TexEnvStage("REPLACE"))
        quad = rectangle(x0, y0, x0 + side, y0 + side)
        draws = [Draw(quad, Material((unit,)))]
        insets = ()
        if state["magnifier"] == "on" and min(inputs.size) // 3 >= MAGNIFIER_MIN_SIDE:
            centre = magnifier_centre(state["texture"], inputs.size, (x0, y0), zoom,
                                      texture.size[0])
            half = MAGNIFIER_PIXELS // 2
            draws.append(canvas.lines(_box(centre[0] - half, centre[1] - half,
                                           centre[0] + half, centre[1] + half), OUTLINE, 1.0))
            inset = magnifier(state, unit, inputs.size, centre, (x0, y0), zoom)
            legend = magnifier_legend(inset.rect, state["filter"] == "LINEAR", inputs.size)
            insets = (inset,) if legend is None else (inset, legend)
        return Frame(canvas.camera(), tuple(draws), clear_color=BACKGROUND, insets=insets)


def magnified_texture(name: str, user_texture) -> ImageTexture:
    if name != "image":
        return textures.shipped(TEXTURES[name])
    return central_texels(textures.user_image(user_texture), IMAGE_TEXELS)


@memo(size=4)
def central_texels(image: ImageTexture, side: int) -> ImageTexture:
    """The central side x side texels (fewer for a smaller image): magnified, a few texels
    fill the picture, as the pixel art's 16 do."""
    width, height = image.size
    side = min(side, width, height)
    x0, y0 = (width - side) // 2, (height - side) // 2
    return ImageTexture(image.pixels[y0:y0 + side, x0:x0 + side].copy(),
                        label=f"{image.label}:centre")


def magnifier_centre(name: str, size, origin, zoom: float, texels: int) -> tuple[int, int]:
    """The pixel the magnifier centres on: its texel corner on the screen, on whole pixels,
    or the picture's centre where that corner is off the picture (the largest zooms)."""
    u, v = MAGNIFIER_TEXEL[name]
    u, v = min(u, texels / 2), min(v, texels / 2)  # a smaller user image: its centre
    x, y = round(origin[0] + u * zoom), round(origin[1] + v * zoom)
    margin = MAGNIFIER_PIXELS
    if not (margin <= x <= size[0] - margin and margin <= y <= size[1] - margin):
        return size[0] // 2, size[1] // 2
    return x, y


LEGEND_ROW = 12  # pixels per line of the magnifier's legend


def magnifier_legend(rect, linear: bool, size) -> Inset | None:
    """What the magnifier's marks are, in an inset just above it (so that a split screen
    moves the two together): a mark and its name per line. None where it does not fit."""
    x, y, side, _ = rect
    entries = [(SAMPLE, "PIXEL SAMPLE")] + ([(TEXEL_CENTRE, "TEXEL CENTRE")] if linear else [])
    height = LEGEND_ROW * len(entries) + 2
    bottom = y + side + 2
    if bottom + height > size[1] or side < 80:
        return None
    canvas = Canvas((side, height), side / 2, height / 2, height / 2)  # world = pixels
    draws = []
    for row, (colour, name) in enumerate(reversed(entries)):
        mark = (5.5, 1 + LEGEND_ROW * row + LEGEND_ROW / 2)
        draws.append(canvas.dots([mark], colour, 5.0, layer=3))
        draws.append(canvas.label(name, (mark[0], round(mark[1]) - 4), (6, 0)))
    return Inset(Frame(canvas.camera(), tuple(draws), clear_color=INSET_BACKGROUND),
                 (x, bottom, side, height))


MAGNIFIER_MIN_SIDE = 8  # pixels: a smaller inset shows nothing (tiny windows go without)


def magnifier(state: State, unit: TextureUnit, size, centre, origin, zoom) -> Inset:
    """The inset: 8 x 8 pixels around `centre`, drawn in texel units of the texture."""
    side = (min(size) // 3) & ~1
    rect = ((size[0] - side - 8) & ~1, 8, side, side)
    texels = unit.texture.size[0]

    def in_texels(pixel_x, pixel_y):  # a point of the main picture, in texel units
        return (pixel_x - origin[0]) / zoom, (pixel_y - origin[1]) / zoom

    half = MAGNIFIER_PIXELS // 2
    cx, cy = in_texels(*centre)
    canvas = Canvas((side, side), cx, cy, 1.15 * half / zoom)
    left, right, bottom, top = canvas.inset(1.0)
    blocks = TextureUnit(unit.texture, Sampler("NEAREST", "NEAREST", "CLAMP_TO_EDGE",
                                               "CLAMP_TO_EDGE"), TexEnvStage("REPLACE"))
    picture = rectangle(0, 0, texels, texels)
    draws = [Draw(picture, Material((blocks,)))]
    columns = range(max(0, math.ceil(left)), min(texels, math.floor(right)) + 1)
    rows = range(max(0, math.ceil(bottom)), min(texels, math.floor(top)) + 1)
    grid = [((x, max(bottom, 0)), (x, min(top, texels))) for x in columns] + \
           [((max(left, 0), y), (min(right, texels), y)) for y in rows]
    if grid:
        draws.append(canvas.lines(grid, GRID, 1.0, layer=1))
    samples = [in_texels(centre[0] - half + i + 0.5, centre[1] - half + j + 0.5)
               for j in range(MAGNIFIER_PIXELS) for i in range(MAGNIFIER_PIXELS)]
    draws.append(canvas.dots(samples, SAMPLE, max(2.0, side / 40), layer=3))
    if state["filter"] == "LINEAR":
        centres = [(i + 0.5, j + 0.5) for i in range(texels) for j in range(texels)
                   if left <= i + 0.5 <= right and bottom <= j + 0.5 <= top]
        if centres:
            draws.append(canvas.dots(centres, TEXEL_CENTRE, max(4.0, side / 16), layer=2))
    draws.append(canvas.lines(_box(left, bottom, right, top), OUTLINE, 2.0, layer=4))
    return Inset(Frame(canvas.camera(), tuple(draws), clear_color=INSET_BACKGROUND), rect)


def _box(left, bottom, right, top):
    return [((left, bottom), (right, bottom)), ((right, bottom), (right, top)),
            ((right, top), (left, top)), ((left, top), (left, bottom))]


TECHNIQUE = Magnification()
