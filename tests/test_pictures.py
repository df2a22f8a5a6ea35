"""Pictures that make their point (issue 15): the magnifier where filtering shows, legends
for the marks and colours, the mip chain at 1:1 with its numbers."""

import numpy as np
import pytest

from app.techniques import get
from app.techniques.base import Inputs

SIZE = (320, 240)


def render(renderer, technique, size=SIZE, **overrides):
    technique = get(technique)
    return renderer.render(technique.frame(technique.state(overrides), Inputs(size)), size)


def test_the_magnifier_looks_where_texels_of_different_colours_meet(renderer):
    from app.techniques.magnification import MAGNIFIER_PIXELS, magnifier_centre

    for texture, zoom in (("pixel-art", 8), ("pixel-art", 4), ("checker8", 16)):
        plain = render(renderer, "magnification", texture=texture, zoom=zoom, magnifier="off")
        x0 = (SIZE[0] - 16 * zoom) // 2 if texture == "pixel-art" else (SIZE[0] - 8 * zoom) // 2
        y0 = (SIZE[1] - 16 * zoom) // 2 if texture == "pixel-art" else (SIZE[1] - 8 * zoom) // 2
        texels = 16 if texture == "pixel-art" else 8
        x, y = magnifier_centre(texture, SIZE, (x0, y0), zoom, texels)
        if texture == "pixel-art":  # the picture's centre is a plain wall
            assert (x, y) != (SIZE[0] // 2, SIZE[1] // 2)
        half = MAGNIFIER_PIXELS // 2
        rows = slice(SIZE[1] - y - half, SIZE[1] - y + half)  # row 0 of a picture is on top
        seen = plain[rows, x - half:x + half, :3].reshape(-1, 3)
        assert len(np.unique(seen, axis=0)) >= 2, (texture, zoom)


def test_the_magnifier_says_what_its_marks_are(renderer):
    for filter_, rows in (("NEAREST", 1), ("LINEAR", 2)):
        technique = get("magnification")
        frame = technique.frame(technique.state({"filter": filter_}), Inputs(SIZE))
        magnifier, legend = frame.insets
        assert legend.rect[1] == magnifier.rect[1] + magnifier.rect[3] + 2
        labels = [d for d in legend.frame.draws if d.material.units]
        assert len(labels) == rows


def test_the_chain_shows_t0_at_one_to_one_and_prints_128_against_188(renderer):
    from app.techniques.mipmap_levels import chain_view, level_label, picture

    for averaging, grey in (("box", 128), ("srgb", 188)):
        texture = picture("fine", (256, 256), "cpu", averaging)
        assert level_label(texture, 1) == f"t1  {grey}" and level_label(texture, 0) == "t0"
        shot = renderer.render(chain_view(texture, (480, 300)), (480, 300))[..., 0].astype(int)
        t0 = shot[300 - 12 - 256:300 - 12, 12:12 + 256]  # margin 12, bottom-left
        assert set(np.unique(t0)) == {0, 255}
        assert (t0[:, 1:] != t0[:, :-1]).all() and (t0[1:] != t0[:-1]).all()  # texel = pixel
    hardware = picture("fine", (256, 256), "hardware", "box")
    assert level_label(hardware, 1) == "t1"  # built on the GPU: no value known here


def _colours(picture):
    return {tuple(int(c) for c in p) for p in picture[..., :3].reshape(-1, 3)}


def test_legends_show_the_level_colours_the_lambda_scale_and_the_frame_colours(gl4):
    renderer = gl4  # the lambda legend is drawn beside the heat map
    from app.cpu.renderer import lod_colour
    from app.techniques.bump_mapping import FRAME_COLOURS
    from app.techniques.mipmap_levels import LAMBDAS, LEVEL_COLOURS

    size = (640, 400)
    top = slice(0, 24)  # the legends sit top left, over the sky or the background
    levels = _colours(render(renderer, "mipmap-levels", size)[top])
    assert {tuple(c) for c in LEVEL_COLOURS[:9]} <= levels  # t0 .. t8 of 256 x 256
    heat = _colours(render(renderer, "mipmap-levels", size, view="lod")[top])
    ramp = np.round(lod_colour(np.array(LAMBDAS, dtype=float))[:, :3] * 255).astype(int)
    assert {tuple(c) for c in ramp} <= heat
    frames = _colours(render(renderer, "bump-mapping", size, view="frames")[top])
    assert {tuple(round(c * 255) for c in colour[:3]) for colour in FRAME_COLOURS} <= frames
    small = render(renderer, "mipmap-levels", (128, 128))  # no room: no legend
    assert not {tuple(c) for c in LEVEL_COLOURS[5:9]} & _colours(small[:20])


def test_contact_sheet_captions_are_wrapped_whole_never_cut():
    from PIL import Image, ImageDraw

    from app.gallery import _font, _wrap, contact_sheet

    draw, font = ImageDraw.Draw(Image.new("RGB", (1, 1))), _font(13)
    text = ("Blend modes: mode=COMBINE, recipe=lightmap-x2, rgb=INTERPOLATE, "
            "operand=ONE_MINUS_SRC_ALPHA, source=CONSTANT")
    lines = _wrap(draw, text, font, 320)
    assert len(lines) > 1 and " ".join(lines) == text
    assert all(draw.textlength(line, font=font) <= 320 for line in lines)
    picture = np.zeros((40, 64, 4), dtype=np.uint8)
    one, three = (contact_sheet([(picture, t)]) for t in ("short", text))
    assert three.shape[0] > one.shape[0]  # room for every line


def test_the_nine_by_nine_in_the_slide_units_tilts_bu_4_by_76_degrees(renderer):
    import math

    technique = get("bump-mapping")
    for units, degrees in (("scaled", 21.4), ("slide", 76.0)):
        state = technique.state({"height": "nine", "surface": "quad", "units": units})
        frame = technique.frame(state, Inputs(SIZE))
        strength = frame.draws[0].material.lighting.strength
        heights = frame.draws[0].material.units[0].texture.pixels[..., 0] / 255.0
        bu = heights[8 - 7, 4] - heights[8 - 7, 6]  # the slide's texel (5, 7): bU = 4
        assert math.degrees(math.atan(strength * bu)) == pytest.approx(degrees, abs=0.5)
        (label,) = frame.insets  # the picture says which heights it uses
        text = [d for d in label.frame.draws][0].material.units[0].texture.label
        assert ("SLIDE UNITS" in text) == (units == "slide")
    pictures = [render(renderer, "bump-mapping", height="nine", surface="quad", units=u)
                for u in ("scaled", "slide")]
    assert (pictures[0] != pictures[1]).any(axis=2).mean() > 0.2


def test_the_blend_tables_show_their_inputs(renderer):
    size = (640, 400)
    for colour, rgb in (("orange", (255, 140, 0)), ("teal", (0, 160, 150))):
        table = render(renderer, "blend-modes", size, view="table", color=colour)
        assert rgb in _colours(table)  # Cc's swatch
        combine = render(renderer, "blend-modes", size, view="combine", color=colour,
                         source="CONSTANT")
        alpha = {"orange": 128, "teal": 230}[colour]
        assert (alpha, alpha, alpha) in _colours(combine) and rgb in _colours(combine)
    small = render(renderer, "blend-modes", (128, 128), view="table")
    assert (255, 140, 0) not in _colours(small)  # no room for labels: no inputs row


def test_an_exposure_where_overbright_matters_and_a_plain_floor(renderer):
    both, overbright = (render(renderer, "lightmaps", mode=mode, exposure=2)
                        for mode in ("both", "overbright"))
    assert (np.abs(both.astype(int) - overbright).max(axis=2) > 2).mean() >= 0.20
    as_baked = [render(renderer, "lightmaps", mode=mode) for mode in ("both", "overbright")]
    assert (np.abs(as_baked[0].astype(int) - as_baked[1]).max(axis=2) > 2).mean() < 0.20
    checker, plain = (render(renderer, "lightmaps", floor=floor) for floor in ("checker",
                                                                              "plain"))
    floor = (np.abs(checker.astype(int) - plain).max(axis=2) > 8)[:, 1:]  # where it differs
    assert floor.mean() > 0.1

    def steps(picture):  # the change from each pixel to the next along its row
        return np.abs(np.diff(picture[..., :3].astype(int), axis=1)).max(axis=2)[floor].mean()

    assert steps(plain) < steps(checker) / 2  # no checker: only the light changes


def test_the_vector_diagram_draws_n_prime_for_the_marked_texel(renderer):
    from app.techniques.bump_mapping import MARKED, VECTOR_COLOURS

    yellow = tuple(round(c * 255) for c in VECTOR_COLOURS["N'"][:3])
    for texel, (bu, bv) in MARKED.items():
        pictures = {units: render(renderer, "bump-mapping", SIZE, view="vectors",
                                  texel=f"{texel[0]},{texel[1]}", units=units)
                    for units in ("scaled", "slide")}
        for picture in pictures.values():
            assert yellow in _colours(picture)
        # under the text: N' leans further in the slide's units, unless the texel is flat
        same = np.array_equal(pictures["scaled"][60:], pictures["slide"][60:])
        assert same == (bu == bv == 0), texel


def test_a_displaced_sphere_shades_like_the_bumped_one_but_its_outline_moves(renderer):
    pictures = {name: render(renderer, "bump-mapping", light="low", **overrides)[..., :3]
                .astype(int) for name, overrides in (
                    ("smooth", {"method": "off"}), ("bumped", {"method": "bump"}),
                    ("displaced", {"method": "off", "mesh": "displaced"}))}
    background = pictures["smooth"][0, 0]
    outline = {name: (p != background).any(axis=2) for name, p in pictures.items()}
    assert np.array_equal(outline["bumped"], outline["smooth"])  # bump mapping: normals only
    assert (outline["displaced"] != outline["smooth"]).mean() > 0.003  # a new silhouette
    inside = outline["smooth"] & outline["displaced"]

    def luminance(name):
        return pictures[name][inside].mean(axis=1)

    # the detail the bumps add to the smooth sphere's shading: alike for both
    detail = {name: luminance(name) - luminance("smooth") for name in ("bumped", "displaced")}
    assert np.corrcoef(detail["bumped"], detail["displaced"])[0, 1] > 0.5
