"""The window as a session, driven by key names and pointer moves, without glfw or a GL
context: the state, the split, the camera and the Frames it gives the renderers."""

from types import SimpleNamespace

import pytest

from app.core.features import Features
from app.core.orbit import Orbit
from app.techniques import TECHNIQUES, Inputs, get
from app.tour import DEFAULT_TOUR, load
from app.ui import inspector
from app.ui.hud import Kind
from app.ui.session import (
    FRAME_COUNT,
    HUD_REFRESH_S,
    QUIT,
    RELOAD,
    SCREENSHOT,
    WINDOW_KEYS,
    FrameClock,
    Session,
    option_keys,
)
from app.ui.tour import KEYS as TOUR_KEYS
from app.ui.tour import TourSession

SIZE = (64, 40)


def session(name="texture-mapping", features=None, **overrides):
    technique = get(name)
    return Session.start(technique, technique.state(overrides), features=features or Features(),
                         size=SIZE)


def number(name):
    return str([t.name for t in TECHNIQUES].index(name) + 1)


def test_option_keys_cycle_forwards_and_backwards():
    shown = session()
    shown.press("f")
    assert shown.state["filter"] == "NEAREST"  # LINEAR is the default and the last value
    shown.press("w", shift=True)
    assert shown.state["wrap"] == "CLAMP_TO_BORDER"
    assert shown.press("q") is None  # no option has this key: nothing changes
    assert shown.state == get("texture-mapping").state({"filter": "NEAREST",
                                                        "wrap": "CLAMP_TO_BORDER"})


def test_values_the_context_cannot_show_are_skipped_by_their_key():
    shown = session("minification", Features(max_anisotropy=4.0), filter="LINEAR_MIPMAP_LINEAR")
    seen = []
    for _ in range(4):
        shown.press("a")
        seen.append(shown.state["anisotropy"])
    assert seen == [2, 4, 4, 4]  # the range stops at this context's maximum: 8 is beyond it


def test_number_keys_switch_and_each_technique_keeps_its_state():
    shown = session()
    shown.press("w")
    shown.press("Tab")
    shown.pointer_down(10, 10)
    shown.pointer_moved(40, 20)
    shown.pointer_up(40, 20)
    assert not shown.orbit.is_identity
    shown.press("1")  # the same technique: nothing changes
    assert not shown.orbit.is_identity and shown.last_change == ("wrap", "REPEAT")
    shown.press(number("magnification"))
    assert shown.technique.name == "magnification" and shown.title == "texlab: Magnification"
    assert shown.orbit.is_identity and shown.last_change is None and shown.split_state() is None
    shown.press("9")  # no ninth technique
    assert shown.technique.name == "magnification"
    shown.press("1")
    assert shown.state["wrap"] == "MIRRORED_REPEAT"  # kept while another was shown


def test_tab_splits_the_last_change_and_the_view_gives_both_frames():
    shown = session("magnification")
    technique = shown.technique
    shown.press("Tab")
    assert shown.message.text.startswith("Tab: change an option first")
    assert shown.view(SIZE).left is None
    shown.press("f")  # NEAREST -> LINEAR: the left half keeps NEAREST
    view = shown.view(SIZE)
    before, after = technique.state({"filter": "NEAREST"}), technique.state({"filter": "LINEAR"})
    assert view.left_state == before and view.state == after
    assert view.left == technique.frame(before, Inputs(SIZE))
    assert view.frame == technique.frame(after, Inputs(SIZE))
    assert "--split" in shown.screenshot_text(SIZE)["texlab:command"]
    shown.press("Tab")
    assert shown.view(SIZE).left is None


def test_the_camera_follows_drags_and_the_wheel_and_turns_the_frame():
    shown = session()
    plain = shown.view(SIZE).frame
    shown.pointer_down(10, 10)
    for x in (20, 30, 40):
        shown.pointer_moved(x, 12)
    shown.pointer_up(40, 12)
    turned = Orbit().dragged(10, 2).dragged(10, 0).dragged(10, 0)  # each move, as it came
    assert shown.orbit == turned and not shown.inspector.on  # a drag, not a click
    shown.scroll(1)
    assert shown.orbit == turned.scrolled(1)
    frame = shown.view(SIZE).frame
    assert frame == shown.orbit.apply(plain) and frame.camera != plain.camera
    assert shown.screenshot_text(SIZE)["texlab:camera"] == shown.orbit.text()


def test_a_click_opens_the_inspector_at_that_pixel_in_framebuffer_pixels():
    shown = session()
    shown.pointer_down(10, 8)
    shown.pointer_moved(11, 8)
    shown.pointer_up(11, 9, pixels_per_point=2.0)  # HiDPI: two pixels per point
    assert shown.inspector.on and shown.inspector.pixel == (22, 18)
    assert shown.orbit == Orbit().dragged(1, 0)


def test_a_drag_on_a_corner_in_texture_space_moves_its_uv():
    from app.techniques import texture_mapping

    shown = session(view="texture-space")
    canvas = texture_mapping.uv_canvas(shown.state, SIZE)
    x, y = canvas.to_pixel(*texture_mapping.quad_coordinates(shown.state)[2])
    before = shown.state["uv"]
    shown.pointer_down(x, SIZE[1] - y)
    assert shown.pointer_moved(x - 5, SIZE[1] - y + 3)
    assert shown.state["uv"] != before and shown.last_change == ("uv", before)
    shown.pointer_up(x - 5, SIZE[1] - y + 3)
    assert shown.orbit.is_identity and not shown.inspector.on


def test_window_keys_toggle_the_session_and_ask_the_shell_for_the_rest():
    shown = session()
    shown.tick(0.5)
    shown.press("Space")
    shown.tick(0.5)
    assert shown.paused and shown.time == 0.5
    for key, request in (("p", SCREENSHOT), ("F12", SCREENSHOT), ("r", RELOAD),
                         ("Escape", QUIT)):
        shown.press(key)
        assert shown.take(request) and not shown.take(request) and not shown.pending
    shown.press("h")
    shown.press("F1")
    shown.press("F3")
    assert shown.show_help and not shown.panel_visible and shown.inspector.reference_on


def test_the_inspectors_keys_move_the_crosshair_and_fold_the_trace():
    shown = session()
    shown.press("Right")  # the inspector is off: no key of its is taken
    assert shown.inspector.pixel is None
    shown.press("F2")
    assert shown.inspector.on and shown.inspector.pixel == (32, 20)
    shown.press("Right")
    shown.press("Down", shift=True)
    assert shown.inspector.pixel == (33, 30)
    for _ in range(5):
        shown.press("Down", shift=True)
    assert shown.inspector.pixel == (33, SIZE[1] - 1)  # kept inside the window
    shown.inspector.trace = SimpleNamespace(steps=["a", "b", "c"])
    shown.inspector.open_steps = {2}  # a step folded open by a click on the panel
    shown.press("Enter")
    assert shown.inspector.open_steps == {0, 1, 2} and shown.inspector.open_request is True
    shown.press("Enter")
    assert shown.inspector.open_steps == set() and shown.inspector.open_request is False
    assert shown.press("PageDown") is None  # no longer the inspector's: a tour's
    shown.press("F2")
    shown.press("Right")
    assert not shown.inspector.on and shown.inspector.pixel == (33, SIZE[1] - 1)


@pytest.fixture
def tour_session():
    tour = load(DEFAULT_TOUR)
    first = tour.stops[0]
    shown = TourSession.start(first.technique, first.state, tour=tour, size=SIZE)
    shown.go(0)
    return shown


def test_the_tour_pages_and_home_puts_the_stop_back(tour_session):
    shown = tour_session
    shown.press("PageUp")  # before the first stop: stays
    assert shown.index == 0
    shown.press("PageDown")
    shown.press("Right")
    stop = shown.stop
    assert shown.index == 2 and shown.title == f"texlab: {stop.title}"
    assert shown.technique.name == stop.technique.name and shown.state == stop.state
    shown.press(number("blend-modes"))  # explore: another technique
    assert shown.technique.name == "blend-modes" and shown.title == "texlab: Blend modes"
    shown.press("Home")
    assert shown.technique.name == stop.technique.name and shown.orbit == stop.camera
    shown.press("Left")
    assert shown.index == 1
    for _ in range(len(shown.tour.stops)):
        shown.press("PageDown")
    assert shown.index == len(shown.tour.stops) - 1  # the last stop stays


def test_the_open_inspector_leaves_the_tour_its_paging_keys(tour_session):
    """The clash that was: PgUp/PgDn and Home were the tour's and the inspector's. Now the
    inspector's keys are the arrows and Enter only: PageDown, PageUp and Home page the tour
    with the inspector open (it traces the next stop's pixel), the arrows move its crosshair
    (the tour's Right and Left give way), and the tour's row says so."""
    shown = tour_session
    assert TOUR_KEYS.keys & inspector.KEYS.keys == {"Left", "Right"}
    shown.press("PageDown")
    assert shown.index == 1
    shown.press("F2")
    shown.inspector.trace = SimpleNamespace(steps=["a", "b", "c"])
    pixel = shown.inspector.pixel
    shown.press("PageDown")
    shown.press("Right")
    assert shown.index == 2 and shown.inspector.on
    assert shown.inspector.pixel == (pixel[0] + 1, pixel[1])
    shown.press("PageUp")
    assert shown.index == 1
    shown.press("Home")
    assert shown.index == 1 and shown.title == f"texlab: {shown.stop.title}"
    assert shown.where_row().values[-1] == "PageDown / PageUp: next / back, Home: this stop " \
        "again (arrows move the inspector's crosshair)"
    shown.press("F2")
    shown.press("Right")
    assert shown.index == 2 and shown.where_row().values[-1] == \
        "PageDown / PageUp: next / back, Home: this stop again"


def test_every_techniques_option_keys_reach_their_option():
    """No window key shadows an option letter (an option on P would never step)."""
    for technique in TECHNIQUES:
        shown = Session.start(technique, technique.state())
        for binding in option_keys(technique).bindings:
            taken = shown.press(binding.keys[0])
            assert (taken.keys, taken.does) == (binding.keys, binding.does), technique.name
        assert not WINDOW_KEYS.keys & option_keys(technique).keys


def test_the_help_is_written_from_the_key_table():
    from app.ui.session import help_rows

    rows = help_rows(get("texture-mapping"))
    labels = {row.label for row in rows}
    for binding in WINDOW_KEYS.bindings:
        assert binding.beside or binding.label in labels
        assert any(binding.does in row.text for row in rows)
    assert all(row.kind in (Kind.TITLE, Kind.OPTION, Kind.STATUS) for row in rows)
    assert rows[-1].text == "H\thide this help      Esc  quit"


def test_the_huds_own_key_words_name_bound_keys():
    """The status row's "H: help" and the split row's "Tab: off" name window keys."""
    from app.ui.hud import hud_rows

    shown = session()
    shown.press("f")
    rows = hud_rows(shown.technique, shown.state, 1.0, "gpu", False, None, shown.state)
    labels = {binding.label: binding for binding in WINDOW_KEYS.bindings}
    assert rows[-1].values[-1] == "H: help" and labels["H"].does == "hide this help"
    assert rows[-2].values[-1].endswith("(Tab: off)") and "split" in labels["Tab"].does


def test_the_huds_frame_time_is_the_median_of_the_loops_last_intervals():
    shown = session()
    shown.paused = True  # the HUD's clock runs paused too: the frames still take time
    intervals = [0.010, 0.012, 0.011, 0.250, 0.013]  # one slow frame (a HUD re-render, say)
    for seconds in intervals:
        shown.tick(seconds)
    assert shown.time == 0.0
    # taken at the first frame, then again once a quarter of a second of frames has passed
    # (at the slow one); the slow frame does not make the figure
    assert shown.frame_ms == pytest.approx(11.5)
    assert shown.clock.median_ms == pytest.approx(12.0)
    for _ in range(40):
        shown.tick(0.020)
    assert shown.frame_ms == pytest.approx(20.0)  # the last 30 only
    assert len(shown.clock.intervals) == FRAME_COUNT


def test_the_huds_frame_time_is_refreshed_four_times_a_second():
    clock = FrameClock(count=3, refresh_s=HUD_REFRESH_S)
    clock.add(0.1)
    assert clock.shown_ms == pytest.approx(100.0)  # the first frame gives a figure at once
    for seconds in (0.05, 0.05, 0.05, 0.05):  # 0.2 s of frames since it was taken
        clock.add(seconds)
        assert clock.shown_ms == pytest.approx(100.0)
    assert clock.median_ms == pytest.approx(50.0)
    clock.add(0.05)  # 0.25 s
    assert clock.shown_ms == pytest.approx(50.0)
