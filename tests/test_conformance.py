"""The conformance model (app.core.conformance): its intervals hold the real GPU's picture, and
still fail a GPU picture drawn with each classic texturing bug. The bugs are injected into
the Frame the GPU draws (real sampling, real mipmaps); the interval is the one of the
correct Frame."""

import dataclasses
import json

import numpy as np
import pytest

from app.compare import hardware_mipmapped
from app.core import conformance
from app.core.conformance import SPEC_MINIMUM, Precision, verdict
from app.cpu.span import Span
from app.techniques import Inputs, get

from conftest import interval

SIZE = (64, 64)


def _unit_changed(frame, **changes):
    """The frame with every draw's first texture unit changed (sampler fields by name, or
    the unit's own fields)."""
    return dataclasses.replace(frame, draws=tuple(_draw_changed(draw, changes)
                                                  for draw in frame.draws))


def _draw_changed(draw, changes):
    if not draw.material.units:
        return draw
    unit = draw.material.units[0]
    sampler_fields = {f.name for f in dataclasses.fields(unit.sampler)}
    sampler = dataclasses.replace(unit.sampler, **{k: v for k, v in changes.items()
                                                   if k in sampler_fields})
    unit = dataclasses.replace(unit, sampler=sampler, **{k: v for k, v in changes.items()
                                                        if k not in sampler_fields})
    material = dataclasses.replace(draw.material, units=(unit,) + draw.material.units[1:])
    return dataclasses.replace(draw, material=material)


def _frame(technique, size=SIZE, **state):
    technique = get(technique)
    return technique.frame(technique.state(state), Inputs(size))


def _outside_share(renderer, frame, drawn, size=SIZE):
    read_back = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)}
    lo, hi, _ = interval(frame, size, SPEC_MINIMUM, read_back, renderer.max_anisotropy)
    return verdict(renderer.render(drawn, size), lo, hi)[1].mean()


def _half_texel(frame):
    width = frame.draws[0].material.units[0].texture.pixels.shape[1]
    return _unit_changed(frame, uv_transform=(1.0, 1.0, 0.5 / width, 0.0))


# The photo flat on the screen, repeated (coordinates -1.2 to 2.2), about three texels a
# pixel at this size: minified more, without mipmaps, any texel may be read.
PHOTO_SIZE = (192, 192)
PHOTO = dict(texture="image", filter="LINEAR", wrap="REPEAT", scale=2, env="MODULATE",
             view="texture-space")
GROUND = dict(scene="ground", filter="LINEAR_MIPMAP_NEAREST", anisotropy=1, lod_bias=0,
              mips="cpu")
BUGS = {
    "half-texel offset": ("magnification", dict(filter="LINEAR"), _half_texel),
    "v flipped": ("texture-mapping", PHOTO,
                  lambda f: _unit_changed(f, uv_transform=(2.0, -2.0, 0.0, 1.0))),
    "MIRRORED_REPEAT for REPEAT": ("texture-mapping", PHOTO,
                                   lambda f: _unit_changed(f, wrap_s="MIRRORED_REPEAT",
                                                           wrap_t="MIRRORED_REPEAT")),
    "a mip level too coarse": ("minification", GROUND, lambda f: _unit_changed(f, lod_bias=1.0)),
    "min and mag filters swapped": ("magnification", dict(filter="LINEAR"),
                                    lambda f: _unit_changed(f, mag_filter="NEAREST",
                                                            min_filter="LINEAR")),
    "BLEND's constant colour Cc dropped": (
        "blend-modes", dict(mode="BLEND", color="orange"),
        lambda f: _unit_changed(f, env=dataclasses.replace(
            f.draws[0].material.units[0].env, color=(0.0, 0.0, 0.0, 1.0)))),
}


@pytest.mark.parametrize("bug", list(BUGS))
def test_the_interval_holds_the_gpu_and_fails_the_bug(renderer, bug):
    technique, state, mutate = BUGS[bug]
    size = PHOTO_SIZE if state is PHOTO else SIZE
    frame = _frame(technique, size, **state)
    assert _outside_share(renderer, frame, frame, size) == 0.0
    assert _outside_share(renderer, frame, mutate(frame), size) > 0.01, bug


def test_spans_multiply_by_their_corners_and_never_narrow():
    a, b = Span(np.array([-1.0, 0.2]), np.array([2.0, 0.4])), Span(np.array([3.0, -1.0]),
                                                                 np.array([4.0, 1.0]))
    product = a * b
    assert np.allclose(product.lo, [-4.0, -0.4]) and np.allclose(product.hi, [8.0, 0.4])
    difference = 1.0 - a
    assert np.allclose(difference.lo, [-1.0, 0.6]) and np.allclose(difference.hi, [2.0, 0.8])
    clipped = np.clip(np.concatenate([a[:, None], b[:, None]], axis=1), 0.0, 1.0)
    assert clipped.lo.shape == (2, 2) and clipped.hi.max() == 1.0


def test_a_card_narrows_the_minimums_and_may_not_widen_them(tmp_path):
    card = conformance.card(dataclasses.replace(SPEC_MINIMUM, name="mydriver", subtexel_bits=8,
                                                derivatives=("coarse",)), measured=True)
    path = tmp_path / "mydriver.json"
    path.write_text(json.dumps(card))
    precision = conformance.load_profile(path)
    assert precision.subtexel_bits == 8 and precision.derivatives == ("coarse",)
    assert precision.name == "mydriver" and precision.lod_error == SPEC_MINIMUM.lod_error
    with pytest.raises(ValueError, match="subpixel_bits"):
        conformance.precision_from_card({"precision": {"subpixel_bits": 2}})
    with pytest.raises(ValueError, match="unknown precision parameter colour_bits"):
        conformance.precision_from_card({"precision": {"colour_bits": 8}})
    with pytest.raises(ValueError, match="no such driver card"):
        conformance.load_profile(tmp_path / "none.json")


@pytest.mark.parametrize("driver", ["llvmpipe", "softpipe"])
def test_each_shipped_card_loads_and_is_narrower(driver):
    precision = conformance.load_profile(driver)
    assert isinstance(precision, Precision) and precision.name == driver
    assert precision.subtexel_bits > SPEC_MINIMUM.subtexel_bits
    # the fingerprint's two rho answers (README, "The driver's fingerprint")
    assert precision.rho == {"llvmpipe": "exact", "softpipe": "any"}[driver]


def test_a_wider_rho_range_widens_the_interval(renderer):
    frame = _frame("minification", **GROUND)
    read_back = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)}
    exact = dataclasses.replace(SPEC_MINIMUM, rho="exact", derivatives=("coarse",))
    lo_any, hi_any, _ = interval(frame, SIZE, SPEC_MINIMUM, read_back)
    lo_exact, hi_exact, _ = interval(frame, SIZE, exact, read_back)
    assert (lo_any <= lo_exact).all() and (hi_any >= hi_exact).all()
    assert (hi_any.astype(int) - lo_any).sum() > (hi_exact.astype(int) - lo_exact).sum()


def test_compare_model_profile_narrows_with_this_driver_card(gl, renderer, capsys):
    from app.cli import main
    from app.compare import driver_name

    card = conformance.card_path(driver_name(renderer.gl.renderer))
    if not card.exists():  # docs/drivers/ ships llvmpipe's and softpipe's
        pytest.skip(f"no card {card.name} in docs/drivers/ for {renderer.gl.renderer} "
                    "(texlab fingerprint --json -o docs/drivers writes one)")
    for model in ("conformance", "profile"):
        assert main(["compare", "--technique", "magnification", "--set", "filter=LINEAR",
                     "--set", "zoom=4", "--size", "64x64", "--model", model, "--json"]) == 0
    spec_minimum, profile = (json.loads(part) for part in _json_documents(capsys))
    widths = [[case["metrics"]["mean_width_lsb"] for case in report["cases"]]
              for report in (spec_minimum, profile)]
    assert all(narrow < wide for wide, narrow in zip(*widths, strict=True))


def _json_documents(capsys):
    out = capsys.readouterr().out
    split = out.index("\n}\n") + 3
    return out[:split], out[split:]


def test_interval_metrics_give_each_channels_furthest_distance_outside():
    """compare's figures of an interval verdict: per channel the furthest a pixel lies
    outside its interval (0 where every pixel is inside), how many pixels do, and the mean
    width, each as its definition gives them over every pixel."""
    from app.compare import measure_interval
    from app.cpu.renderer import Reference
    from app.techniques.tolerances import Cap

    rng = np.random.default_rng(7)
    lo = rng.integers(0, 200, (20, 32, 4)).astype(np.uint8)
    hi = (lo + rng.integers(0, 40, lo.shape)).astype(np.uint8)
    reference = Reference(lo, np.zeros(lo.shape[:2], bool), lo, hi,
                          conformance.unconstrained_mask(lo, hi))
    cap = Cap(1.0, "any share: this test reads the distances")
    inside = measure_interval(lo, reference, cap)
    assert inside.passed and inside.max_lsb == (0, 0, 0, 0) and inside.pixels_over == 0
    gpu = np.clip(lo.astype(int) + rng.integers(-9, 50, lo.shape), 0, 255).astype(np.uint8)
    metrics = measure_interval(gpu, reference, cap)
    below, above = lo.astype(int) - gpu, gpu.astype(int) - hi
    distance = np.maximum(np.maximum(below, above), 0)
    assert metrics.max_lsb == tuple(distance.reshape(-1, 4).max(axis=0))
    assert metrics.pixels_over == int((distance.max(axis=-1) > 0).sum()) > 0
    assert not metrics.passed
    assert metrics.mean_width_lsb == pytest.approx((hi.astype(int) - lo).max(axis=-1).mean())
