"""`texlab bench`: each item reports what it promises (the figures themselves are the
bench's business, never a timed test's)."""

import json
import re
import shutil

import pytest

from app.bench import ITEMS, markdown, meshload, soak, window
from app.cli import main
from app.techniques import TECHNIQUES

from conftest import ROOT


def _item(capsys, *args):
    assert main(["bench", *args, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_frame_cost_covers_every_technique_and_allocates_nothing(gl, capsys):
    report = _item(capsys, "--only", "frames", "--size", "64x48")
    frames = report["frames"]
    assert frames["size"] == [64, 48]
    assert list(frames["techniques"]) == [t.name for t in TECHNIQUES]
    for name, figures in frames["techniques"].items():
        assert 0 < figures["python_median_ms"] <= figures["python_worst_ms"], name
        assert figures["gpu_median_ms"] > 0 and figures["steady_objects"], name
    table = markdown(report)
    assert "| frame, lightmaps (7 states) | Python" in table and "at 64x48" in table


def test_startup_times_texlab_shot_against_the_baseline(gl, capsys):
    start = _item(capsys, "--only", "startup", "--size", "320x200")["startup"]
    assert set(start["phases_ms"]) == {"import", "context", "shaders", "first frame", "encode"}
    assert start["bytecode"] == "cached, for both"  # not texlab compiling its source each run
    assert all(ms > 0 for ms in start["phases_ms"].values())
    for figure in (start["texlab_shot"], start["baseline"]):
        assert 0 < figure["min_ms"] <= figure["median_ms"] <= figure["max_ms"]
    assert start["ratio_to_baseline"] == pytest.approx(
        start["texlab_shot"]["median_ms"] / start["baseline"]["median_ms"])


def _drawable(technique, renderer):
    """The showcase states this context can draw (OpenGL 3.3 has no LOD heat map)."""
    return [s for s in technique.showcase_states()
            if not technique.unavailable(s, renderer.features)]


def test_every_item_has_a_table_row_builder():
    import app.bench

    listed = re.findall(r"^(\w+) {2,}", app.bench.__doc__, flags=re.M)
    assert list(ITEMS) == listed  # the module's docstring names every item, in order
    readme = (ROOT / "README.md").read_text()
    row = re.search(r"^\| `texlab bench .*\(items: (.*?)\) \|$", readme, flags=re.M)
    assert row.group(1).split(", ") == listed  # and so does the README's command table
    assert all(callable(rows) for _, rows in ITEMS.values())


def test_the_floor_draws_every_showcase_state_with_the_same_picture(renderer, capsys):
    report = _item(capsys, "--only", "floor", "--size", "64x48")["floor"]
    assert list(report["techniques"]) == [t.name for t in TECHNIQUES]
    for name, figures in report["techniques"].items():
        states = figures["states"]
        assert len(states) == len(_drawable(next(t for t in TECHNIQUES if t.name == name),
                                            renderer))
        assert all(s["same_picture"] and s["ratio"] > 0 for s in states), name
        assert figures["median_ratio"] <= figures["worst_ratio"]
    minimal = report["techniques"]["minification"]["states"]
    assert not any(s["own_program_draws"] for s in minimal)  # a real minimal program
    assert "| floor, minification at 64x48 | texlab / minimal program" in markdown(
        {"machine": {"cores": 2, "renderer": ""}, "floor": report})


def test_the_switch_item_reports_each_state_change_first_frame_and_its_compiles(
        renderer, capsys, monkeypatch):
    from app.bench import switch

    fresh = {"techniques": {"seams": {
        "changes": 2, "within_target": 1, "median_first_frame_ms": 70.0,
        "worst_first_frame_ms": 120.0, "states": [
            {"new_variants": 1, "first_frame_ms": 20.0, "within_target": True},
            {"new_variants": 1, "first_frame_ms": 120.0, "within_target": False}]}}}
    asked = []  # the fresh-cache children are the switch item's own test's (test_warmup)
    monkeypatch.setattr(switch, "fresh_cache", lambda size: asked.append(size) or {
        "cold": fresh, "warmed": fresh, "warmup_s": 12.0})
    report = _item(capsys, "--only", "switch", "--size", "64x48")["switch"]
    assert asked == [(64, 48)]
    assert list(report["techniques"]) == [t.name for t in TECHNIQUES]
    assert report["targets"]["first_frame_ms"] == 50.0
    for name, figures in report["techniques"].items():
        states = figures["states"]
        assert len(states) == len(_drawable(next(t for t in TECHNIQUES if t.name == name),
                                            renderer))
        for state in states:
            assert state["first_frame_ms"] > 0 and state["steady_ms"] > 0, state
            if state["new_variants"] <= 4:  # one compile per new variant
                assert state["programs_compiled"] == state["new_variants"], state
            else:  # a table: a program per outline, fewer than its states
                assert 1 <= state["programs_compiled"] < state["new_variants"], state
        assert figures["changes"] == sum(s["new_variants"] > 0 for s in states)
    table = next(s for s in report["techniques"]["blend-modes"]["states"]
                 if s["state"].startswith("table"))
    assert table["shared"] and table["new_variants"] > 40  # less the state before's
    rows = markdown({"machine": {"cores": 2, "renderer": ""}, "switch": report})
    assert "| state change, blend-modes at 64x48 | first frame of a state needing new" in rows
    assert f"{table['new_variants']} new variants, 2 programs compiled (shared)" in rows
    assert ("fresh shader cache (a first run on the machine) | cold: 1 of 2 within 50 ms, "
            "median 70 ms, worst 120 ms; after the window's warm-up (12 s at nice 19): 1 of 2"
            ) in rows


@pytest.mark.skipif(not shutil.which("Xvfb"), reason="the window item needs Xvfb (apt-get "
                    "install xvfb)")
def test_the_window_item_times_every_showcase_state_in_the_real_window(renderer, monkeypatch,
                                                                        capsys):
    monkeypatch.delenv("DISPLAY", raising=False)  # the item starts its own Xvfb
    monkeypatch.setattr(window, "FRAMES", 2)
    report = window.window_rates(None, {"size": (64, 48)})
    assert report["size"] == [64, 48] and report["renderer"], report
    for technique in TECHNIQUES:
        states = report["techniques"][technique.name]
        assert len(states) == len(_drawable(technique, renderer))
        assert all(s["window_ms"] > 0 and s["floor_ms"] > 0 for s in states)
        assert all(s["verdict"] in ("pass", "fail", "exception") for s in states)
    assert "| window, minification at 64x48 | " in "\n".join(window.rows(report))


def test_the_window_item_judges_each_state_against_60_fps_and_names_slow_floors():
    def state(window_ms, floor_ms, hud_ms=None):
        return window.verdict({"state": "s", "window_ms": window_ms, "draw_ms": 1.0,
                               "floor_ms": floor_ms,
                               "hud_ms": window_ms if hud_ms is None else hud_ms})

    assert state(16.0, 3.0)["verdict"] == "pass"
    assert state(17.0, 3.0)["verdict"] == "fail"
    assert state(170.0, 150.0)["verdict"] == "exception"  # 16x anisotropy: the floor's own
    assert state(10.0, 3.0, hud_ms=10.4)["hud_agrees"]
    assert not state(16.0, 3.0, hud_ms=43.0)["hud_agrees"]
    report = {"size": [1280, 720], "techniques": {"minification": [
        {**state(10.0, 3.0), "state": "ground"}, {**state(20.0, 4.0), "state": "tunnel"},
        {**state(164.0, 146.0), "state": "aniso16"}]}}
    row = window.rows(report)[0]
    assert "1 of 3 states at 60 fps or more" in row
    assert "FAIL: tunnel 20.0 ms (draw 1.0, floor 4.0)" in row
    assert "aniso16 164.0 ms (floor 146.0)" in row and "the HUD agrees in 3 of 3" in row


@pytest.mark.skipif(not shutil.which("Xvfb"), reason="the meshload item's window needs Xvfb")
def test_the_meshload_item_times_shot_and_the_window_from_process_start(monkeypatch):
    """Both fresh processes say their first frame with its phases; the item times each from
    just before it starts, then the window's pace still and orbiting (a small sheet here)."""
    monkeypatch.delenv("DISPLAY", raising=False)  # the item starts its own Xvfb
    monkeypatch.setattr(meshload, "TRIANGLES", 2_000)
    monkeypatch.setattr(meshload, "RUNS", 1)
    monkeypatch.setattr(meshload, "SIZE", "64x48")
    report = meshload.meshload()
    assert report["triangles"] == 1_922
    shot, window_run = report["shot"], report["window"]
    assert list(shot["phases_s"]) == ["import", "mesh", "context", "shaders", "first frame"]
    assert list(window_run["phases_s"]) == ["import", "mesh", "window", "session",
                                            "first frame"]
    for figures in (shot, window_run):
        assert figures["first_frame_s"] >= sum(figures["phases_s"].values()) > 0
        assert figures["cpu_s"] > 0 and figures["peak_rss_mb"] > 0
    assert report["pace"]["still_ms"] > 0 and report["pace"]["orbit_ms"] > 0
    shot_row, window_row, pace_row = meshload.rows(report)
    assert "from process start to the first frame, texlab shot, 64x48 | target <= 3 s" in \
        shot_row
    assert "texlab run (the window), 64x48" in window_row
    assert "ms still" in pace_row and "ms orbiting" in pace_row


def test_a_panel_slider_drag_is_drawn_in_the_next_frame(renderer):
    pytest.importorskip("imgui_bundle", reason="the panel needs imgui-bundle")
    from app.bench import panel
    from app.ui.imgui_layer import ImguiLayer
    from app.ui.panel import Panel

    ctx = renderer.ctx
    screen = ctx.framebuffer([ctx.renderbuffer(panel.PANEL_SIZE, 4)])
    screen.use()
    layer = ImguiLayer(renderer.gl)
    try:
        drag = panel.slider_drag(renderer, layer, Panel(copy=None, report=False), screen)
    finally:
        layer.release()
        screen.color_attachments[0].release()
        screen.release()
    assert drag["changed_in_frame"] is not None and drag["frames_to_draw"] == 1


def test_the_soak_returns_to_its_baseline_without_growing(renderer):
    """The bench soaks 2,000 switches; 150 here (every technique many times over)."""
    figures = soak.soak(renderer, switches=150)
    assert figures["objects_after"] == figures["baseline_objects"]
    assert sum(figures["baseline_objects"].values()) == 0 and figures["most_live_objects"] > 0
    assert figures["rss_growth_mb"] <= soak.RSS_GROWTH_TARGET_MB


def test_peak_memory_is_the_gallery_process_own(gl, capsys):
    memory = _item(capsys, "--only", "memory")["memory"]
    assert memory["peak_rss_mb"] > 40  # numpy, moderngl and llvmpipe at the least
    assert "| peak memory of texlab gallery" in markdown({"machine": {"cores": 2, "renderer": ""},
                                                       "memory": memory})


def test_the_probe_item_times_the_probe_the_cold_commands_and_the_reference_view(
        renderer, monkeypatch):
    from app.bench import probe as probe_item

    monkeypatch.setattr(probe_item, "COLD_RUNS", 1)  # the bench runs 3 of each
    monkeypatch.setattr(probe_item, "TECHNIQUES", TECHNIQUES[:2])  # the bench: all of them
    monkeypatch.setattr(probe_item, "REFERENCE_VIEW_SIZE", (48, 30))  # the bench: 320 x 200
    figures = probe_item.probe(renderer, {"size": (96, 64)})
    assert figures["size"] == [96, 64] and figures["warm"]["median_ms"] > 0
    assert figures["cold_ratio"] == pytest.approx(
        figures["cold_probe"]["median_ms"] / figures["cold_shot"]["median_ms"])
    names = [t.name for t in TECHNIQUES[:2]]
    assert list(figures["reference_view_ms"]) == names
    assert list(figures["reference_view_showcase_ms"]) == names  # each one's worst state
    assert all(len(size) == 2 for size in figures["reference_view_sizes"].values())
    table = markdown({"machine": {"cores": 2, "renderer": ""}, "probe": figures})
    assert "| probe: cold texlab probe / cold texlab shot" in table
    assert "(target <= 150 ms)" in table and "showcase states" in table
