"""The window's inspector under Xvfb: a click on a pixel shows the trace `texlab probe` gives
for it in an ImGui panel whose steps fold open by a click, the arrow keys move the crosshair
one pixel, F3 shows the reference view; and the pieces it draws (the text panel's lines, the
footprint inset, the reference view's size)."""

import json
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from test_probe import texlab

from app.cpu import renderer as cpu
from app.cpu.sampling import image_levels
from app.probe import probe_frame
from app.techniques import Inputs, get
from app.ui.inspector import INSET, footprint_picture, panel_lines
from app.ui.reference_view import reduced_size

import test_window

SIZE, Window = test_window.SIZE, test_window.Window
display = test_window.display  # the Xvfb server fixture

needs_x = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
                             reason="the real-window tests need Xvfb and xdotool "
                                    "(apt-get install xvfb xdotool)")


def probe_json(*args, size=SIZE):
    """`texlab probe --json` for a pixel of a window of `size`."""
    result = texlab("probe", "--size", f"{size[0]}x{size[1]}", "--json", *args)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def probe_steps(*args):
    """`texlab probe`'s steps for a pixel of the window's size: [title, *lines] each."""
    return [[step["title"], *step["lines"]] for step in probe_json(*args)["steps"]]


def inspected(window, pixel):
    """The steps the window's panel shows (it prints them as it shows them)."""
    line = window.expect("inspector: ").removeprefix("inspector: ")
    shown = json.loads(line)
    assert shown["pixel"] == list(pixel)
    return shown["steps"]


@needs_x
def test_a_click_shows_the_probe_s_trace_and_arrows_move_one_pixel(display, tmp_path):
    window = Window(display, tmp_path / "shots", "--technique", "minification", "--set",
                    "filter=LINEAR_MIPMAP_LINEAR")
    try:
        window.xdotool("mousemove", "--window", window.id, "100", "150")
        window.xdotool("click", "--window", window.id, "1")
        steps = inspected(window, (100, 150))
        assert steps == probe_steps("--technique", "minification", "--set",
                                    "filter=LINEAR_MIPMAP_LINEAR", "--pixel", "100,150")
        assert any(step[0].startswith("unit 0: lambda = ") for step in steps)
        window.key("Right")
        assert inspected(window, (101, 150))
        window.key("Down")
        assert inspected(window, (101, 151)) == probe_steps(
            "--technique", "minification", "--set", "filter=LINEAR_MIPMAP_LINEAR", "--pixel",
            "101,151")
        window.key("F3")
        line = window.expect("reference view: ")
        # minification's trilinear ground has an interval model: the window judges as
        # texlab compare's default does
        assert "GPU | interval middle | verdict at" in line and "PASS" in line
        helpers = _helpers(window.process.pid)  # the reference's right half, from now on
        assert len(helpers) == 1
        window.key("f")  # another filter: an update drawn by both processes
        assert "PASS" in window.expect("reference view: ")
        window.key("Escape")
        assert window.process.wait(timeout=20) == 0
        assert "Traceback" not in window.process.stderr.read()
        assert not Path(f"/proc/{helpers[0]}").exists() or _zombie(helpers[0])
    finally:
        window.close()


def _helpers(pid: int) -> list[int]:
    """The window's child processes that run a multiprocessing spawn (the reference view's
    helper, app.ui.reference_helper)."""
    children = Path(f"/proc/{pid}/task/{pid}/children").read_text().split()
    return [int(child) for child in children
            if b"multiprocessing.spawn" in Path(f"/proc/{child}/cmdline").read_bytes()]


def _zombie(pid: int) -> bool:
    return Path(f"/proc/{pid}/stat").read_text().split(") ")[1].startswith("Z")


def test_the_text_panel_folds_steps_open():
    """Without ImGui (and in `texlab probe --picture`) the trace is drawn as text."""
    technique = get("texture-mapping")
    state = technique.state({"filter": "LINEAR"})
    frame = technique.frame(state, Inputs((160, 100), 0.0, None))
    trace = probe_frame(frame, (160, 100), (40, 72), cpu.Device(), technique.name, state,
                        "spec")
    folded = panel_lines(trace, set())
    assert len(folded) == len(trace.steps) + 2
    opened = panel_lines(trace, {3})
    step = trace.steps[3]
    texts = [text for text, _ in opened]
    assert f" [-] 4. {step.title}" in texts
    assert all(f"      {line}" in texts for line in step.lines)


class TracePanelWindow:
    """`texlab run` with the panels reporting (test_panel.PanelWindow) and the trace panel's
    dumps read back: `shown(test)` waits for the first that passes `test`."""

    def __init__(self, display, shots_dir, technique, *args):
        pytest.importorskip("imgui_bundle", reason="the trace panel needs imgui-bundle")
        from test_panel import PanelWindow

        self.window = PanelWindow(display, shots_dir, technique, *args)

    def shown(self, test, timeout=20.0):
        import time

        deadline = time.monotonic() + timeout
        while True:
            left = deadline - time.monotonic()
            assert left > 0, "the trace panel never showed what was expected"
            dump = json.loads(self.window.expect("trace panel: ", left)
                              .removeprefix("trace panel: "))
            if test(dump):
                return dump


def _expected(probe, pixel):
    """What the trace panel shows for `texlab probe --json`'s answer: the first line and
    per step its header, then open its section and lines."""
    verdict = f", GPU {tuple(probe['gpu'])} {probe['verdict'].upper()}"
    return (f"pixel ({pixel[0]}, {pixel[1]}): reference {tuple(probe['reference'])}{verdict}",
            [{"header": f"{n}. {step['title']}", "spec": f"[{step['spec']}]",
              "lines": step["lines"]} for n, step in enumerate(probe["steps"], start=1)])


def _as_shown(expected, open_steps):
    return [{**step, "open": True} if n in open_steps else
            {"header": step["header"], "open": False} for n, step in enumerate(expected)]


def _shown(dump):
    return [{k: step[k] for k in ("header", "spec", "lines", "open") if k in step}
            for step in dump["steps"]]


@needs_x
def test_the_trace_panel_shows_the_probe_s_numbers_and_its_steps_fold_by_a_click(
        display, tmp_path):
    """A click at a pixel opens the ImGui trace panel with `texlab probe`'s numbers for it;
    a click on a step's header folds it open and shut without inspecting the pixel under the
    panel; Enter opens every step; the arrow keys move the crosshair one pixel and the open
    step follows it."""
    from test_panel import PANEL_SIZE, centre

    args = ("--set", "filter=LINEAR_MIPMAP_LINEAR")
    traced = TracePanelWindow(display, tmp_path / "shots", "minification", *args)
    window = traced.window
    try:
        pixel = (120, 250)
        window.click(*pixel)
        summary, expected = _expected(probe_json("--technique", "minification", *args,
                                                 "--pixel", "120,250", size=PANEL_SIZE),
                                      pixel)
        dump = traced.shown(lambda d: d["pixel"] == list(pixel))
        assert dump["summary"] == summary and _shown(dump) == _as_shown(expected, set())

        window.key("Return")  # every step open: all the probe's numbers, in the panel
        dump = traced.shown(lambda d: all(step["open"] for step in d["steps"]))
        assert dump["pixel"] == list(pixel) and _shown(dump) == _as_shown(expected,
                                                                         range(len(expected)))
        window.key("Return")
        traced.shown(lambda d: not any(step["open"] for step in d["steps"]))

        assert dump["footprint"] is True
        window.click(*centre(window.widget("trace:footprint")))  # folded: room for the steps
        traced.shown(lambda d: d["footprint"] is False)

        lod = next(n for n, step in enumerate(expected) if ": lambda = " in step["header"])
        header = window.widget(f"trace:{lod}")
        window.click(*centre(header))  # on the panel: folds the step open, inspects nothing
        dump = traced.shown(lambda d: d["steps"][lod]["open"])
        assert dump["pixel"] == list(pixel)
        assert _shown(dump) == _as_shown(expected, {lod})

        window.key("Right")
        dump = traced.shown(lambda d: d["pixel"] == [pixel[0] + 1, pixel[1]])
        window.key("Down")
        dump = traced.shown(lambda d: d["pixel"] == [pixel[0] + 1, pixel[1] + 1])
        _, moved = _expected(probe_json("--technique", "minification", *args, "--pixel",
                                        f"{pixel[0] + 1},{pixel[1] + 1}", size=PANEL_SIZE),
                             (pixel[0] + 1, pixel[1] + 1))
        assert dump["steps"][lod]["open"] and _shown(dump)[lod] == {**moved[lod], "open": True}

        window.click(*centre(window.widget(f"trace:{lod}")))  # and shut again
        dump = traced.shown(lambda d: not d["steps"][lod]["open"])
        assert dump["pixel"] == [pixel[0] + 1, pixel[1] + 1]
    finally:
        window.close()


def test_the_trace_panel_shows_the_trace_s_own_strings_and_the_inset(gl):
    """Headless, the ImGui panel of a trace: folded, a header per step; Enter's request opens
    every step to its section and lines, `texlab probe`'s own strings; the inset is an image
    on it, its texture freed with the panel; it opens clear of the crosshair."""
    pytest.importorskip("imgui_bundle", reason="the trace panel needs imgui-bundle")
    from app.ui.imgui_layer import ImguiLayer
    from app.ui.inspector import Inspector
    from app.ui.trace_panel import TracePanel, _place

    technique, size = get("magnification"), (480, 480)
    state = technique.state({"filter": "LINEAR", "zoom": 16})
    frame = technique.frame(state, Inputs(size, 0.0, None))
    inspector = Inspector()
    inspector.on, inspector.pixel, inspector.frame, inspector.traced = True, (240, 160), frame, 1
    inspector.trace = trace = probe_frame(frame, size, (240, 160), cpu.Device(), technique.name,
                                          state, "spec")
    texture = gl.ctx.texture(size, 4)
    target = gl.ctx.framebuffer(color_attachments=[texture])
    target.use()
    layer = ImguiLayer(gl)
    panel = TracePanel(layer, report=False)
    try:
        layer.new_frame()
        panel.draw(inspector, size)
        layer.render(target)
        assert [step["open"] for step in panel.shown["steps"]] == [False] * len(trace.steps)
        picture = np.frombuffer(target.read(components=4), np.uint8).reshape(size[1], size[0],
                                                                             4)
        assert np.all(picture[..., :3] == (255, 215, 90), axis=-1).sum() > 20  # texel dots
        assert panel.inset is not None and panel.inset.glo in layer.textures
        left, top, width, height = panel.widgets["@trace"]
        assert not left - 16 <= 240 < left + width + 16  # the crosshair is not under it
        inspector.open_request = True  # Enter
        layer.new_frame()
        panel.draw(inspector, size)
        layer.render(target)
        shown = panel.shown
        assert shown["pixel"] == [240, 160] and shown["summary"].startswith(
            f"pixel (240, 160): reference {trace.reference}")
        assert shown["steps"] == [{"header": f"{n}. {step.title}", "open": True,
                                   "spec": f"[{step.spec}]", "lines": step.lines}
                                  for n, step in enumerate(trace.steps, start=1)]
        assert inspector.open_steps == set(range(len(trace.steps)))
        assert inspector.open_request is None
        glo = panel.inset.glo
        panel.release()
        assert glo not in layer.textures
    finally:
        panel.release()
        layer.release()
        target.release()
        texture.release()
    f1 = (346, 8, 288, 384)  # the F1 panel of a 640 x 400 window
    assert _place(500, 288, 640, f1) == 8  # the side away from the crosshair
    assert _place(100, 200, 640, f1) == 138  # the right side, left of the F1 panel
    assert _place(100, 288, 640, f1) == 124  # no room there: over it, clear of the crosshair


def test_the_inset_draws_the_texels_read():
    technique = get("magnification")
    state = technique.state({"filter": "LINEAR", "zoom": 16})
    size = (128, 128)
    frame = technique.frame(state, Inputs(size, 0.0, None))
    trace = probe_frame(frame, size, (64, 64), cpu.Device(), technique.name, state, "spec")
    footprint = trace.footprints[0]
    assert len(footprint["texels"]) == 4
    texture = frame.draws[0].material.units[0].texture
    picture = np.asarray(footprint_picture(footprint, image_levels(texture)))
    assert picture.shape == (INSET, INSET, 4)
    dots = np.all(picture[..., :3] == (255, 215, 90), axis=-1)  # the texel dots
    assert dots.sum() > 20


@pytest.mark.parametrize("window, expected", [((1024, 640), (320, 200)),
                                              ((320, 200), (106, 66))])
def test_the_reference_view_is_reduced_to_fit(window, expected):
    assert reduced_size(window) == expected


def test_the_scene_footprint_is_drawn_on_the_texture_space_plane_where_its_st_is():
    """In texture-space view the footprint of a scene pixel lands where that view shows the
    same (s, t): probing the plane there gives back the scene pixel's coordinates."""
    from app.ui.inspector import TEXEL_DOT, Inspector

    technique, size = get("texture-mapping"), (160, 100)
    scene = technique.state({"filter": "LINEAR"})
    frame = technique.frame(scene, Inputs(size, 0.0, None))
    footprint = probe_frame(frame, size, (40, 72), cpu.Device(), technique.name, scene,
                            "spec").footprints[0]
    plane_state = {**scene, "view": "texture-space"}
    plane = technique.frame(plane_state, Inputs(size, 0.0, None))
    inspector = Inspector()
    inspector.on, inspector.pixel, inspector.frame = True, (5, 5), plane
    inspector.scene_footprint, inspector.texture_space = footprint, True
    picture = inspector.picture(size)
    outline = np.argwhere(np.all(picture == TEXEL_DOT, axis=-1))
    assert len(outline)
    y, x = np.round(outline.mean(axis=0)).astype(int)
    plane_alone = replace(plane, draws=plane.draws[:1])  # not the lines drawn over it
    there = probe_frame(plane_alone, size, (int(x), int(y)), cpu.Device(), technique.name,
                        plane_state, "spec")
    st = next(s.data["values"]["coord0"] for s in there.steps if "values" in s.data)
    pixel_in_st = 2 * 0.85 * float(plane_state["scale"]) / size[1]  # the view's pixel size
    assert np.all(np.abs(np.asarray(st) - footprint["st"]) <= 1.5 * pixel_in_st)
