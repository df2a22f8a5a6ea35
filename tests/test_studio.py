"""`texlab studio`: the panel's command line is the command (its Save writes the same bytes as
the line it shows, run in a shell), the preview follows the maps, the turn and the light, and
the real window answers xdotool's slider and light drags."""

import os
import queue
import shlex
import shutil
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
from PIL import Image

from app.cli import build_parser, main
from app.cli.normalmap import normalmap_recipe
from app.cli.studio import save
from app.errors import UsageError
from app.gpu.renderer import read_rgba
from app.imaging.io import load_image
from app.studio.engine import MapMaker, preview_height
from app.studio.live import Live
from app.studio.preview import View, heights_at
from app.studio.settings import DEFAULT_IMAGE, Settings, outputs_for
from app.tools import normalmap

from conftest import ROOT
from test_window import Window, display  # noqa: F401  (the Xvfb fixture, by name)

BUSY = (Settings().with_value("invert", True).with_value("intensity", 3.45)
        .with_value("medium", 0.0).with_value("coarse", 0.7).with_value("very_coarse", 0.35)
        .with_value("denoise", 2).with_value("sharpen", 0.75).with_value("wrap", False)
        .with_value("convention", "directx").with_value("bits", 16))


@pytest.fixture(scope="module")
def crop(tmp_path_factory):
    """A 128 x 96 piece of the pebbles photo: small, and not square."""
    path = tmp_path_factory.mktemp("studio") / "pebbles.png"
    Image.fromarray(load_image(DEFAULT_IMAGE)[40:136, 100:228]).save(path)
    return path


def test_the_command_line_parses_back_to_the_panel_values(tmp_path):
    outputs = outputs_for(tmp_path / "my maps")
    for settings in (Settings(), BUSY):
        argv = shlex.split(settings.command(DEFAULT_IMAGE, outputs))
        assert argv[:2] == ["texlab", "normalmap"]
        args = build_parser().parse_args(argv[1:])
        assert normalmap_recipe(args) == settings.recipe
        assert args.invert == settings.invert
        assert (args.output, args.height, args.cavity) == tuple(outputs.values())
    assert Settings().options() == []  # the defaults are the command's own
    assert Settings().with_value("intensity", 2.3456).recipe.intensity == 2.35  # as shown


def test_save_writes_the_bytes_of_the_command_it_shows(crop, tmp_path):
    written = save(crop, BUSY, tmp_path / "studio")
    assert [path.name for path in written] == ["studio-normal.png", "studio-height.png",
                                               "studio-cavity.png"]
    shown = BUSY.command(crop, outputs_for(tmp_path / "shell"))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run([sys.executable, "-m", "app", *shlex.split(shown)[1:]],
                            capture_output=True, text=True, env=env)
    assert result.returncode == 0, result.stderr
    for ours, name in zip(written, ("normal", "height", "cavity"), strict=True):
        theirs = tmp_path / f"shell-{name}.png"
        assert ours.read_bytes() == theirs.read_bytes(), name
    # 16 bits, inverted, DirectX: not the defaults' bytes
    assert written[0].read_bytes() != save(crop, Settings(), tmp_path / "plain")[0].read_bytes()


def test_on_the_gpu_path_the_command_says_so_and_save_matches_it(gl, gl4, crop, tmp_path):
    written = save(crop, BUSY, tmp_path / "gpu", gpu=True)
    shown = BUSY.command(crop, outputs_for(tmp_path / "shell"), gpu=True)
    assert shown.endswith(" --gpu")
    assert main(shlex.split(shown)[1:]) == 0
    for ours, name in zip(written, ("normal", "height", "cavity"), strict=True):
        assert ours.read_bytes() == (tmp_path / f"shell-{name}.png").read_bytes(), name
    maker = MapMaker(normalmap.height_from_image(load_image(crop)), gl, path="GPU")
    assert maker.path == "GPU" and maker.status.startswith("maps at 128x96 on the GPU path")
    cpu = normalmap.make_maps(1.0 - maker.height, BUSY.recipe)
    ours = maker.maps(BUSY.recipe, invert=True)
    assert np.abs(ours.normal.astype(int) - cpu.normal).max() <= 1  # as `normalmap --gpu`
    maker.release()


def test_save_never_replaces_a_file_unless_asked(crop, tmp_path):
    taken = tmp_path / "mine-height.png"
    taken.write_bytes(b"my own work")
    with pytest.raises(UsageError, match="already exists"):
        save(crop, Settings(), tmp_path / "mine")
    assert taken.read_bytes() == b"my own work"
    assert not (tmp_path / "mine-normal.png").exists()  # refused before any work
    save(crop, Settings(), tmp_path / "mine", force=True)  # the window's "replace them"
    assert taken.read_bytes().startswith(b"\x89PNG")


def test_live_maps_are_the_commands_steps_at_preview_resolution():
    wide = np.random.default_rng(5).random((300, 1024)).astype(np.float32)
    maker = MapMaker(wide)
    assert maker.size == (512, 150) and maker.path == "numpy"
    # each preview texel the mean of the 2 x 2 it covers
    assert np.allclose(preview_height(wide)[7, 9], wide[14:16, 18:20].mean(), atol=1e-6)
    # one change after the other, as the sliders make them: what is kept between them
    # (prepared heights, band differences, grey maps) must never be stale
    settings = BUSY
    for name, value in (("intensity", 5.0), ("fine", 0.25), ("bits", 8), ("denoise", 0),
                        ("invert", False), ("wrap", True), ("very_coarse", 0.0)):
        settings = settings.with_value(name, value)
        height = 1.0 - maker.height if settings.invert else maker.height
        expected = normalmap.make_maps(height, settings.recipe)
        ours = maker.maps(settings.recipe, settings.invert)
        for kind in ("normal", "height", "cavity"):
            assert np.array_equal(getattr(ours, kind), getattr(expected, kind)), (name, kind)
    assert "numpy" in maker.status


def test_displacement_samples_heights_as_gl_repeat_does():
    grey = np.array([[0, 255], [255, 0]], np.uint8)  # row 0 is the top: v = 1
    uv = np.array([[0.25, 0.75], [0.75, 0.75], [0.5, 0.5], [0.0, 0.25]])
    assert np.allclose(heights_at(grey, uv), [0.0, 1.0, 0.5, 0.5])


def _lit_side(picture):
    """How much brighter the shape's right half is than its left half (negative: the left)."""
    luminance = picture[..., :3].astype(float).sum(axis=2)
    shape = _outline(picture)
    half = picture.shape[1] // 2
    right, left = shape.copy(), shape.copy()
    right[:, :half], left[:, half:] = False, False
    return luminance[right].mean() - luminance[left].mean()


def _outline(picture):
    """Pixels that are not the background."""
    return np.any(np.abs(picture[..., :3].astype(int) - picture[0, 0, :3]) > 2, axis=2)


def test_the_preview_follows_the_maps_the_turn_and_the_light(renderer):
    photo = normalmap.height_from_image(load_image(DEFAULT_IMAGE))[:128, :128]
    live = Live(renderer, photo, path="numpy")

    def picture():
        live.update_maps()
        target = live.draw_preview(96)
        return np.frombuffer(target.read(components=4), np.uint8).reshape(96, 96, 4)

    first = picture()
    live.settings = live.settings.with_value("intensity", 6.0)
    assert not np.array_equal(picture(), first)
    live.view = View().turned(40, 0)
    assert not np.array_equal(picture(), first)
    live.view = View().lit_from(-0.8, 0.0)
    assert _lit_side(picture()) < -50
    live.view = View().lit_from(0.8, 0.0)
    assert _lit_side(picture()) > 50  # the light, and its highlight, went right
    live.view = View(method="displacement")
    flat = _outline(picture())
    live.settings = live.settings.with_value("height_scale", 0.15)
    bumpy = _outline(picture())
    assert (flat != bumpy).sum() > 30  # the outline itself moved: real displacement
    for method in ("bump", "occlusion"):
        for shape in ("cube", "plane", "torus"):
            live.view = View(shape=shape, method=method)
            assert _outline(picture()).mean() > 0.1, (shape, method)
    live.release()


def test_without_a_display_it_says_so_and_makes_the_maps_headlessly(gl, crop, tmp_path,
                                                                   monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.chdir(tmp_path)
    assert main(["studio", str(crop)]) == 0
    first = capsys.readouterr().err.splitlines()[0]
    assert first.startswith("texlab: no display (DISPLAY and WAYLAND_DISPLAY are not set); "
                            "writing the studio's default maps and preview to studio/")
    assert sorted(p.name for p in (tmp_path / "studio").iterdir()) == [
        "pebbles-cavity.png", "pebbles-height.png", "pebbles-normal.png", "pebbles-preview.png"]
    assert main(["studio", str(crop)]) == 0  # never into the folder of the run before
    assert (tmp_path / "studio-0001" / "pebbles-normal.png").exists()


# -- the real window -----------------------------------------------------------------------

needs_xvfb = pytest.mark.skipif(
    not (shutil.which("Xvfb") and shutil.which("xdotool")),
    reason="the real-window tests need Xvfb and xdotool (apt-get install xvfb xdotool)")


class StudioWindow(Window):
    """A running `texlab studio`: what `texlab run`'s harness reads (stdout lines, xdotool),
    and the places of the controls the studio reports when it is ready."""

    def __init__(self, server, tmp_path):  # not super().__init__: that starts `texlab run`
        self.env = dict(os.environ, DISPLAY=server, PYTHONPATH=str(ROOT))
        self.process = subprocess.Popen(
            [sys.executable, "-m", "app", "studio", "--size", "900x620", "--shots-dir",
             str(tmp_path / "shots"), "-o", str(tmp_path / "saved")],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=self.env)
        self.lines = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        ready = self.expect("studio ready: ", timeout=60)
        self.places = {}
        for part in ready.split("; ")[1:]:  # "NAME at X,Y size WxH"
            name, _, rest = part.partition(" at ")
            corner, _, size = rest.partition(" size ")
            self.places[name] = (*map(float, corner.split(",")), *map(float, size.split("x")))
        self.id = self.xdotool("search", "--sync", "--name", "^texlab: studio").split()[0]

    def drag(self, button, start, end, steps=4):
        self.xdotool("mousemove", "--window", self.id, *map(str, map(round, start)))
        time.sleep(0.2)
        self.xdotool("mousedown", str(button))
        for k in range(1, steps + 1):
            time.sleep(0.15)
            x = start[0] + (end[0] - start[0]) * k / steps
            y = start[1] + (end[1] - start[1]) * k / steps
            self.xdotool("mousemove", "--window", self.id, str(round(x)), str(round(y)))
        time.sleep(0.2)
        self.xdotool("mouseup", str(button))

    def screenshot(self):
        time.sleep(0.3)  # the drag's last events drawn first
        return super().screenshot()

    def close(self):
        if self.process.poll() is None:
            self.xdotool("key", "--window", self.id, "Escape")
            try:
                self.process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def _headless_preview(renderer, side):
    """The studio's first preview, as the window's P key saves it (opaque RGB, row 0 on
    top): the same Live code on a headless context."""
    live = Live(renderer, normalmap.height_from_image(load_image(DEFAULT_IMAGE)), "numpy")
    live.update_maps()
    picture = read_rgba(live.draw_preview(side), (side, side))[..., :3]
    live.release()
    return picture


@needs_xvfb
def test_xdotool_drags_a_slider_and_the_light(display, tmp_path, renderer):  # noqa: F811
    studio = StudioWindow(display, tmp_path)
    try:
        before = studio.screenshot()
        side = int(studio.places["preview"][2])
        assert np.array_equal(before, _headless_preview(renderer, side))  # no panel in it
        x, y, width, height = studio.places["intensity"]
        knob = x + width * 2.0 / 10.0  # intensity 2 on a 0 to 10 slider
        studio.drag(1, (knob, y + height / 2), (x + width * 0.9, y + height / 2))
        steeper = studio.screenshot()
        assert steeper.shape == before.shape
        assert np.abs(steeper.astype(int) - before).mean() > 2  # the preview changed
        x, y, side, _ = studio.places["preview"]
        assert _lit_side(steeper) < -50  # the light starts at the upper left
        studio.drag(3, (x + side * 0.5, y + side * 0.5), (x + side * 0.95, y + side * 0.5))
        assert _lit_side(studio.screenshot()) > 50
        studio.xdotool("key", "--window", studio.id, "ctrl+s")
        saved = studio.expect("saved ")
        assert "saved-normal.png" in saved and (tmp_path / "saved-cavity.png").exists()
    finally:
        studio.close()
    assert studio.process.returncode == 0, studio.process.stderr.read()
