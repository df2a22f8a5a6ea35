"""The real window: `texlab run` under Xvfb, driven by xdotool's key and mouse events.
Screenshots taken with the screenshot key must equal the headless render of the same state."""

import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from app.bench.window import xvfb
from app.split import labelled_halves
from app.techniques import TECHNIQUES, Inputs, get

from conftest import ROOT

SIZE = (320, 200)
pytestmark = pytest.mark.skipif(
    not (shutil.which("Xvfb") and shutil.which("xdotool")),
    reason="the real-window tests need Xvfb and xdotool (apt-get install xvfb xdotool)")


@pytest.fixture(scope="module")
def display():
    with xvfb("1280x1024x24") as server:
        if server is None:
            pytest.skip("Xvfb did not start")
        yield server


class Window:
    """A running `texlab run`: its stdout lines, its X window id, and xdotool."""

    def __init__(self, display, shots_dir, *args, env=None, command="run"):
        self.env = dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT), **(env or {}))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "app", command, "--size", f"{SIZE[0]}x{SIZE[1]}", "--paused",
             "--shots-dir", str(shots_dir), *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=self.env)
        self.lines = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        ready = self.expect("window ready")
        assert ready == f"window ready: {SIZE[0]}x{SIZE[1]}"
        self.id = self.xdotool("search", "--sync", "--name", "^texlab: ").split()[0]

    def _read(self):
        for line in self.process.stdout:
            self.lines.put(line.strip())

    def expect(self, prefix, timeout=20.0):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                if self.process.poll() is not None:
                    raise AssertionError(f"texlab exited: {self.process.stderr.read()}") from None
                continue
            if line.startswith(prefix):
                return line
        raise AssertionError(f"no line starting {prefix!r} within {timeout} s")

    def xdotool(self, *args):
        return subprocess.run(["xdotool", *args], env=self.env, check=True, text=True,
                              capture_output=True).stdout

    def key(self, *keys):
        self.xdotool("key", "--window", self.id, *keys)

    def screenshot(self):
        self.key("p")
        path = self.expect("screenshot: ").removeprefix("screenshot: ")
        return np.asarray(Image.open(path))

    def close(self):
        if self.process.poll() is None:
            self.process.kill()
            self.process.wait()


@pytest.fixture
def window(display, tmp_path):
    opened = Window(display, tmp_path / "shots")
    yield opened
    opened.close()


def headless(renderer, size=SIZE, technique="texture-mapping", **overrides):
    """The headless render of a state, as a screenshot stores it (opaque RGB)."""
    technique = get(technique)
    return renderer.render(technique.frame(technique.state(overrides), Inputs(size)),
                           size)[..., :3]


def test_keys_change_the_state_and_screenshots_equal_headless_renders(window, renderer):
    default = window.screenshot()
    assert np.array_equal(default, headless(renderer))

    window.key("w")
    mirrored = window.screenshot()
    assert np.array_equal(mirrored, headless(renderer, wrap="MIRRORED_REPEAT"))
    assert not np.array_equal(mirrored, default)

    window.key("shift+w")  # Shift steps backwards
    assert np.array_equal(window.screenshot(), default)

    window.key("shift+w")  # and wraps around to the last value
    assert np.array_equal(window.screenshot(), headless(renderer, wrap="CLAMP_TO_BORDER"))
    window.key("w")

    window.key("v", "s", "s")  # texture-space view; scale steps by half an octave: 2
    assert np.array_equal(window.screenshot(), headless(renderer, view="texture-space", scale=2))
    window.key("v", "shift+s", "shift+s")  # back to the scene, scale back to 1

    window.key("h", "1", "9")  # help overlay; technique 1 is this one; there is no 9th
    assert np.array_equal(window.screenshot(), default)  # the picture has no HUD in it


def test_reload_mouse_resize_and_escape(window, renderer):
    window.key("r")
    assert window.expect("shaders reloaded")

    before = window.screenshot()
    # A drag, one step per frame or so: the window must see the pointer arrive first.
    for step in (("mousemove", "--window", window.id, "100", "100"), ("mousedown", "1"),
                 ("mousemove", "--window", window.id, "180", "120"), ("mouseup", "1")):
        window.xdotool(*step)
        time.sleep(0.15)
    turned = window.screenshot()
    assert turned.shape == before.shape and not np.array_equal(turned, before)

    for width, height in ((1, 1), (640, 10), (2, 300), (400, 240)):
        window.xdotool("windowsize", window.id, str(width), str(height))
    window.xdotool("windowunmap", window.id)  # hidden, as when minimised
    time.sleep(0.3)
    window.xdotool("windowmap", window.id)
    # Xvfb has no window manager to give the window its keyboard focus back on restore.
    window.xdotool("windowfocus", window.id)
    time.sleep(0.5)
    resized = window.screenshot()
    assert resized.shape == (240, 400, 3)

    # The window closes on the key press; xdotool's key release may then find it gone.
    subprocess.run(["xdotool", "key", "--window", window.id, "Escape"], env=window.env,
                   capture_output=True)
    assert window.process.wait(timeout=10) == 0
    assert "Traceback" not in window.process.stderr.read()


def test_screenshots_never_overwrite(window):
    window.key("p")
    one = window.expect("screenshot: ")
    window.key("p")
    two = window.expect("screenshot: ")
    assert one != two and Path(one.split(": ")[1]).exists() and Path(two.split(": ")[1]).exists()


def test_a_broken_shader_on_reload_keeps_the_last_good_program(display, tmp_path, renderer):
    shaders = tmp_path / "shaders"
    shutil.copytree(ROOT / "shaders", shaders)
    opened = Window(display, tmp_path / "shots", env={"TEXLAB_SHADERS": str(shaders)})
    try:
        good = opened.screenshot()
        texenv = shaders / "include" / "texenv.glsl"
        broken = texenv.read_text().replace("float ap = previous.a;", "float ap = previous.a +;")
        assert broken != texenv.read_text()
        texenv.write_text(broken)
        opened.key("r")
        line = opened.expect("shader error")
        assert "shaders/include/texenv.glsl:" in line and "last good program kept" in line
        assert np.array_equal(opened.screenshot(), good)  # still drawing, with the old one
    finally:
        opened.close()


def test_the_wheel_zooms(window):
    before = window.screenshot()
    window.xdotool("mousemove", "--window", window.id, "160", "100")
    time.sleep(0.15)
    window.xdotool("click", "4")  # wheel up
    time.sleep(0.3)
    assert not np.array_equal(window.screenshot(), before)


def test_x11_is_a_headless_backend_too(display, tmp_path, renderer):
    out = tmp_path / "x11.png"
    result = subprocess.run([sys.executable, "-m", "app", "shot", "--technique",
                             "texture-mapping", "--size", f"{SIZE[0]}x{SIZE[1]}", "--backend",
                             "x11", "-o", str(out)], capture_output=True, text=True,
                            env=dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT)))
    assert result.returncode == 0, result.stderr
    assert np.array_equal(np.asarray(Image.open(out)), headless(renderer))


def _number(name):
    from app.techniques import TECHNIQUES

    return str([t.name for t in TECHNIQUES].index(name) + 1)


def test_number_keys_switch_technique_and_tab_splits_the_last_change(window, renderer):
    window.key(_number("magnification"))
    assert np.array_equal(window.screenshot(), headless(renderer, technique="magnification"))
    window.key("f", "Tab")  # filter NEAREST -> LINEAR, then the split: before | after
    technique = get("magnification")
    states = technique.state({"filter": "NEAREST"}), technique.state({"filter": "LINEAR"})
    halves = labelled_halves(technique, *states,
                             *(technique.frame(s, Inputs(SIZE)) for s in states), SIZE)
    assert np.array_equal(window.screenshot(), renderer.render_split(*halves, SIZE)[..., :3])
    window.key("Tab", _number("minification"))
    assert np.array_equal(window.screenshot(), headless(renderer, technique="minification"))
    # The texture view: two presses of V from colours, past the LOD heat map, or one where
    # the context lacks it (OpenGL 3.3: the window's keys step over unavailable values).
    presses = ("v", "v") if renderer.features.query_lod else ("v",)
    window.key(_number("mipmap-levels"), *presses)
    assert np.array_equal(window.screenshot(),
                          headless(renderer, technique="mipmap-levels", view="texture"))


def test_blend_modes_keys_change_the_texture_environment(window, renderer):
    window.key(_number("blend-modes"), "m")  # MODULATE -> DECAL
    assert np.array_equal(window.screenshot(),
                          headless(renderer, technique="blend-modes", mode="DECAL"))
    window.key("b")  # RGBA -> ALPHA: DECAL is undefined for it, drawn as stripes
    assert np.array_equal(window.screenshot(), headless(renderer, technique="blend-modes",
                                                        mode="DECAL", format="ALPHA"))


def test_bump_mapping_methods_and_views_in_the_window(window, renderer):
    """Every method through its key ("m"), then the views ("v"); the window's pictures are
    the headless ones (the animation is paused at time 0)."""
    window.key(_number("bump-mapping"))
    technique = get("bump-mapping")
    methods = technique.option("method").values
    start = methods.index(technique.option("method").default)
    for step in range(len(methods)):
        method = methods[(start + step) % len(methods)]
        assert np.array_equal(window.screenshot(), headless(renderer, technique="bump-mapping",
                                                            method=method)), method
        window.key("m")
    method = methods[start]
    for view in ("normals", "height", "frames"):
        window.key("v")
        assert np.array_equal(window.screenshot(), headless(
            renderer, technique="bump-mapping", method=method, view=view)), view


def test_seams_keys_switch_scenes_in_the_window(window, renderer):
    window.key(_number("seams"))
    assert np.array_equal(window.screenshot(), headless(renderer, technique="seams"))
    window.key("m", "o")  # crossfade, with the tile borders
    assert np.array_equal(window.screenshot(), headless(
        renderer, technique="seams", method="crossfade", overlay="on"))
    window.key("c", "g")  # the atlas cube, with gutters
    assert np.array_equal(window.screenshot(), headless(
        renderer, technique="seams", scene="cube", gutter="on"))
    window.key("c", "s")  # the sphere, its seam welded
    assert np.array_equal(window.screenshot(), headless(
        renderer, technique="seams", scene="sphere", seam="welded"))


def test_lightmap_modes_in_the_window(window, renderer):
    window.key(_number("lightmaps"))
    assert np.array_equal(window.screenshot(), headless(renderer, technique="lightmaps"))
    window.key("m", "f")  # the lightmap alone, its texels unfiltered
    assert np.array_equal(window.screenshot(), headless(
        renderer, technique="lightmaps", mode="lightmap", filter="NEAREST"))
    window.key("m", "m", "m")  # texture, overbright, dynamic
    assert np.array_equal(window.screenshot(), headless(renderer, technique="lightmaps",
                                                        mode="dynamic"))


def test_a_storm_of_random_keys_and_resizes_leaves_the_window_answering(display, tmp_path):
    """5,000 random key presses (options both ways, techniques, split, help, pause, a few
    reloads), in ten bursts that each end with the screenshot key, between resizes down to
    1 x 1 and 0 x 0 (X refuses a zero size; unmapping gives glfw its 0 x 0 framebuffer): no
    exception, every burst answered, and the window still itself at the end."""
    import random

    rng = random.Random(8)
    letters = [chr(c) for c in range(ord("a"), ord("z") + 1) if chr(c) not in "prh"]
    ordinary = letters + [f"shift+{k}" for k in letters] + list("12345678") + ["Tab", "space"]
    keys = [rng.choice(ordinary) for _ in range(4980)] + ["r"] * 4 + ["h"] * 6
    rng.shuffle(keys)
    opened = Window(display, tmp_path / "shots")
    try:
        for start in range(0, len(keys), 499):
            # A screenshot per burst: several in one frame make one picture, so only the
            # burst's last key asks for one, and its answer says the burst was handled.
            opened.xdotool("key", "--window", opened.id, "--delay", "0",
                           *keys[start:start + 499], "p")
            opened.expect("screenshot: ", timeout=60)
            for width, height in ((1, 1), (0, 0), (rng.randint(2, 900), rng.randint(2, 700))):
                subprocess.run(["xdotool", "windowsize", opened.id, str(width), str(height)],
                               env=opened.env, capture_output=True)  # 0 x 0: X says no
            opened.xdotool("windowunmap", opened.id)
            opened.xdotool("windowmap", "--sync", opened.id)
            opened.xdotool("windowfocus", "--sync", opened.id)  # no window manager gives it back
        opened.xdotool("windowsize", opened.id, "300", "180")
        time.sleep(0.5)
        last_digit = next(k for k in reversed(keys) if k.isdigit())
        title = TECHNIQUES[int(last_digit) - 1].title
        assert opened.xdotool("getwindowname", opened.id).strip() == f"texlab: {title}"
        assert opened.screenshot().shape == (180, 300, 3)
        assert opened.process.poll() is None
    finally:
        opened.close()
    assert "Traceback" not in opened.process.stderr.read()


SHOWN = """
import sys, glfw, numpy as np
from types import SimpleNamespace
from app.gpu.renderer import gl_rows
from app.techniques import get
from app.ui.window import App, _open
glfw.init()
size = (320, 200)
window = _open(glfw, size, "shown")
technique = get("minification")
args = SimpleNamespace(texture=None, shots_dir="shots", time=0.0, paused=True)
app = App(glfw, window, technique, technique.state(), args, None)
for shot in (False, True):  # a frame, and one that is saved
    if shot:
        app.session.press("p")
    app.save_screenshot = lambda image, size: None
    app.draw_scene(size)
    pixels = np.frombuffer(app.gl.ctx.screen.read(components=4), np.uint8)
    np.save(sys.argv[1] + f"-{int(shot)}.npy", gl_rows(pixels.reshape(size[1], size[0], 4)))
app.release()
glfw.terminate()
"""


def test_the_window_shows_the_headless_picture_with_or_without_a_screenshot(
        display, tmp_path, renderer):
    result = subprocess.run([sys.executable, "-c", SHOWN, str(tmp_path / "shown")],
                            capture_output=True, text=True, cwd=ROOT,
                            env=dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT)))
    assert result.returncode == 0, result.stderr
    expected = headless(renderer, technique="minification")
    for shot in (0, 1):
        shown = np.load(tmp_path / f"shown-{shot}.npy")[..., :3]
        assert np.array_equal(shown, expected), shot


FAST_COPY = """
import ctypes, json, sys, glfw
from types import SimpleNamespace
from app.techniques import get
from app.ui.window import App, _open
glfw.init()
window = _open(glfw, (320, 200), "fast copy")
technique = get("minification")
app = App(glfw, window, technique, technique.state(),
          SimpleNamespace(texture=None, shots_dir="shots", time=0.0, paused=True), None)
call = lambda name, *types: ctypes.CFUNCTYPE(None, *types)(glfw.get_proc_address(name))
attachment = call("glGetFramebufferAttachmentParameteriv", ctypes.c_uint, ctypes.c_uint,
                  ctypes.c_uint, ctypes.POINTER(ctypes.c_int))
level = call("glGetTexLevelParameteriv", ctypes.c_uint, ctypes.c_int, ctypes.c_uint,
             ctypes.POINTER(ctypes.c_int))
found = {}
app.gl.ctx.screen.use()
for name, code in (("depth", 0x1801), ("stencil", 0x1802)):  # GL_DEPTH, GL_STENCIL
    kind = ctypes.c_int(-1)  # GL_FRAMEBUFFER_ATTACHMENT_OBJECT_TYPE: GL_NONE where absent
    attachment(0x8D40, code, 0x8CD0, ctypes.byref(kind))
    found[name] = kind.value
for _ in range(3):  # the panel's widgets are cached once ImGui's textures are uploaded
    app.frame()
colour = app.presenter.framebuffer.color_attachments[0]
for name, texture in (("internal_format", colour), ("hud", app.hud.texture),
                      ("panel", app.layer.cache.color_attachments[0])):
    texture.use(location=0)
    internal = ctypes.c_int(-1)
    level(0x0DE1, 0, 0x1003, ctypes.byref(internal))  # GL_TEXTURE_INTERNAL_FORMAT
    found[name] = internal.value
glfw.set_window_size(window, 200, 120)  # a new size: the old target's texture is deleted
app.frame()
found["old_texture_alive"] = bool(app.gl.gl.glIsTexture(colour.glo))
found["size"] = list(app.presenter.framebuffer.size)
app.release()
glfw.terminate()
print(json.dumps(found))
"""


def test_the_copy_to_the_screen_meets_llvmpipes_fast_path(display):
    """What lets llvmpipe copy the picture to the window on its fast integer path (about 0.6
    ms at 1280 x 720 against 3.5: app/ui/present.py): a window with no depth or stencil
    buffer, and a target texture of the unsized GL_RGBA (BGRA storage, where moderngl's
    GL_RGBA8 is stored RGBA), as are the HUD's and the panel's cached widgets; a resize
    deletes the old texture. That the pictures stay the headless ones is the test above and
    the screenshot tests."""
    result = subprocess.run([sys.executable, "-c", FAST_COPY], capture_output=True, text=True,
                            cwd=ROOT, env=dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT)))
    assert result.returncode == 0, result.stderr
    found = json.loads(result.stdout.strip().splitlines()[-1])
    assert found == {"depth": 0, "stencil": 0, "internal_format": 0x1908, "hud": 0x1908,
                     "panel": 0x1908, "old_texture_alive": False, "size": [200, 120]}


def test_a_model_from_a_file_in_the_window(display, tmp_path, renderer):
    """`texlab run --mesh FILE`: the window draws the model as the headless render does, and
    keeps it across the techniques that take meshes (2: blend-modes, and back to 1)."""
    from app import meshfile

    crate = ROOT / "assets" / "models" / "crate.obj"
    opened = Window(display, tmp_path / "shots", "--technique", "texture-mapping", "--mesh",
                    str(crate))

    def expected(name):
        technique = get(name).with_model(meshfile.load(crate))
        return renderer.render(technique.frame(technique.state(), Inputs(SIZE)), SIZE)[..., :3]

    try:
        assert np.array_equal(opened.screenshot(), expected("texture-mapping"))
        opened.key("2")
        assert np.array_equal(opened.screenshot(), expected("blend-modes"))
        opened.key("1")
        assert np.array_equal(opened.screenshot(), expected("texture-mapping"))
    finally:
        opened.close()


def test_a_screenshot_carries_the_shot_command_that_draws_it_again(window, tmp_path):
    import shlex

    from app.cli import main

    window.key(_number("magnification"), "f", "Tab")  # a split, after a key
    for step in (("mousemove", "--window", window.id, "100", "100"), ("mousedown", "1"),
                 ("mousemove", "--window", window.id, "140", "110"), ("mouseup", "1")):
        window.xdotool(*step)
        time.sleep(0.15)
    window.key("p")
    path = window.expect("screenshot: ").removeprefix("screenshot: ")
    text = Image.open(path).text
    assert text["texlab:technique"] == "magnification"
    words = shlex.split(text["texlab:command"])
    assert words[:2] == ["texlab", "shot"] and "--split" in words
    assert any(word.startswith("--camera=") for word in words)
    out = tmp_path / "again.png"
    assert main(["shot", *words[2:-1], str(out)]) == 0
    assert np.array_equal(np.asarray(Image.open(out)), np.asarray(Image.open(path)))


@pytest.fixture(scope="module")
def large_model(tmp_path_factory):
    """A rippled sheet of 199,712 triangles (a GLB with UVs), past the CPU reference's
    100,000: big enough that Python per triangle would show, small enough to be quick."""
    from app.tools.models import wavy_sheet, write_glb

    return write_glb(tmp_path_factory.mktemp("large") / "sheet.glb", *wavy_sheet(200_000))


def test_a_large_model_in_the_window_draws_and_the_cpu_reference_says_its_limit(
        display, tmp_path, renderer, large_model):
    """`texlab run --mesh` with 199,712 triangles: the window draws it as `shot` does, an
    orbit drag answers, and F3 (reference view) and F2 (the probe) each say in one line
    that the CPU reference draws at most 100,000 triangles instead of running it."""
    from app import meshfile

    opened = Window(display, tmp_path / "shots", "--technique", "texture-mapping", "--mesh",
                    str(large_model))
    try:
        technique = get("texture-mapping").with_model(meshfile.load(large_model))
        expected = renderer.render(technique.frame(technique.state(), Inputs(SIZE)), SIZE)
        first = opened.screenshot()
        assert np.array_equal(first, expected[..., :3])
        limit = "has 199,712 triangles; the CPU reference draws at most 100,000"
        opened.key("F3")
        assert limit in opened.expect("reference view: ", timeout=60)
        opened.key("F2")
        assert limit in opened.expect("inspector: ", timeout=60)
        opened.key("F2", "F3")
        for step in (("mousemove", "--window", opened.id, "100", "100"), ("mousedown", "1"),
                     ("mousemove", "--window", opened.id, "160", "120"), ("mouseup", "1")):
            opened.xdotool(*step)
            time.sleep(0.15)
        assert not np.array_equal(opened.screenshot(), first)  # the orbit turned it
        assert opened.process.poll() is None
    finally:
        opened.close()
    assert "Traceback" not in opened.process.stderr.read()


def test_the_window_path_of_a_model_runs_no_python_per_triangle(display, tmp_path,
                                                                  large_model):
    """The window's path (tests/window_path.py: load, the first frames, an orbit, F2 and F3,
    the UV layout view) makes as many Python calls for 199,712 triangles as for 1,922, but
    for a few per chunk of 65,536 (app.core.meshmath): per-triangle Python would add 200,000.
    The big model is drawn only when its picture changes. The HUD names the model and its
    triangle count."""
    from app.tools.models import wavy_sheet, write_glb

    small = write_glb(tmp_path / "small.glb", *wavy_sheet(2_000))

    def path_of(model):
        done = subprocess.run([sys.executable, str(ROOT / "tests" / "window_path.py"),
                               str(model)], capture_output=True, text=True, cwd=ROOT,
                              env=dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT)))
        assert done.returncode == 0, done.stderr
        return json.loads(done.stdout.strip().splitlines()[-1])

    few, many = path_of(small), path_of(large_model)
    assert (few["triangles"], many["triangles"]) == (1_922, 199_712)
    for part, calls in many["calls"].items():
        assert calls - few["calls"][part] < 1_000, (part, few["calls"][part], calls)
    # a big model's unchanged picture is shown again, not drawn again: two frames, one draw
    assert (few["draws"]["first frames"], many["draws"]["first frames"]) == (2, 1)
    assert many["draws"]["orbit"] == 6  # five moves (a sample each) and the release
    model_row = next(row for row in many["hud"] if row.startswith("model sheet.glb"))
    assert "199,712 triangles" in model_row and "CPU reference: at most 100,000" in model_row


def test_an_orbit_drag_draws_a_sample_of_a_big_mesh(large_model):
    """While an orbit drag is under way a mesh of more than ORBIT_TRIANGLES draws an even
    sample of them (the model keeps up with the pointer); small meshes are as they were."""
    from app import meshfile
    from app.ui.window import ORBIT_TRIANGLES, while_orbiting

    technique = get("texture-mapping").with_model(meshfile.load(large_model))
    frame = technique.frame(technique.state(), Inputs(SIZE))
    orbiting = while_orbiting(frame)
    big = [d for d in frame.draws if len(d.mesh.indices) > ORBIT_TRIANGLES]
    assert len(big) == 1
    for draw, drawn in zip(frame.draws, orbiting.draws, strict=True):
        if draw in big:
            assert len(drawn.mesh.indices) <= ORBIT_TRIANGLES
            assert drawn.mesh.positions is draw.mesh.positions  # the same vertex arrays
            assert drawn.material == draw.material and drawn.model == draw.model
        else:
            assert drawn is draw
    small = get("texture-mapping")
    plain = small.frame(small.state(), Inputs(SIZE))
    assert while_orbiting(plain) is plain
