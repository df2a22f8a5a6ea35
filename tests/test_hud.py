"""What the HUD and help overlay say, without a window."""

import numpy as np

from app.core.orbit import Orbit
from app.core.scene import Camera
from app.techniques import get
from app.ui.hud import GREY, Kind, Row, hud_rows, render_text
from app.ui.session import help_rows


def test_hud_names_technique_values_opengl_state_and_frame_time():
    technique = get("texture-mapping")
    state = technique.state({"filter": "NEAREST"})
    lines = [row.text for row in hud_rows(technique, state, 16.7, "llvmpipe", False, None)]
    assert lines[0] == "1  Texture mapping"
    assert "[f] filter\tNEAREST\tGL_TEXTURE_MAG_FILTER, GL_TEXTURE_MIN_FILTER = GL_NEAREST" in lines
    assert lines[-1].startswith(" 16.7 ms/frame\tllvmpipe")


def test_hud_greys_unused_options_and_shows_messages():
    technique = get("texture-mapping")
    state = technique.state({"view": "texture-space"})
    message = Row("shader error: shaders/x.frag:3: oops", kind=Kind.ERROR)
    rows = hud_rows(technique, state, 1.0, "gpu", True, message)
    env = next(row for row in rows if row.label == "[e] env")
    assert env.kind == Kind.UNUSED and env.line == (env.text, GREY)
    assert env.text.endswith("unused here")  # what the greyed row says, not how it is known
    assert rows[-1] == message and rows[-2].values == ("gpu", "paused", "H: help")


def test_help_lists_every_key():
    technique = get("texture-mapping")
    text = "\n".join(row.text for row in help_rows(technique))
    for option in technique.options:
        assert f"{option.key} / Shift+{option.key}" in text
    for key in ("P or F12", "R\t", "Space", "Esc", "drag / wheel"):
        assert key in text


def test_rendered_text_is_a_translucent_panel():
    image = render_text((("hello\tworld", (255, 255, 255)),))
    assert image.shape[2] == 4 and 0 < image[0, 0, 3] < 255
    assert image[..., :3].max() > 200  # the letters


def test_orbit_turns_perspective_cameras_and_zooms_orthographic_ones():
    camera = Camera(eye=(0, 0, 4), target=(0, 0, 0))
    turned = Orbit().dragged(157, 0).camera(camera)  # about 90 degrees of yaw
    assert abs(turned.eye[2]) < 0.1 and abs(abs(turned.eye[0]) - 4) < 0.1
    zoomed = Orbit().scrolled(1).camera(Camera(ortho=(-1, 1, -1, 1)))
    assert zoomed.ortho == tuple(0.9 * e for e in (-1, 1, -1, 1))
    assert Orbit().dragged(0, 10000).pitch <= 1.45


def test_hud_shows_the_techniques_notes():
    technique = get("blend-modes")
    state = technique.state({"mode": "ADD", "format": "INTENSITY"})
    lines = [row.text for row in hud_rows(technique, state, 1.0, "gpu", False, None)]
    assert "unit 0: C = Cp + Cs,  A = Ap + As" in lines


def test_help_shows_the_values_this_context_cannot_show():
    from app.core.features import Features

    lines = [row.line for row in help_rows(get("minification"),
                                           Features(max_anisotropy=4.0, query_lod=False))]
    assert ("\tunavailable here (the key stops short): 8, 16: this context filters at most 4x "
            "anisotropically", GREY) in lines
    assert not any("unavailable" in row.text for row in help_rows(get("minification"),
                                                                  Features()))


def direct_text(lines):
    """render_text as ImageDraw.text draws it, cell by cell with no memo: the reference."""
    from PIL import Image, ImageDraw

    from app.ui.hud import MARGIN, _font

    font = _font()
    measure = ImageDraw.Draw(Image.new("RGBA", (1, 1)))
    cells = [text.split("\t") for text, _ in lines]
    columns = max(len(row) for row in cells)
    widths = [max((measure.textlength(row[c], font=font) for row in cells
                   if len(row) > max(c, 1)), default=0) for c in range(columns)]
    line_height = round(font.size * 1.35)
    width = int(sum(widths) + 16 * (columns - 1) + 2 * MARGIN)
    width = max(width, int(max(measure.textlength(t, font=font) for t, _ in lines)) + 2 * MARGIN)
    image = Image.new("RGBA", (width, line_height * len(lines) + 2 * MARGIN), (12, 12, 16, 190))
    draw = ImageDraw.Draw(image)
    for index, (row, (_, colour)) in enumerate(zip(cells, lines, strict=True)):
        x, y = MARGIN, MARGIN + index * line_height
        for column, cell in enumerate(row):
            draw.text((x, y), cell, fill=colour, font=font)
            x += widths[column] + 16
    return np.asarray(image)


def test_the_huds_memoised_letters_paint_what_imagedraw_text_paints():
    technique = get("blend-modes")
    for frame_ms in (1.0, 16.7, 123.4):
        rows = hud_rows(technique, technique.state(), frame_ms, "llvmpipe (LLVM 15)", True,
                        Row("screenshot: shots/blend-modes-0001.png", kind=Kind.MESSAGE))
        lines = tuple(row.line for row in rows)
        assert np.array_equal(render_text(lines), direct_text(lines)), frame_ms
    odd = (("j\tgyp|Q\t", (255, 110, 110)), ("(overhang) f/j_", (150, 150, 150)))
    assert np.array_equal(render_text(odd), direct_text(odd))


def test_the_memo_follows_the_text_a_state_change_redraws_its_row():
    technique = get("minification")
    def picture(state):
        return render_text(tuple(r.line for r in hud_rows(technique, technique.state(state),
                                                          5.0, "gpu", False, None)))
    nearest, linear = picture({"filter": "NEAREST"}), picture({"filter": "LINEAR"})
    assert not np.array_equal(nearest, linear)
    assert np.array_equal(picture({"filter": "NEAREST"}), nearest)  # and back, as it was
    lines = tuple(r.line for r in hud_rows(technique, technique.state({"filter": "LINEAR"}),
                                           5.0, "gpu", False, None))
    assert np.array_equal(linear, direct_text(lines))
