"""What the HUD and help overlay say, without a window."""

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
