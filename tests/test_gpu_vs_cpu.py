"""The GPU (moderngl) against the CPU reference, pixel by pixel: inside the conformance
model's intervals on any driver, and within declared tolerances of llvmpipe's exact arithmetic
on llvmpipe. A failing case writes gpu.png, cpu.png (lo.png, hi.png), diff.png and
metrics.json under test-artifacts/."""

import os

import numpy as np
import pytest

from app.compare import compare_case, tolerance_for
from app.core.conformance import verdict
from app.core.scene import (
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Mesh,
    ProceduralTexture,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.cpu.renderer import render as reference
from app.techniques import TECHNIQUES
from app.techniques.base import state_label

from conftest import ARTIFACTS, interval

SIZE = (128, 128)
GRID = [(technique, state, model) for technique in TECHNIQUES for state in technique.states()
        for model in technique.grid_models]
# softpipe draws about half as fast as llvmpipe: there the grid checks, per technique, the
# default state and every state that differs from it in one option (so every value of every
# option, each against the default of the rest), unless TEXLAB_GRID=full asks for all.
FULL_GRID = os.environ.get("TEXLAB_GRID") == "full"
# Bump mapping's perturbed normals have no interval: under the conformance model most of its
# 763 states get the spec model's loose statistical check, which on llvmpipe the exact
# llvmpipe model (far tighter) supersedes; elsewhere the conformance model runs.
LLVMPIPE_MODEL_SUPERSEDES = {"bump-mapping"}
# States a driver draws outside the specification, which the conformance model rightly fails:
# expected failures (strict, so a fixed driver shows), each pinned with its evidence elsewhere.
DRIVER_BUGS = {
    ("softpipe", "minification", "tunnel_linear_1_0_hardware_image"):
        "softpipe's texel cache reads one texel of a LINEAR footprint from a colliding tile "
        "(tests/test_softpipe_texel_cache.py)",
}


STATES = {technique.name: [state for t, state, model in GRID
                           if t is technique and model == "conformance"]
          for technique in TECHNIQUES}


def one_factor_states(technique) -> list[dict]:
    """The default state and those one option away from it, plus, for an option value that
    only appears with others changed too (an option that matters only with another), the
    first state that has it: every value of every option, each at least once."""
    states = STATES[technique.name] or list(technique.states())
    default = technique.canonical(technique.state({}))
    chosen = [state for state in states
              if sum(state[name] != default[name] for name in default) <= 1]
    for option in technique.options:
        for value in option.values:
            if not any(state[option.name] == value for state in chosen):
                chosen.append(next(state for state in states if state[option.name] == value))
    return chosen


ONE_FACTOR = {technique.name: {state_label(s) for s in one_factor_states(technique)}
              for technique in TECHNIQUES}


@pytest.mark.parametrize("technique, state, model", GRID,
                         ids=[f"{t.name}-{state_label(s)}-{m}" for t, s, m in GRID])
def test_every_state_is_within_its_tolerance(request, renderer, technique, state, model):
    reason = technique.unavailable(state, renderer.features)
    if reason:
        pytest.skip(f"this driver cannot draw it: {reason}")
    if model == "llvmpipe" and not renderer.gl.renderer.startswith("llvmpipe"):
        pytest.skip(f"llvmpipe's exact arithmetic; the driver is {renderer.gl.renderer}")
    if (model == "conformance" and technique.name in LLVMPIPE_MODEL_SUPERSEDES
            and renderer.gl.renderer.startswith("llvmpipe")):
        pytest.skip("on llvmpipe the exact llvmpipe model checks this technique")
    if (renderer.gl.renderer.startswith("softpipe") and not FULL_GRID
            and state_label(state) not in ONE_FACTOR[technique.name]):
        pytest.skip("softpipe checks the one-factor states (TEXLAB_GRID=full: all)")
    bug = DRIVER_BUGS.get((renderer.gl.renderer.split()[0], technique.name, state_label(state)))
    if bug and model == "conformance":
        request.applymarker(pytest.mark.xfail(reason=bug, strict=True))
    case = compare_case(renderer, technique, state, SIZE, model=model)
    if not case.metrics.passed:
        folder = ARTIFACTS / "gpu_vs_cpu" / technique.name / model / case.label
        case.write(folder)
        pytest.fail(f"{case.metrics} (tolerance {case.tolerance}); pictures in {folder}")


def test_the_grid_covers_every_value_of_every_option():
    for technique in TECHNIQUES:
        states = STATES[technique.name]
        for option in technique.options:
            seen = {state[option.name] for state in states}
            assert seen == set(option.values), option.name


def test_the_one_factor_states_cover_every_value_and_are_few():
    for technique in TECHNIQUES:
        states = one_factor_states(technique)
        for option in technique.options:
            assert {state[option.name] for state in states} == set(option.values)
        assert len(states) <= 1 + sum(len(option.values) for option in technique.options)


def test_nearest_states_are_held_to_zero_steps():
    technique = TECHNIQUES[0]
    state = technique.state({"filter": "NEAREST"})
    assert tolerance_for(technique.name, state).max_lsb == 0


def test_the_grid_and_compare_default_to_the_conformance_model():
    assert all("conformance" in technique.grid_models for technique in TECHNIQUES)
    assert compare_case.__defaults__[-1] == "conformance"


def _flat_triangles(points, colours, size):
    camera = Camera(eye=(0, 0, 1), target=(0, 0, 0), ortho=(0, size[0], 0, size[1]),
                    near=0.1, far=10)
    draws = tuple(Draw(Mesh.build([(x, y, 0) for x, y in tri], [(0, 1, 2)],
                                  np.zeros((3, 2)), colors=np.tile(colour, (3, 1))))
                  for tri, colour in zip(points, colours, strict=True))
    return Frame(camera, draws, clear_color=(0, 0, 0, 1))


def _llvmpipe_only(renderer):
    if not renderer.gl.renderer.startswith("llvmpipe"):
        pytest.skip(f"pins llvmpipe's own fill rule and arithmetic; the driver is "
                    f"{renderer.gl.renderer} (the conformance tests hold everywhere)")


def test_fill_rule_matches_the_gpu_on_edges_through_pixel_centres(renderer):
    _llvmpipe_only(renderer)
    size = (16, 16)
    frame = _flat_triangles(
        [[(2.5, 2.5), (12.5, 2.5), (2.5, 12.5)], [(12.5, 2.5), (12.5, 12.5), (2.5, 12.5)],
         [(1.5, 13.5), (7.5, 13.5), (7.5, 15.5)]],
        [(1, 0, 0, 1), (0, 1, 0, 1), (0, 0, 1, 1)], size)
    gpu = renderer.render(frame, size)
    cpu = reference(frame, size)
    assert not cpu.ties.any()
    assert (gpu == cpu.image).all()


def test_a_shared_edge_through_pixel_centres_may_go_either_way_but_not_both(renderer):
    """Under the conformance model the pixels on the shared diagonal may show either
    triangle's colour (never the background, since both triangles are certain elsewhere the
    interval still holds the GPU), and the GPU's picture lies in the intervals."""
    size = (16, 16)
    frame = _flat_triangles(
        [[(2.5, 2.5), (12.5, 2.5), (2.5, 12.5)], [(12.5, 2.5), (12.5, 12.5), (2.5, 12.5)]],
        [(1, 0, 0, 1), (0, 1, 0, 1)], size)
    lo, hi, _ = interval(frame, size)
    assert verdict(renderer.render(frame, size), lo, hi)[0]
    # centres (12.5 - k, 2.5 + k) on the diagonal: window pixel (12 - k, 2 + k), image row
    # 15 - (2 + k) (row 0 on top)
    diagonal = [(15 - (2 + k), 12 - k) for k in range(1, 10)]
    for row, column in diagonal:
        assert lo[row, column, 0] == 0 and hi[row, column, 0] == 255, (row, column)
        assert lo[row, column, 1] == 0 and hi[row, column, 1] == 255


def _random_frames(count=40):
    """Arbitrary triangles, cameras, filters and wraps (seeded), and which filter to count
    each under (the procedural texture is continuous: LINEAR)."""
    rng = np.random.default_rng(20261213)
    image = rng.integers(0, 256, (16, 16, 4)).astype(np.uint8)
    textures = [ImageTexture(image), ProceduralTexture("rings")]
    for trial in range(count):
        positions = rng.uniform(-1.5, 1.5, (12, 3))
        mesh = Mesh.build(positions, np.arange(12).reshape(4, 3),
                          rng.uniform(-1, 2, (12, 2)), colors=rng.uniform(0, 1, (12, 4)))
        filter_ = ("NEAREST", "LINEAR")[trial % 2]
        wrap = ("REPEAT", "MIRRORED_REPEAT", "CLAMP_TO_EDGE", "CLAMP_TO_BORDER")[trial % 4]
        unit = TextureUnit(textures[trial % 5 == 4], Sampler(filter_, filter_, wrap, wrap,
                                                             border_color=(0.2, 0.4, 0.6, 0.8)),
                           TexEnvStage(("MODULATE", "REPLACE")[trial % 3 == 0]))
        material = Material((unit,), interpolation=("perspective", "affine")[trial % 7 == 3])
        eye = tuple(rng.uniform(-1, 1, 3) + (0, 0, 3.5))
        frame = Frame(Camera(eye=eye), (Draw(mesh, material),), clear_color=(0, 0, 0, 1))
        yield frame, "LINEAR" if isinstance(unit.texture, ProceduralTexture) else filter_


def test_random_triangles_agree_outside_ties(renderer):
    """Nearest exactly, bilinear within one step, on every pixel that is not a tie."""
    _llvmpipe_only(renderer)
    worst = {"NEAREST": 0, "LINEAR": 0}
    for frame, key in _random_frames():
        gpu, cpu = renderer.render(frame, (64, 64)), reference(frame, (64, 64))
        error = np.abs(gpu.astype(int) - cpu.image.astype(int)).max(axis=2)[~cpu.ties]
        worst[key] = max(worst[key], int(error.max()))
        assert cpu.ties.mean() < 0.05
    assert worst == {"NEAREST": 0, "LINEAR": worst["LINEAR"]} and worst["LINEAR"] <= 1


def test_random_triangles_lie_in_their_intervals(renderer):
    """The same frames on any driver: every pixel inside the conformance interval."""
    for frame, _ in _random_frames():
        lo, hi, _ = interval(frame, (64, 64), max_anisotropy=renderer.max_anisotropy)
        passed, outside = verdict(renderer.render(frame, (64, 64)), lo, hi)
        assert passed, f"{int(outside.sum())} pixels outside"
