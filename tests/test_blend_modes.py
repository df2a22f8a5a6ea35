"""blend-modes: the formulas the HUD shows are the ones computed, undefined cells are drawn
as undefined, the recipes chain two units, and the scene's alpha is blended over a
checkerboard by the framebuffer, which the reference models (a wrong blend function fails)."""

import numpy as np
import pytest
from moderngl import ONE, ONE_MINUS_SRC_ALPHA, SRC_ALPHA, ZERO

from app.compare import compare_case
from app.core.scene import BASE_FORMATS
from app.cpu import texenv
from app.gpu import renderer as gpu_renderer
from app.techniques import Inputs, get
from app.techniques.blend_modes import (
    BLEND_NOTES,
    CHECKER_GREYS,
    FORMULAS,
    _scene_stages,
    combine_formula,
)

RNG = np.random.default_rng(8)
N = 64


def _components(base_format, texel):
    """GL 2.1 table 3.20 written out again, by hand, for the evaluation below."""
    r, rgb, a = texel[:, :1], texel[:, :3], texel[:, 3]
    return {"ALPHA": (np.zeros_like(rgb), a), "LUMINANCE": (np.repeat(r, 3, 1), np.ones(N)),
            "LUMINANCE_ALPHA": (np.repeat(r, 3, 1), a), "INTENSITY": (np.repeat(r, 3, 1), r[:, 0]),
            "RGB": (rgb, np.ones(N)), "RGBA": (rgb, a)}[base_format]


def _evaluate(text, symbols):
    value = eval(text, {"dot": lambda a, b: np.sum(a * b, axis=-1, keepdims=True)}, symbols)
    return np.clip(np.broadcast_to(value, (N, 3) if np.ndim(value) > 1 else (N,)), 0, 1)


def _inputs():
    previous, primary, texel = (RNG.uniform(0, 1, (N, 4)) for _ in range(3))
    env = RNG.uniform(0, 1, 4)
    return previous, primary, texel, env


@pytest.mark.parametrize("key", sorted(k for k, v in FORMULAS.items() if v is not None))
def test_the_shown_formula_of_each_table_cell_is_the_one_computed(key):
    mode, base_format = key
    previous, primary, texel, env = _inputs()
    from app.core.scene import TexEnvStage

    result, undefined = texenv.apply(TexEnvStage(mode, tuple(env)), 0, previous, primary,
                                     [texel], [base_format])
    cs, as_ = _components(base_format, texel)
    symbols = {"Cp": previous[:, :3], "Ap": previous[:, 3], "Cs": cs, "As": as_,
               "Cc": env[:3], "Ac": env[3]}
    colour_text, alpha_text = FORMULAS[key]
    symbols_rgb = {**symbols, "As": as_[:, None], "Ap": previous[:, 3:]}  # broadcast per row
    assert not undefined.any()
    assert result[:, :3] == pytest.approx(_evaluate(colour_text, symbols_rgb))
    assert result[:, 3] == pytest.approx(_evaluate(alpha_text, symbols))


def test_decal_is_undefined_exactly_where_the_tables_say():
    assert {f for f in BASE_FORMATS if FORMULAS["DECAL", f] is None} == {
        "ALPHA", "LUMINANCE", "LUMINANCE_ALPHA", "INTENSITY"}


def _combine_states():
    technique = get("blend-modes")
    return [s for s in technique.states() if s["view"] == "scene" and s["mode"] == "COMBINE"]


@pytest.mark.parametrize("state", _combine_states(),
                         ids=lambda s: f"{s['recipe']}-{s['rgb']}-{s['alpha']}-{s['operand']}-"
                                       f"{s['scale']}")
def test_the_shown_combine_formula_is_the_one_computed(state):
    stages = [unit for unit, _ in _scene_stages(state)]
    previous, primary, _, _ = _inputs()
    texels = [RNG.uniform(0, 1, (N, 4)) for _ in stages]
    colour = primary
    for index, unit in enumerate(stages):
        stage = unit.env
        result, _ = texenv.apply(stage, index, colour, primary, texels, ["RGBA"] * len(stages))
        colour_text, alpha_text = combine_formula(stage.combine) \
            if stage.mode == "COMBINE" else FORMULAS[stage.mode, "RGBA"]
        symbols = {"Cs": texels[index][:, :3], "As": texels[index][:, 3:],
                   "Cp": colour[:, :3], "Ap": colour[:, 3:], "Cf": primary[:, :3],
                   "Af": primary[:, 3:], "Cc": np.array(stage.color[:3]),
                   "Ac": np.array(stage.color[3:])}
        expected_rgb = _evaluate(colour_text, symbols)
        expected_alpha = _evaluate(alpha_text, symbols)
        assert result[:, :3] == pytest.approx(np.broadcast_to(expected_rgb, (N, 3)))
        assert result[:, 3] == pytest.approx(np.broadcast_to(expected_alpha, (N, 3))[:, 0]
                                             if np.ndim(expected_alpha) > 1 else expected_alpha)
        colour = result


def test_the_hud_names_the_formula_and_the_undefined_cells():
    technique = get("blend-modes")
    notes = technique.notes(technique.state({"mode": "BLEND", "format": "INTENSITY"}))
    assert notes == ["unit 0: C = Cp * (1 - Cs) + Cc * Cs,  A = Ap * (1 - As) + Ac * As",
                     *BLEND_NOTES]
    undefined = technique.notes(technique.state({"mode": "DECAL", "format": "ALPHA"}))
    assert "undefined" in undefined[0]
    recipe = technique.notes(technique.state({"mode": "COMBINE", "recipe": "lightmap-x2"}))
    assert recipe == ["unit 0: C = Cs,  A = As", "unit 1: C = (Cp * Cs) * 2,  A = Ap",
                      *BLEND_NOTES]


def _render(renderer, size=(240, 150), **overrides):
    technique = get("blend-modes")
    return renderer.render(technique.frame(technique.state(overrides), Inputs(size)), size)


MAGENTA, DARK_MAGENTA = (255, 0, 255), (64, 0, 64)


def test_undefined_results_are_drawn_as_stripes_not_guessed(renderer):
    picture = _render(renderer, mode="DECAL", format="LUMINANCE")[..., :3].reshape(-1, 3)
    stripes = (picture == MAGENTA).all(axis=1).sum() + (picture == DARK_MAGENTA).all(1).sum()
    assert stripes > 0.1 * len(picture)
    defined = _render(renderer, mode="DECAL", format="RGBA")[..., :3].reshape(-1, 3)
    assert not (defined == MAGENTA).all(axis=1).any()


def test_recipes_chain_two_units(renderer):
    lightmap = _render(renderer, mode="COMBINE", recipe="lightmap-x2").astype(int)
    replace = _render(renderer, mode="REPLACE", format="RGB").astype(int)
    assert not np.array_equal(lightmap, replace)
    technique = get("blend-modes")
    frame = technique.frame(technique.state({"mode": "COMBINE", "recipe": "dot3"}),
                            Inputs((64, 40)))
    assert all(len(draw.material.units) == 2 for draw in frame.draws if draw.material.blend)


def test_the_checkerboard_shows_where_the_result_alpha_is_below_one(renderer):
    """MODULATE of the decal: A = Ap * As, 0 in its cut-outs, so the opaque checkerboard
    drawn first shows through there; REPLACE of an RGB texture has A = Ap = 1 and hides it."""
    technique = get("blend-modes")
    frame = technique.frame(technique.state({}), Inputs((96, 60)))
    assert [draw.material.blend for _, draw in frame.drawing_order] == [False, True, True]
    see_through = _render(renderer, (96, 60))
    opaque = _render(renderer, (96, 60), mode="REPLACE", format="RGB")
    middle_of_the_quad = (30, 26)  # the decal's central cut-out
    squares = {(grey,) * 3 for grey in CHECKER_GREYS}
    assert tuple(see_through[middle_of_the_quad][:3]) in squares
    assert tuple(opaque[middle_of_the_quad][:3]) not in squares


WRONG_BLEND_FUNCS = {"premultiplied (ONE, ONE_MINUS_SRC_ALPHA)": (ONE, ONE_MINUS_SRC_ALPHA),
                     "no blending (ONE, ZERO)": (ONE, ZERO),
                     "additive (SRC_ALPHA, ONE)": (SRC_ALPHA, ONE)}


@pytest.mark.parametrize("model", ["conformance", "spec"])
def test_the_comparison_passes_the_blend_and_fails_every_wrong_blend_function(
        renderer, monkeypatch, model):
    technique = get("blend-modes")
    state = technique.canonical(technique.state({}))
    assert compare_case(renderer, technique, state, (96, 60), model=model).metrics.passed
    for name, wrong in WRONG_BLEND_FUNCS.items():
        monkeypatch.setattr(gpu_renderer, "BLEND_FUNC", wrong)
        case = compare_case(renderer, technique, state, (96, 60), model=model)
        assert not case.metrics.passed, name


def test_the_probe_tells_the_blend_over_the_checkerboard():
    """A pixel of the decal's cut-out under MODULATE: the story has the checkerboard's
    fragment, then the quad blended over it with A = 0, whose result (the checkerboard's
    grey) is the framebuffer's value."""
    from app.cpu.renderer import Device
    from app.probe import explain, trace_pixel

    technique = get("blend-modes")
    size, pixel = (96, 60), (30, 26)  # the decal's central cut-out: A = 0
    frame = technique.frame(technique.state({}), Inputs(size))
    recording, rgba8, _ = trace_pixel(frame, size, pixel, Device())
    steps, _, _ = explain(recording, frame, size, pixel)
    blends = [step for step in steps if "blended over" in step.title]
    assert len(blends) == 1 and blends[0].data["draw"] == 0
    result = np.floor(blends[0].data["result"] * 255 + 0.5)
    assert tuple(result) == rgba8 == tuple(np.floor(blends[0].data["destination"] * 255 + 0.5))
