"""The Dear ImGui layer: widgets drawn by moderngl over the picture, input shared with the
window's own callbacks, every GL object gone after release()."""

import glfw
import moderngl
import numpy as np
import pytest

imgui = pytest.importorskip("imgui_bundle").imgui

from app.ui.imgui_layer import ImguiLayer  # noqa: E402

SIZE = (200, 150)
PANEL = (20, 30, 110, 70)  # x, y (from the top), width, height
CLEAR = (0.2, 0.4, 0.6, 1.0)


class FakeGlfw:
    """The glfw module's constants, a window of SIZE, and callback setters that return the
    previous callback as glfw's do."""

    def __init__(self):
        self.callbacks = {}
        self.time = 0.0

    def __getattr__(self, name):
        if name.startswith("set_") and name.endswith("_callback"):  # e.g. set_key_callback
            return lambda window, callback: self._set(name[4:-9], callback)
        return getattr(glfw, name)

    def _set(self, kind, callback):
        previous, self.callbacks[kind] = self.callbacks.get(kind), callback
        return previous

    def get_key(self, window, key):  # no modifier key is held
        return glfw.RELEASE

    def get_window_size(self, window):
        return SIZE

    get_framebuffer_size = get_window_size

    def get_time(self):
        self.time += 1 / 60
        return self.time


@pytest.fixture
def target(gl):
    texture = gl.ctx.texture(SIZE, 4)
    fbo = gl.ctx.framebuffer(color_attachments=[texture])
    fbo.use()
    yield fbo
    fbo.release()
    texture.release()


def _panel(body=lambda: None):
    imgui.set_next_window_pos(imgui.ImVec2(*PANEL[:2]))
    imgui.set_next_window_size(imgui.ImVec2(*PANEL[2:]))
    imgui.begin("panel", flags=imgui.WindowFlags_.no_title_bar | imgui.WindowFlags_.no_move)
    result = body()
    imgui.end()
    return result


def _frame(layer, body=lambda: None):
    layer.new_frame()
    result = _panel(body)
    layer.render()
    return result


def test_a_panel_is_drawn_over_the_picture_and_nowhere_else(gl, target):
    layer = ImguiLayer(gl)
    try:
        for _ in range(2):  # the first frame creates the font atlas texture
            target.clear(*CLEAR)
            _frame(layer, lambda: imgui.text("texlab"))
        picture = np.frombuffer(target.read(components=4), np.uint8).reshape(SIZE[1], SIZE[0], 4)
    finally:
        layer.release()
    picture = picture[::-1]  # row 0 on top, as ImGui's coordinates
    background = np.round(np.array(CLEAR) * 255).astype(np.uint8)
    changed = np.any(picture != background, axis=2)
    x, y, w, h = PANEL
    inside = np.zeros_like(changed)
    inside[y:y + h, x:x + w] = True
    assert changed[inside].mean() > 0.9  # the panel's translucent background
    assert not changed[~inside].any()
    text = picture[y + 4:y + 24, x + 4:x + 60].astype(int).sum(axis=2)
    assert text.max() - text.min() > 300  # white glyphs on the dark panel


def test_release_deletes_every_gl_object_it_made(gl, target):
    layer = ImguiLayer(gl)
    _frame(layer, lambda: imgui.text("texlab"))
    names = {"glIsProgram": [layer.program.glo], "glIsBuffer": [layer.vbo.glo, layer.ibo.glo],
             "glIsVertexArray": [layer.vao.glo], "glIsTexture": sorted(layer.owned)}
    assert names["glIsTexture"], "the font atlas was not uploaded"
    for query, glos in names.items():
        assert all(getattr(gl.gl, query)(glo) for glo in glos), query
    layer.release()
    for query, glos in names.items():
        assert not any(getattr(gl.gl, query)(glo) for glo in glos), query


def test_an_image_of_ours_is_drawn_from_its_own_texture(gl, target):
    red = gl.ctx.texture((4, 4), 4, bytes([255, 0, 0, 255]) * 16)
    layer = ImguiLayer(gl)
    try:
        for _ in range(2):
            target.clear(*CLEAR)
            _frame(layer, lambda: imgui.image(layer.texture_ref(red), imgui.ImVec2(40, 30)))
        picture = np.frombuffer(target.read(components=4), np.uint8).reshape(SIZE[1], SIZE[0], 4)
    finally:
        layer.release()
    assert red.glo and gl.gl.glIsTexture(red.glo), "release() freed a texture it does not own"
    red.release()
    picture = picture[::-1]
    x, y = PANEL[0] + 12, PANEL[1] + 12
    assert (picture[y:y + 20, x:x + 25] == (255, 0, 0, 255)).all()


@pytest.fixture
def window_layer(gl, target):
    """A layer in front of a window whose own callbacks record what reaches them."""
    fake = FakeGlfw()
    seen = []
    for kind in ("key", "char", "mouse_button", "cursor_pos", "scroll"):
        fake.callbacks[kind] = lambda *args, kind=kind: seen.append((kind, args[1:]))
    fake.window_own = dict(fake.callbacks)
    layer = ImguiLayer(gl, fake, window="window")
    yield layer, fake, seen
    if layer.previous:
        layer.release()


def test_keys_reach_the_window_unless_a_text_field_is_being_edited(window_layer):
    layer, fake, seen = window_layer
    _frame(layer)
    layer.on_key("window", glfw.KEY_H, 0, glfw.PRESS, 0)
    assert seen == [("key", (glfw.KEY_H, 0, glfw.PRESS, 0))]
    text, focus = ["ab"], [True]

    def field():
        if focus[0]:  # focusing selects the whole text, as Tab into a field does
            imgui.set_keyboard_focus_here()
            focus[0] = False
        text[0] = imgui.input_text("name", text[0])[1]

    for _ in range(3):
        _frame(layer, field)
    assert layer.wants_keyboard
    seen.clear()
    for action in (glfw.PRESS, glfw.RELEASE):  # End: the cursor after the text
        layer.on_key("window", glfw.KEY_END, 0, action, 0)
        _frame(layer, field)
    layer.on_key("window", glfw.KEY_H, 0, glfw.PRESS, 0)
    layer.on_char("window", ord("h"))
    _frame(layer, field)
    assert seen == []
    assert text[0] == "abh"


def _slider_pressed(layer, value, x, y):
    """A panel body of one slider from 0 to 1 holding value[0], pressed at (x, y) (and that
    press taken by a frame)."""
    def slider():
        value[0] = imgui.slider_float("v", value[0], 0.0, 1.0)[1]

    _hover(layer, slider, x, y)
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    _frame(layer, slider)
    return slider


def _hover(layer, body, x, y):
    """The pointer at (x, y), over `body`'s widgets as of the frame before (ImGui finds
    hovering against the windows of the frame before)."""
    layer.on_cursor("window", x, y)
    for _ in range(2):
        _frame(layer, body)


def test_a_key_pressed_as_a_slider_is_let_go_reaches_the_window(window_layer):
    """On a slow driver (softpipe draws the studio at 5 to 10 frames a second) the release
    that ends a slider's drag and the key pressed just after it come in one poll, before
    ImGui has seen the release: the slider is still active then, and the key is the
    window's all the same (only a text field being typed into keeps the keys)."""
    layer, fake, seen = window_layer
    value = [0.5]
    x, y = PANEL[0] + 20, PANEL[1] + 12
    slider = _slider_pressed(layer, value, x, y)
    for _ in range(2):
        layer.on_cursor("window", x + 30, y)
        _frame(layer, slider)
    assert imgui.is_any_item_active()  # the slider is held
    seen.clear()
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    layer.on_key("window", glfw.KEY_P, 0, glfw.PRESS, 0)  # no frame between the two
    for _ in range(3):  # judged once ImGui has taken the release and the key
        _frame(layer, slider)
    assert ("key", (glfw.KEY_P, 0, glfw.PRESS, 0)) in seen
    assert value[0] > 0.5  # the drag did move the slider


def test_keys_typed_right_after_a_click_into_a_field_are_the_fields(window_layer):
    """The click that opens a text field and the first key typed into it in one poll: ImGui
    has not seen the click when the key comes, so the key waits for its verdict (here: the
    field's), instead of going on to the window (where '2' would switch the technique)."""
    layer, fake, seen = window_layer
    text = [""]

    def field():
        text[0] = imgui.input_text("name", text[0])[1]

    _hover(layer, field, PANEL[0] + 20, PANEL[1] + 12)
    seen.clear()
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    layer.on_key("window", glfw.KEY_2, 0, glfw.PRESS, 0)
    layer.on_char("window", ord("2"))
    layer.on_key("window", glfw.KEY_2, 0, glfw.RELEASE, 0)
    for _ in range(6):
        _frame(layer, field)
    assert [kind for kind, _ in seen if kind in ("key", "char")] == []
    assert text[0] == "2" and not layer.held
    layer.idle()  # nothing left to judge: nothing more reaches the window
    assert [kind for kind, _ in seen if kind in ("key", "char")] == []


def test_a_drag_ends_where_its_button_is_let_go_however_slow_the_frames(window_layer):
    """The drag's last move and its release in one poll (a slow frame): the slider still
    follows the move, in a frame of its own, before it is let go."""
    layer, fake, seen = window_layer
    value = [0.0]
    x, y = PANEL[0] + 12, PANEL[1] + 12
    slider = _slider_pressed(layer, value, x, y)
    pressed = value[0]
    layer.on_cursor("window", x + 50, y)
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    for _ in range(3):
        _frame(layer, slider)
    assert not imgui.is_any_item_active() and not layer.input_pending
    assert value[0] - pressed > 0.5, (pressed, value[0])


def test_a_click_on_a_panel_stays_in_imgui_but_its_release_reaches_the_window(window_layer):
    layer, fake, seen = window_layer
    clicked = []

    def button():
        clicked.append(imgui.button("go"))

    x, y = PANEL[0] + 20, PANEL[1] + 15
    layer.on_cursor("window", x, y)
    for _ in range(2):  # hovering is found against the windows of the frame before
        _frame(layer, button)
    assert layer.wants_mouse
    seen.clear()
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    _frame(layer, button)
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    _frame(layer, button)
    layer.on_scroll("window", 0.0, 1.0)
    assert any(clicked)
    assert seen == [("mouse_button", (glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0))]
    layer.on_cursor_enter("window", False)  # the pointer leaves the window over the panel
    for _ in range(2):
        _frame(layer, button)
    assert not layer.wants_mouse
    layer.on_cursor("window", x, y)
    # outside the panel the window gets everything: its drag starts and the wheel zooms
    layer.on_cursor("window", 190, 140)
    for _ in range(2):
        _frame(layer, button)
    assert not layer.wants_mouse
    seen.clear()
    layer.on_mouse_button("window", glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    layer.on_scroll("window", 0.0, 1.0)
    assert [kind for kind, _ in seen] == ["mouse_button", "scroll"]


def test_release_gives_the_window_its_own_callbacks_back(window_layer):
    layer, fake, seen = window_layer
    assert fake.callbacks["key"] == layer.on_key
    _frame(layer)
    layer.release()
    for kind, callback in fake.window_own.items():
        assert fake.callbacks[kind] is callback, kind


def test_blending_is_left_off_for_the_next_frame_of_the_scene(gl, target):
    layer = ImguiLayer(gl)
    try:
        _frame(layer, lambda: imgui.text("texlab"))
    finally:
        layer.release()
    assert gl.gl.get_integer(0x0BE2) == 0  # GL_BLEND
    assert gl.gl.get_integer(0x0C11) == 0  # GL_SCISSOR_TEST
    assert moderngl  # the context is still usable


def _picture(target):
    return np.frombuffer(target.read(components=4), np.uint8).reshape(SIZE[1], SIZE[0], 4)


def test_an_unchanged_frame_puts_the_widgets_drawn_last_over_the_new_picture(gl, target):
    """The panel's triangles are drawn once into a texture and put over every frame after
    it, until its draw data changes: the pixels are those of drawing them afresh (within the
    8-bit rounding of blending in two steps), over whatever the picture now is."""
    def body(text):
        return lambda: (imgui.text(text), imgui.button("a button"))

    cached, direct = ImguiLayer(gl), ImguiLayer(gl)
    direct.cache_widgets = False
    try:
        for layer in (cached, direct):
            for _ in range(2):  # the first frame creates the font atlas texture
                target.clear(*CLEAR)
                _frame(layer, body("texlab"))
        for clear, text in ((CLEAR, "texlab"), ((0.9, 0.1, 0.1, 1.0), "texlab"),
                            ((0.9, 0.1, 0.1, 1.0), "changed")):
            frames = cached.cached_frames
            target.clear(*clear)
            _frame(cached, body(text))
            assert cached.cached_frames == frames + (text == "texlab"), text
            from_cache = _picture(target).astype(int)
            target.clear(*clear)
            _frame(direct, body(text))
            afresh = _picture(target).astype(int)
            assert np.abs(from_cache - afresh).max() <= 2, text
            assert (from_cache != np.round(np.array(clear) * 255)).any(axis=2).sum() > 1000
        assert direct.cached_frames == 0
    finally:
        cached.release()
        direct.release()


def test_an_image_of_the_callers_is_drawn_afresh_every_frame(gl, target):
    """Its texels may change with no change to ImGui's draw data (the studio's previews)."""
    red = gl.ctx.texture((4, 4), 4, bytes([255, 0, 0, 255]) * 16)
    layer = ImguiLayer(gl)
    try:
        for colour in ((255, 0, 0, 255), (0, 255, 0, 255), (0, 255, 0, 255)):
            red.write(bytes(colour) * 16)
            target.clear(*CLEAR)
            _frame(layer, lambda: imgui.image(layer.texture_ref(red), imgui.ImVec2(40, 30)))
            x, y = PANEL[0] + 12, PANEL[1] + 12
            assert (_picture(target)[::-1][y:y + 20, x:x + 25] == colour).all()
        assert layer.cached_frames == 0
    finally:
        layer.release()
        red.release()
