"""The window's shell with a stand-in for glfw (no display needed): the loop's bookkeeping,
glfw's keys translated into the session's key names, and what the shell does when the
session changes. What the keys themselves do is tests/test_session.py."""

from types import SimpleNamespace

import pytest

from app.techniques import get
from app.ui.session import Session
from app.ui.window import App, key_name


class FakeGlfw:
    """Reports a minimised window (0 x 0 framebuffer) for a few frames, then closes."""

    def __init__(self, frames):
        self.frames, self.waited, self.swapped = frames, 0, 0

    def window_should_close(self, window):
        self.frames -= 1
        return self.frames < 0

    def poll_events(self):
        pass

    def get_framebuffer_size(self, window):
        return (0, 0)

    def wait_events_timeout(self, seconds):
        self.waited += 1

    def swap_buffers(self, window):
        self.swapped += 1


def test_a_minimised_window_is_not_drawn_into():
    app = App.__new__(App)
    app.glfw, app.window = FakeGlfw(frames=5), object()
    app.draw = lambda size: (_ for _ in ()).throw(AssertionError("drew into 0 x 0"))
    app.loop()
    assert app.glfw.waited == 5 and app.glfw.swapped == 0


def test_glfw_keys_become_the_key_tables_names():
    import glfw

    assert [key_name(glfw, k) for k in (glfw.KEY_W, glfw.KEY_1, glfw.KEY_PAGE_DOWN,
                                        glfw.KEY_KP_ENTER, glfw.KEY_F12, glfw.KEY_ESCAPE)] \
        == ["w", "1", "PageDown", "Enter", "F12", "Escape"]
    assert key_name(glfw, glfw.KEY_LEFT_SHIFT) is None


def shell(technique="texture-mapping"):
    """An App around a session, its glfw and renderer stand-ins recording what it asks."""
    import glfw

    asked = []
    app = App.__new__(App)
    app.glfw = SimpleNamespace(**{name: getattr(glfw, name) for name in dir(glfw)
                                  if name.startswith(("KEY_", "MOD_", "PRESS"))},
                               get_framebuffer_size=lambda window: (64, 40),
                               set_window_should_close=lambda window, close: asked.append(
                                   "close"),
                               set_window_title=lambda window, title: asked.append(title))
    app.window, app.panel, app.broken = object(), None, None
    app.renderer = SimpleNamespace(release_all=lambda: asked.append("release"),
                                   reload_shaders=lambda: [])
    app.session = Session.start(get(technique), get(technique).state())
    app.shown = (app.session.technique, app.session.title)
    return app, asked


def test_the_shell_passes_keys_on_and_carries_out_the_sessions_requests(capsys):
    app, asked = shell()
    press = app.glfw.PRESS
    app.on_key(app.window, app.glfw.KEY_W, 0, press, app.glfw.MOD_SHIFT)
    assert app.session.state["wrap"] == "CLAMP_TO_BORDER"  # Shift: the previous value
    app.on_key(app.window, app.glfw.KEY_W, 0, press + 1, 0)  # a release (or repeat): nothing
    assert app.session.state["wrap"] == "CLAMP_TO_BORDER"
    app.on_key(app.window, app.glfw.KEY_R, 0, press, 0)
    assert app.session.message.text == "shaders reloaded" and "shaders reloaded" in \
        capsys.readouterr().out
    app.on_key(app.window, app.glfw.KEY_ESCAPE, 0, press, 0)
    assert asked == ["close"] and not app.session.pending


def test_a_switch_releases_the_last_techniques_objects_once_and_retitles():
    app, asked = shell()
    app.follow_session()
    assert asked == []  # nothing changed
    app.session.press("1")  # the same technique
    app.follow_session()
    assert asked == []
    app.session.press("4")
    app.session.press("2")  # two switches between frames: one release
    app.follow_session()
    assert asked == ["release", "texlab: Blend modes"]


def test_the_huds_frame_time_is_the_median_of_the_intervals_the_loop_measured(monkeypatch):
    from app.ui import window

    app, _ = shell()
    app.gl = SimpleNamespace(ctx=SimpleNamespace(info={"GL_RENDERER": "stand-in"}))
    app.renderer.max_anisotropy = None
    app.layer, app.trace_panel, app.ready_said = None, None, True
    app.draw_scene = lambda size: None
    shown = []
    app.draw_hud = lambda rows, size: shown.append(rows[-1].label)
    starts = iter([1.000, 1.010, 1.022, 1.033, 1.300, 1.313, 1.326])  # each frame's start
    monkeypatch.setattr(window.time, "perf_counter", lambda: next(starts))
    app.last_frame = 0.990
    for _ in range(7):
        app.draw((64, 40))
    # intervals 10, 10, 12, 11, 267, 13, 13 ms: the figure is taken at the first frame and
    # again a quarter of a second later, the median of the intervals then
    assert shown[0].startswith(" 10.0 ms/frame")
    assert shown[4].startswith(" 11.0 ms/frame") and shown[-1] == shown[4]
    assert app.session.clock.median_ms == pytest.approx(12.0)
