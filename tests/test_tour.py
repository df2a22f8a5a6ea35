"""`texlab tour`: the tour file checked before anything opens, and the window paging through
every stop under Xvfb, its pictures equal to `texlab shot` of the stop."""

import shutil

import numpy as np
import pytest
from PIL import Image

from app.cli import main
from app.tour import DEFAULT_TOUR, load

from test_window import SIZE, Window, display  # noqa: F401  (display: the Xvfb fixture)

GOOD_STOP = '''
[[stop]]
title = "Texels"
technique = "magnification"
set = { zoom = 16 }
point = "p"
look = "l"
'''


def test_the_lecture_tour_has_the_lecture_in_25_to_35_stops():
    tour = load(DEFAULT_TOUR)
    assert 25 <= len(tour.stops) <= 35
    titles = [stop.title for stop in tour.stops]
    order = ["Surface detail", "Types of texture mapping", "Texture coordinates",
             "Blending texture and pixel colours", "Meshes and seams: seamless textures",
             "Resolution mismatches: the lucky case", "1. No filter",
             "2. Bilinear interpolation filter", "Mipmap filtering: multum in parvo",
             "Creating a mipmap: 2 x 2 averaging", "With and without mipmapping",
             "Textures as illumination: lightmaps only", "Why do rough surfaces look rough?",
             "Format of a bump map: the 9 x 9", "CrazyBump: a normal map from a photo"]
    assert [titles.index(title) for title in order] == sorted(titles.index(t) for t in order)


def test_check_accepts_a_good_tour(tmp_path, capsys):
    path = tmp_path / "mine.toml"
    path.write_text('title = "Mine"\n' + GOOD_STOP + GOOD_STOP)
    assert main(["tour", "--check", str(path)]) == 0
    assert "2 stops, every one valid" in capsys.readouterr().out


@pytest.mark.parametrize("second_stop, line, message", [
    ('[[stop]]\ntitle = "Two"\ntechnique = "magnifcation"\npoint = "p"\nlook = "l"\n', 12,
     "stop 2 ('Two'): unknown technique 'magnifcation'"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\nset = { zom = 2 }\npoint = "p"\nlook = "l"\n', 13,
     "stop 2 ('Two'): technique magnification has no option 'zom'"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\nset = { zoom = 99 }\npoint = "p"\nlook = "l"\n',
     13, "stop 2 ('Two'): option zoom: '99' is not 1 to 32"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\ncamera = "left"\npoint = "p"\nlook = "l"\n', 13,
     "stop 2 ('Two'): camera must be an array, not str"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\ncamera = [1, 2]\npoint = "p"\nlook = "l"\n', 13,
     "camera must be [yaw, pitch, zoom]"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\npoint = 7\nlook = "l"\n', 13,
     "stop 2 ('Two'): point must be a string, not int"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\nlook = "l"\n', 10,
     "stop 2 ('Two'): no point"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\npoint = "p"\nlook = "l"\ncolour = 1\n', 15,
     "stop 2 ('Two'): unknown key 'colour'"),
    ('[[stop]]\ntitle = "Two"\ntechnique = 4\nsplit = { filter = "LINEAR", zoom = 2 }\n'
     'point = "p"\nlook = "l"\n', 13, "split names one option"),
    ('[[stop]\ntitle = "Two"\n', 10, "not valid TOML"),
])
def test_a_bad_tour_is_refused_in_one_line_naming_file_line_and_stop(tmp_path, second_stop,
                                                                     line, message):
    from test_cli import one_line_error, texlab

    path = tmp_path / "bad.toml"
    path.write_text('title = "Bad"\n' + GOOD_STOP + "\n" + second_stop)
    for args in (["tour", "--check", str(path)], ["tour", str(path)]):  # before any window
        error = one_line_error(texlab(*args, env={"DISPLAY": ":none"}), 2)
        assert error.startswith(f"texlab: {path}:{line}: ") and message in error, error


needs_x = pytest.mark.skipif(not (shutil.which("Xvfb") and shutil.which("xdotool")),
                             reason="the tour's window test needs Xvfb and xdotool")


def _heat_map_stop(tour):
    return next(stop for stop in tour.stops
                if stop.technique.name == "mipmap-levels" and stop.state["view"] == "lod")


def _tour_app(features, capsys):
    """The tour's window at the heat map's stop on a stand-in for the context: its session,
    what it clears, nothing drawn."""
    from types import SimpleNamespace

    from app.ui.tour import TourApp, TourSession

    tour = load(DEFAULT_TOUR)
    first = tour.stops[0]
    app = TourApp.__new__(TourApp)
    app.session = TourSession.start(first.technique, first.state, tour=tour, features=features,
                                    size=SIZE)
    app.session.go(_heat_map_stop(tour).number - 1)
    capsys.readouterr()  # the stop's line
    cleared = []
    app.gl = SimpleNamespace(ctx=SimpleNamespace(screen=SimpleNamespace(use=lambda: None),
                                                 clear=lambda *rgb: cleared.append(rgb)))
    app.caption = SimpleNamespace(draw=lambda rows, size, bottom: None)
    return app, cleared


def test_a_stop_the_context_cannot_draw_says_what_it_lacks(monkeypatch, capsys):
    """On OpenGL 3.3 (softpipe) the LOD heat map's stop says in one row what the context
    lacks, and P says it at once, as `texlab shot` says it; the stop is not drawn, so no
    shader error stops the tour's later stops from drawing."""
    from app.techniques.base import Features
    from app.ui.hud import Kind
    from app.ui.window import App

    drawn = []
    monkeypatch.setattr(App, "draw_scene", lambda app, size: drawn.append("scene"))
    monkeypatch.setattr(App, "draw_hud", lambda app, rows, size: drawn.append(rows))
    app, cleared = _tour_app(Features(query_lod=False), capsys)
    lacks = ("mipmap-levels view=lod: the heat map needs textureQueryLod (OpenGL 4.0), which "
             "this context lacks")
    app.session.press("p")  # answered at once, before any frame
    assert capsys.readouterr().err == f"texlab: screenshot not taken: {lacks}\n"
    app.session.pending.add("screenshot")  # a request not made by its key
    app.draw_scene(SIZE)
    app.draw_hud([], SIZE)
    assert cleared and not app.session.pending
    assert capsys.readouterr().err == f"texlab: screenshot not taken: {lacks}\n"
    (rows,) = drawn
    assert [(row.text, row.kind) for row in rows[1:]] == [(f"not drawn here\t{lacks}",
                                                           Kind.ERROR)]
    drawn.clear()
    app, cleared = _tour_app(Features(), capsys)  # OpenGL 4.0: drawn as every stop is
    app.session.press("p")
    app.draw_scene(SIZE)
    app.draw_hud([], SIZE)
    assert drawn[0] == "scene" and len(drawn[1]) == 1 and not cleared
    assert app.session.pending == {"screenshot"}  # App.draw_scene (stood in for) takes it


@needs_x
def test_the_window_pages_through_every_stop_and_shows_what_shot_draws(display, tmp_path,  # noqa: F811
                                                                       renderer):
    tour = load(DEFAULT_TOUR)
    window = Window(display, tmp_path / "shots", "--paused", command="tour")
    heat_map = _heat_map_stop(tour)  # OpenGL 4.0's textureQueryLod: not drawn on softpipe
    missing = heat_map.technique.unavailable(heat_map.state, renderer.features)
    try:
        checked = {1: tour.stops[0], 5: tour.stops[4], 18: tour.stops[17],  # camera, splits
                   heat_map.number: heat_map}
        for stop in tour.stops:
            if stop.number > 1:
                window.key("Next")
                assert window.expect("stop ") == (f"stop {stop.number} of {len(tour.stops)}: "
                                                  f"{stop.title}")
            if stop is heat_map and missing:  # P says why not (on stderr, read at the end)
                assert main(["shot", *stop.shot_args(SIZE), "-o", str(tmp_path / "x.png")]) == 2
                window.key("p")
            elif stop.number in checked:
                out = tmp_path / f"stop-{stop.number}.png"
                assert main(["shot", *stop.shot_args(SIZE), "-o", str(out)]) == 0
                assert np.array_equal(window.screenshot(), np.asarray(Image.open(out)))
        window.key("Next")  # past the last stop: stays
        window.key("Prior", "Prior")  # back two, by PageUp
        assert window.expect("stop ").startswith(f"stop {len(tour.stops) - 1} of")
        assert window.expect("stop ").startswith(f"stop {len(tour.stops) - 2} of")
        # explore: a key changes the state, and the tour resumes on the next stop
        window.key("Left")
        assert window.expect("stop ").startswith(f"stop {len(tour.stops) - 3} of")
        window.key("m", "Right")
        stop = tour.stops[len(tour.stops) - 3]
        assert window.expect("stop ").startswith(f"stop {stop.number} of")
        out = tmp_path / "resumed.png"
        assert main(["shot", *stop.shot_args(SIZE), "-o", str(out)]) == 0
        assert np.array_equal(window.screenshot(), np.asarray(Image.open(out)))
    finally:
        window.close()
    errors = window.process.stderr.read()
    if missing:
        assert f"texlab: screenshot not taken: mipmap-levels {missing}\n" in errors, errors
    assert "Traceback" not in errors, errors
