"""The panel in the real window, under Xvfb, driven by xdotool's mouse and keys: a combo item
clicked, a slider dragged, a value typed change the state, the HUD and the picture as a key
would; a storm of mouse and key events leaves the window answering; hiding the panel
changes no screenshot."""

from __future__ import annotations

import ast
import random
import shutil
import struct
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from app.techniques import Inputs, get

from conftest import ROOT
from test_window import Window, display  # noqa: F401  (the Xvfb fixture)

pytest.importorskip("imgui_bundle", reason="the panel needs imgui-bundle")
PANEL_SIZE = (640, 400)


class PanelWindow(Window):
    """`texlab run` with the panel reporting its widgets and changes on stdout."""

    def __init__(self, display, shots_dir, technique, *args):  # noqa: F811
        import os
        import queue

        self.env = dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT),
                        TEXLAB_PANEL_REPORT="1")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "app", "run", "--size", "x".join(map(str, PANEL_SIZE)),
             "--paused", "--shots-dir", str(shots_dir), "--technique", technique, *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=self.env)
        self.lines = queue.Queue()
        self.widgets = {}
        threading.Thread(target=self._read, daemon=True).start()
        self.expect("window ready")
        self.id = self.xdotool("search", "--sync", "--name", "^texlab: ").split()[0]
        self.xdotool("windowmove", "--sync", self.id, "0", "0")  # window pixels = screen pixels

    def expect(self, prefix, timeout=20.0):
        while True:  # widget reports may come between the lines a test waits for
            line = super().expect(("panel widget: ", prefix), timeout)
            if line.startswith("panel widget: "):
                name, *rect = line.removeprefix("panel widget: ").rsplit(" ", 4)
                self.widgets[name] = tuple(int(n) for n in rect)
            if line.startswith(prefix):
                return line

    def widget(self, name, timeout=10.0):
        """The widget's rectangle (x, y, w, h) as the panel last reported it, once its
        layout has settled (a popup finds its place in its second frame)."""
        deadline = time.monotonic() + timeout
        settled = time.monotonic() + 0.4
        while name not in self.widgets or time.monotonic() < settled:
            try:
                self.expect("panel widget: ", 0.2)
            except AssertionError:
                if time.monotonic() > deadline:
                    raise AssertionError(f"the panel never showed {name!r}") from None
        return self.widgets[name]

    def click(self, x, y):
        self.press(x, y)
        self.xdotool("mouseup", "1")

    def press(self, x, y):
        """The button down at (x, y), a frame after the pointer arrived: ImGui decides
        whether the pointer is over the panel from the frame before, as for a user."""
        self.xdotool("mousemove", "--sync", str(x), str(y))
        time.sleep(0.15)
        self.xdotool("mousedown", "1")

    def screenshot(self):
        # In the frame of a click ImGui holds the clicked widget active and takes the keys
        # (a user's next key comes later): let that frame pass.
        time.sleep(0.15)
        return super().screenshot()

    def change(self, name):
        """The value the panel set `name` to."""
        return ast.literal_eval(self.expect(f"panel: {name}=").split("=", 1)[1])

    def changes(self, name) -> list:
        """Every value the panel set `name` to, up to a quiet half second (a drag or typing
        changes it at each frame)."""
        values = [self.change(name)]
        while True:
            try:
                values.append(ast.literal_eval(self.expect(f"panel: {name}=", 0.5)
                                               .split("=", 1)[1]))
            except AssertionError:
                return values


@pytest.fixture
def panel_window(request, display, tmp_path):  # noqa: F811
    opened = PanelWindow(display, tmp_path / "shots", request.param)
    yield opened
    opened.close()


def headless(renderer, technique, state):
    chosen = get(technique)
    return renderer.render(chosen.frame(chosen.state(state), Inputs(PANEL_SIZE)),
                           PANEL_SIZE)[..., :3]


def on_screen(window) -> np.ndarray:
    """What the window shows, HUD and panel included: xwd's dump of it (32-bit TrueColor,
    as Xvfb's 24-bit screen gives), as RGB."""
    dump = subprocess.run(["xwd", "-silent", "-id", window.id], capture_output=True,
                          env=window.env, check=True).stdout
    header = struct.unpack(">25I", dump[:100])
    size, width, height = header[0], header[4], header[5]
    lsb_first, bits, stride, colours = header[7] == 0, header[11], header[12], header[19]
    assert bits == 32, f"xwd gave {bits} bits per pixel"
    start = size + 12 * colours
    pixels = np.frombuffer(dump[start:start + stride * height], np.uint8)
    pixels = pixels.reshape(height, stride)[:, :width * 4].reshape(height, width, 4)
    return pixels[..., 2::-1] if lsb_first else pixels[..., 1:]


def centre(rect):
    x, y, w, h = rect
    return x + w // 2, y + h // 2


@pytest.mark.parametrize("panel_window", ["minification"], indirect=True)
def test_a_combo_item_clicked_changes_state_hud_and_picture(panel_window, renderer):
    before = panel_window.screenshot()
    hud_before = on_screen(panel_window) if shutil.which("xwd") else None
    panel_window.click(*centre(panel_window.widget("filter")))
    item = panel_window.widget("filter=LINEAR_MIPMAP_LINEAR")
    panel_window.click(*centre(item))
    assert panel_window.change("filter") == "LINEAR_MIPMAP_LINEAR"
    after = panel_window.screenshot()
    assert not np.array_equal(after, before)
    assert np.array_equal(after, headless(renderer, "minification",
                                          {"filter": "LINEAR_MIPMAP_LINEAR"}))
    if hud_before is not None:  # the HUD (top left, clear of the panel) shows it too
        hud_after = on_screen(panel_window)
        region = (slice(0, PANEL_SIZE[1] // 2), slice(0, PANEL_SIZE[0] // 3))
        hud_changed = hud_before[region] != hud_after[region]
        scene_changed = before[region] != after[region]
        assert (hud_changed.any(axis=2) & ~scene_changed.any(axis=2)).any()
    # The bias slider, unused under NEAREST, now works.
    x, y, w, h = panel_window.widget("lod_bias")
    panel_window.press(x + 4, y + h // 2)
    panel_window.xdotool("mousemove", "--sync", str(x + w - 4), str(y + h // 2))
    time.sleep(0.2)
    panel_window.xdotool("mouseup", "1")
    bias = panel_window.change("lod_bias")
    assert -4.0 <= bias <= 4.0


@pytest.mark.parametrize("panel_window", ["texture-mapping"], indirect=True)
def test_a_slider_drag_and_a_typed_value_change_the_picture(panel_window, renderer):
    x, y, w, h = panel_window.widget("rotate")
    panel_window.press(x + w // 2, y + h // 2)
    for step in range(1, 6):
        panel_window.xdotool("mousemove", "--sync", str(x + w // 2 + step * w // 12),
                             str(y + h // 2))
        time.sleep(0.05)
    panel_window.xdotool("mouseup", "1")
    values = panel_window.changes("rotate")
    assert values[-1] > 0
    shot = panel_window.screenshot()
    assert np.array_equal(shot, headless(renderer, "texture-mapping", {"rotate": values[-1]}))

    # Ctrl+click makes a slider a text field: type the value.
    x, y, w, h = panel_window.widget("scale")
    panel_window.xdotool("mousemove", "--sync", str(x + w // 2), str(y + h // 2))
    time.sleep(0.15)
    panel_window.xdotool("keydown", "ctrl", "click", "1", "keyup", "ctrl")
    time.sleep(0.2)
    panel_window.xdotool("key", "ctrl+a", "BackSpace")
    panel_window.xdotool("type", "--delay", "30", "2.5")
    panel_window.xdotool("key", "Return")
    assert panel_window.changes("scale")[-1] == pytest.approx(2.5)
    typed = panel_window.screenshot()
    assert np.array_equal(typed, headless(renderer, "texture-mapping",
                                          {"rotate": values[-1], "scale": 2.5}))


@pytest.mark.parametrize("panel_window", ["texture-mapping"], indirect=True)
def test_the_code_pane_copies_the_code_of_the_picture(panel_window):
    from app.codegen.command import code_for

    panel_window.click(*centre(panel_window.widget("code")))
    x, y, w, h = panel_window.widget("@panel")
    panel_window.xdotool("mousemove", "--sync", str(x + w // 2), str(y + h // 2))
    panel_window.xdotool("click", "--repeat", "12", "--delay", "40", "5")  # scroll down to it
    button = panel_window.widget("code:copy")
    assert y <= button[1] and button[1] + button[3] <= y + h  # in view
    panel_window.click(*centre(button))
    copied = int(panel_window.expect("panel: copied ").split()[2])
    technique = get("texture-mapping")
    assert copied == len(code_for(technique, technique.state(), PANEL_SIZE, "c")[0])


@pytest.mark.parametrize("panel_window", ["texture-mapping"], indirect=True)
def test_hiding_the_panel_changes_no_screenshot(panel_window, renderer):
    shown = panel_window.screenshot()
    panel_window.key("F1")
    hidden = panel_window.screenshot()
    panel_window.key("F1")
    again = panel_window.screenshot()
    assert shown.tobytes() == hidden.tobytes() == again.tobytes()
    assert np.array_equal(shown, headless(renderer, "texture-mapping", {}))


@pytest.mark.parametrize("panel_window", ["texture-mapping"], indirect=True)
def test_a_uv_handle_dragged_in_the_texture_space_view_moves_the_corner(panel_window,
                                                                       renderer):
    from app.techniques import texture_mapping

    panel_window.key("v")
    panel_window.screenshot()  # answered: the view is the texture-space one now
    state = get("texture-mapping").state({"view": "texture-space"})
    view = texture_mapping.uv_canvas(state, PANEL_SIZE)
    px, py = view.to_pixel(0.0, 0.0)  # corner 0's handle, left of the panel
    x, y = round(px), round(PANEL_SIZE[1] - py)
    panel_window.press(x, y)
    panel_window.xdotool("mousemove", "--sync", str(x + 30), str(y - 20))
    time.sleep(0.2)
    panel_window.xdotool("mouseup", "1")
    moved = panel_window.changes("uv")[-1]
    expected = texture_mapping.with_corner_at(state, PANEL_SIZE, 0, x + 30, y - 20, view)
    assert moved == pytest.approx(expected, abs=0.02) and moved[0] > 0.0 and moved[1] > 0.0
    shot = panel_window.screenshot()
    assert np.array_equal(shot, headless(renderer, "texture-mapping",
                                         {"view": "texture-space", "uv": moved}))


def _screenshot_answered(panel_window):
    """The screenshot key, answered. ImGui keeps the keyboard for a widget the burst's last
    click focused (it wants the keys while a widget is active), and then takes that first P
    as its own, as it should: a second P, after the panel has let go, must be answered."""
    panel_window.key("p")
    try:
        panel_window.expect("screenshot: ", timeout=20)
    except AssertionError:
        assert panel_window.process.poll() is None, "the window died in the burst"
        panel_window.key("p")
        panel_window.expect("screenshot: ", timeout=60)


@pytest.mark.parametrize("panel_window", ["blend-modes"], indirect=True)
def test_a_storm_of_mouse_and_keys_over_the_panel_leaves_the_window_answering(panel_window):
    """2,000 mouse and key events in bursts: drags across the panel and off the window,
    clicks, the wheel, option keys, F1, the panel folded by its title bar, resizes; each
    burst ends with the screenshot key, whose answer says the burst was handled."""
    rng = random.Random(14)
    px, py, pw, ph = panel_window.widget("@panel")
    events = 0
    for _ in range(8):
        commands = []
        for _ in range(250):
            kind = rng.random()
            x, y = rng.randint(-50, PANEL_SIZE[0] + 80), rng.randint(-50, PANEL_SIZE[1] + 80)
            if kind < 0.35:
                commands += ["mousemove", str(max(0, x)), str(max(0, y))]
            elif kind < 0.5:
                commands += ["mousemove", str(rng.randint(px, px + pw)),
                             str(rng.randint(py, py + ph)), "mousedown", "1",
                             "mousemove", str(max(0, x)), str(max(0, y)), "mouseup", "1"]
            elif kind < 0.6:
                commands += ["click", "--delay", "0", str(rng.choice((1, 4, 5)))]
            elif kind < 0.9:
                commands += ["key", "--delay", "0", "--window", panel_window.id,
                             rng.choice(list("mbcgaonks") + ["shift+m", "F1", "Tab"])]
            else:  # fold or unfold the panel: a double click on its title bar
                commands += ["mousemove", str(px + pw // 2), str(py + 8), "click",
                             "--repeat", "2", "--delay", "30", "1"]
            events += 1
        panel_window.xdotool(*commands)
        # A double click on a drag field makes it a text field, which takes every key, as it
        # should; Return (which the window does not use) ends the edit before the burst's
        # screenshot key.
        panel_window.xdotool("mouseup", "1")
        time.sleep(0.2)
        panel_window.key("Return")
        time.sleep(0.2)
        _screenshot_answered(panel_window)
        width, height = rng.randint(120, 700), rng.randint(100, 450)
        panel_window.xdotool("windowsize", panel_window.id, str(width), str(height))
        time.sleep(0.1)
    assert events >= 2000
    _screenshot_answered(panel_window)
    assert panel_window.process.poll() is None
