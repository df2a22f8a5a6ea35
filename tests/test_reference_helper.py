"""The reference view's helper process (app.ui.reference_helper): the picture it draws with
this process, a part each, is the one cpu.render draws alone, every field bit for bit,
wherever the cut; it gets the GPU's levels however this process came by them; the cut
follows the two sides' times; an update in which it built levels is cold; where there is one
core it starts nothing; a frame that does not pickle, a narrow picture or a scissor box is
drawn here; where it has died the whole picture is drawn here and stdout says so once; an
error in either part is raised here, and the next render is whole."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from app.compare import hardware_mipmapped
from app.core.conformance import SPEC_MINIMUM
from app.cpu import renderer as cpu
from app.cpu.sampling import TextureStore
from app.techniques import Inputs, get
from app.ui import reference_helper
from app.ui.reference_helper import SHARE_RANGE, ReferenceHelper, balanced


@pytest.fixture(scope="module")
def helper():
    helper = ReferenceHelper()
    if not helper.ready(timeout=60.0):
        pytest.skip("one core: the reference view draws in one process")
    yield helper
    helper.close()


def _frame_and_device(renderer, name, settings, size, precision):
    technique = get(name)
    frame = technique.frame(technique.state(settings), Inputs(size, 0.0, None))
    read_back = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)}
    return frame, cpu.Device(max_anisotropy=renderer.max_anisotropy, read_back=read_back,
                             precision=precision)


def _assert_same(joined: cpu.Reference, alone: cpu.Reference) -> None:
    for field in dataclasses.fields(cpu.Reference):
        mine, theirs = getattr(joined, field.name), getattr(alone, field.name)
        assert (mine is None) == (theirs is None), field.name
        if mine is not None:
            assert mine.shape == theirs.shape and np.array_equal(mine, theirs), field.name


# The lightmapped room (two units, trilinear), an inset (minification's level strip),
# blending, a procedural texture, the bump shader; odd widths cut off the quads' middle.
CASES = [("lightmaps", {}, (160, 100)),
         ("minification", {"filter": "LINEAR_MIPMAP_LINEAR"}, (130, 82)),
         ("blend-modes", {}, (97, 61)),
         ("texture-mapping", {"texture": "checker"}, (101, 64)),
         ("bump-mapping", {}, (96, 60)),
         ("seams", {}, (128, 80))]


@pytest.mark.parametrize("name, settings, size", CASES)
@pytest.mark.parametrize("precision", [SPEC_MINIMUM, None], ids=["intervals", "spec"])
def test_the_parts_joined_are_the_whole_picture(renderer, helper, name, settings, size,
                                                 precision):
    frame, device = _frame_and_device(renderer, name, settings, size, precision)
    alone = cpu.render(frame, size, device)
    textures = TextureStore()
    helper.share = 0.5
    for _ in range(2):  # the second with the helper's levels kept and nothing sent again
        _assert_same(helper.render(frame, size, device, textures=textures), alone)
    assert set(device.read_back) <= helper._sent


def test_levels_read_back_before_the_helper_was_up_reach_it(renderer):
    """The window's first update is drawn here alone while the helper starts; its store
    keeps the levels the GPU generated, and the next updates read back none (the store has
    them). The helper is sent them from the store: its part samples the GPU's levels, not
    ones it would build itself, which differ (the room's textures: the driver's own box
    filter)."""
    frame, device = _frame_and_device(renderer, "lightmaps", {"mode": "texture"}, (128, 80),
                                      SPEC_MINIMUM)
    assert device.read_back  # the GPU generates this state's mipmaps
    textures = TextureStore()
    alone = cpu.render(frame, (128, 80), device, textures=textures)  # the first update
    fresh = ReferenceHelper()  # one that has been sent nothing yet
    if not fresh.ready(timeout=60.0):
        pytest.skip("one core: the reference view draws in one process")
    try:
        later = dataclasses.replace(device, read_back={})  # nothing new to read back
        _assert_same(fresh.render(frame, (128, 80), later, textures=textures), alone)
        assert set(device.read_back) <= fresh._sent
    finally:
        fresh.close()


def test_an_update_whose_helper_built_levels_is_cold(renderer, monkeypatch):
    """The helper builds a texture's levels the first time its part samples it, which in the
    window is after this process built them (its first update, drawn alone): that update is
    cold too, and the budget does not take it as the measure of the next ones."""
    from app.ui import reference_view as view

    clock = iter(range(0, 10_000))  # every update takes a second
    monkeypatch.setattr(view.time, "perf_counter", lambda: float(next(clock)))
    technique, full = get("seams"), (96, 60)
    state, textures, budget = technique.state(), TextureStore(), view.Budget(150.0)
    fresh = ReferenceHelper()
    if not fresh.ready(timeout=60.0):
        pytest.skip("one core: the reference view draws in one process")

    def update(helper):
        view.reference_view(renderer, technique, state,
                            lambda at: technique.frame(state, Inputs(at, 0.0, None)), full,
                            textures, budget, helper)

    try:
        update(None)  # drawn alone while the helper starts: this process builds the levels
        update(fresh)  # the helper builds them: cold, so not even once over
        assert fresh.built > 0 and "seams" not in budget.over
        assert budget.size("seams", full) == full
        for _ in range(4):  # until its part (the cut moves) has sampled every texture
            built = fresh.built
            update(fresh)
            if fresh.built == built:
                break
        assert "seams" in budget.over  # a warm update over the target
    finally:
        fresh.close()


@pytest.mark.parametrize("share", [0.3, 0.55, 0.7])
def test_a_cut_anywhere_joins_to_the_whole_picture(renderer, helper, share):
    frame, device = _frame_and_device(renderer, "lightmaps", {"mode": "both"}, (130, 80),
                                      SPEC_MINIMUM)
    helper.share = share
    _assert_same(helper.render(frame, (130, 80), device), cpu.render(frame, (130, 80), device))


def test_the_cut_moves_to_where_both_sides_finish_together():
    assert balanced(0.5, 100.0, 100.0) == 0.5
    slower_there = balanced(0.5, 100.0, 120.0)  # the helper took longer: more columns here
    assert 0.5 < slower_there < 120.0 / 220.0
    assert balanced(0.5, 120.0, 100.0) < 0.5
    share = 0.5
    for _ in range(12):  # sides whose time per column stays as it is: the cut settles
        share = balanced(share, 100.0 * share / 0.5, 110.0 * (1.0 - share) / 0.5)
    assert abs(share - 110.0 / 210.0) < 1e-3
    assert balanced(0.7, 1.0, 500.0) == SHARE_RANGE[1]
    assert balanced(0.3, 500.0, 1.0) == SHARE_RANGE[0]


def test_the_helpers_times_move_the_cut(renderer, helper, monkeypatch):
    """The helper reports its part's time: against a part here that took a second (a clock
    that says so), the next cut gives this process fewer columns."""
    frame, device = _frame_and_device(renderer, "lightmaps", {}, (128, 80), SPEC_MINIMUM)
    ticks = iter([0.0, 1.0])
    monkeypatch.setattr(reference_helper, "time",
                        type("Clock", (), {"perf_counter": staticmethod(lambda: next(ticks))}))
    helper.share = 0.5
    helper.render(frame, (128, 80), device)
    assert SHARE_RANGE[0] <= helper.share < 0.5


def test_a_narrow_picture_or_a_scissor_is_drawn_here(renderer, helper, monkeypatch):
    frame, device = _frame_and_device(renderer, "seams", {}, (32, 20), SPEC_MINIMUM)
    sent = []
    monkeypatch.setattr(helper._connection, "send", sent.append)
    _assert_same(helper.render(frame, (32, 20), device), cpu.render(frame, (32, 20), device))
    box = (0, 0, 16, 20)
    _assert_same(helper.render(frame, (32, 20), device, box),
                 cpu.render(frame, (32, 20), device, box))
    assert sent == []


def test_a_frame_that_cannot_be_sent_is_drawn_here_and_the_helper_stays(renderer, helper,
                                                                       monkeypatch):
    import pickle

    frame, device = _frame_and_device(renderer, "seams", {}, (128, 80), SPEC_MINIMUM)

    def refuse(message):
        raise pickle.PicklingError("a frame with something that does not pickle")

    monkeypatch.setattr(helper._connection, "send", refuse)
    _assert_same(helper.render(frame, (128, 80), device), cpu.render(frame, (128, 80), device))
    monkeypatch.undo()
    assert helper.ready()
    _assert_same(helper.render(frame, (128, 80), device), cpu.render(frame, (128, 80), device))


def test_one_core_starts_no_helper(monkeypatch):
    monkeypatch.setattr(reference_helper, "default_jobs", lambda: 1)
    lonely = ReferenceHelper()
    assert lonely._process is None and not lonely.ready(timeout=0.1)


@pytest.mark.parametrize("half", ["theirs", "both"])
def test_an_error_in_a_half_is_raised_here_and_the_next_render_is_whole(renderer, helper,
                                                                        half, monkeypatch):
    """The helper's error is raised here; where this half raised too, the helper's reply is
    read all the same, so the next render joins its own two halves."""
    frame, device = _frame_and_device(renderer, "seams", {}, (128, 80), SPEC_MINIMUM)
    broken = dataclasses.replace(frame, draws=[dataclasses.replace(
        frame.draws[0], mesh=dataclasses.replace(frame.draws[0].mesh,
                                                 indices=frame.draws[0].mesh.indices + 10**6))])
    if half == "theirs":  # this process draws its left half of the whole frame
        original = cpu.render
        monkeypatch.setattr(cpu, "render", lambda f, *rest: original(
            frame if f is broken else f, *rest))
    with pytest.raises(IndexError):
        helper.render(broken, (128, 80), device)
    monkeypatch.undo()
    assert helper.ready()  # still serving
    other = _frame_and_device(renderer, "lightmaps", {}, (128, 80), SPEC_MINIMUM)
    for whole, its_device in ((frame, device), other):
        _assert_same(helper.render(whole, (128, 80), its_device),
                     cpu.render(whole, (128, 80), its_device))


def test_a_dead_helper_leaves_the_picture_whole_and_says_so_once(renderer, capsys):
    dying = ReferenceHelper()
    if not dying.ready(timeout=60.0):
        pytest.skip("one core: the reference view draws in one process")
    frame, device = _frame_and_device(renderer, "seams", {}, (128, 80), SPEC_MINIMUM)
    dying._process.kill()
    dying._process.join()
    alone = cpu.render(frame, (128, 80), device)
    for _ in range(2):
        _assert_same(dying.render(frame, (128, 80), device), alone)
    assert capsys.readouterr().out.count("helper process ended") == 1
    assert not dying.ready()
    dying.close()
