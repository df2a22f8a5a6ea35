"""Level selection, trilinear blending and the CPU mip chain, against hand-worked values;
and what llvmpipe's glGenerateMipmap does."""

import numpy as np
import pytest
from reference_helpers import footprint

from app.core.scene import ImageTexture, Sampler
from app.cpu import sampling
from app.cpu.sampling import LLVMPIPE, SPEC, Levels
from app.imaging.mipmap import box_chain, level_sizes, odd_taps, srgb_to_linear

GREYS = (10, 60, 110, 160, 210)  # levels 0..4 of a 16 x 16 texture, each one solid grey


def _solid_levels():
    return Levels([np.full((16 >> k, 16 >> k, 4), (g, g, g, 255), dtype=np.uint8)
                   for k, g in enumerate(GREYS)])


def _sample(min_filter, lod, model=SPEC, **sampler):
    """One sample per lambda: derivatives of 2^lambda texels per pixel on the base level."""
    lod = np.asarray(lod, dtype=np.float64)
    ddx = np.stack([2.0 ** lod / 16, np.zeros_like(lod)], axis=1)
    st = np.full((len(lod), 2), 0.3)
    colour, ties = sampling.sample_image(_solid_levels(), Sampler(min_filter, "LINEAR",
                                                                  **sampler),
                                         footprint(st, ddx), model)
    return np.round(colour[:, 0] * 255, 6), ties


def test_level_sizes_follow_floor_halving_to_one():
    assert level_sizes(5, 3) == [(5, 3), (2, 1), (1, 1)]
    assert len(level_sizes(256, 256)) == 9 and level_sizes(256, 1)[-1] == (1, 1)


def test_mipmap_nearest_takes_level_ceil_lambda_plus_half_minus_one():
    values, ties = _sample("NEAREST_MIPMAP_NEAREST", [0.2, 0.49, 0.51, 1.3, 1.6, 3.9, 7.0])
    assert values.tolist() == [10, 10, 60, 60, 110, 210, 210]  # level q = 4 above 3.5
    assert ties.tolist() == [False, True, True, False, False, False, False]  # near 0.5


def test_mipmap_linear_blends_the_two_nearest_levels():
    values, _ = _sample("LINEAR_MIPMAP_LINEAR", [0.25, 1.5, 3.75, 4.0, 6.0])
    assert values.tolist() == [10 + 0.25 * 50, 85, 160 + 0.75 * 50, 210, 210]


def test_the_llvmpipe_model_truncates_the_mip_weight_to_eight_bits():
    values, _ = _sample("LINEAR_MIPMAP_LINEAR", [1.0 + 1 / 3], LLVMPIPE,
                        wrap_s="REPEAT", wrap_t="REPEAT")
    # llvmpipe's lambda: 0.5 * fast_log2(rho^2); its weight floor(frac * 256) / 256.
    lam = 0.5 * sampling.fast_log2(np.array([(2.0 ** (1 + 1 / 3)) ** 2]))[0]
    weight = np.floor((lam - 1) * 256) / 256
    assert values[0] == np.floor(60 + 50 * weight + 0.5)


def test_lod_clamps_and_bias_apply_before_level_selection():
    biased, _ = _sample("NEAREST_MIPMAP_NEAREST", [1.0], lod_bias=1.0)
    clamped, _ = _sample("NEAREST_MIPMAP_NEAREST", [3.0], max_lod=1.0)
    raised, _ = _sample("NEAREST_MIPMAP_NEAREST", [0.1], min_lod=2.0)
    assert (biased[0], clamped[0], raised[0]) == (110, 60, 110)


def test_lambda_at_most_zero_magnifies_with_the_mag_filter():
    values, ties = _sample("NEAREST_MIPMAP_NEAREST", [-1.0, 0.0, 0.01, 0.2])
    assert values.tolist() == [10, 10, 10, 10]  # level 0 either way for solid levels
    assert ties.tolist() == [False, True, True, False]  # LINEAR vs NEAREST: a tie near 0


def test_a_mipmap_filter_without_levels_samples_an_incomplete_texture():
    levels = Levels([np.full((4, 4, 4), 200, dtype=np.uint8)])
    colour, _ = sampling.sample_image(levels, Sampler("LINEAR_MIPMAP_LINEAR", "LINEAR"),
                                      footprint(np.full((1, 2), 0.5), [[1.0, 0.0]]))
    assert colour[0].tolist() == [0.0, 0.0, 0.0, 1.0]


def test_fast_log2_is_exact_at_powers_of_two_and_close_between():
    x = 2.0 ** np.linspace(-3, 9, 1001)
    error = np.abs(sampling.fast_log2(x) - np.log2(x))
    assert error.max() < 0.087 and error[::250].max() == 0
    # llvmpipe takes it of rho squared and halves it: the error halves too.
    assert np.abs(0.5 * sampling.fast_log2(x * x) - np.log2(x)).max() < 0.0431


def test_box_chain_levels_are_exact_two_by_two_means():
    rng = np.random.default_rng(5)
    image = rng.integers(0, 256, (16, 8, 4)).astype(np.uint8)
    chain = box_chain(image)
    assert [level.shape[:2] for level in chain] == [(8, 4), (4, 2), (2, 1), (1, 1)]
    previous = image
    for level in chain:
        height, width = level.shape[:2]
        if previous.shape[1] == 1:
            means = previous.astype(float).reshape(height, 2, 1, 4).mean(axis=1)
        else:
            means = previous.astype(float).reshape(height, 2, width, 2, 4).mean(axis=(1, 3))
        assert np.array_equal(level, np.floor(means + 0.5).astype(np.uint8))
        previous = level


def test_odd_sizes_average_the_exact_area_each_texel_covers():
    taps, weights = odd_taps(5)
    assert taps.tolist() == [[0, 1, 2], [2, 3, 4]]
    assert weights == pytest.approx(np.array([[0.4, 0.4, 0.2], [0.2, 0.4, 0.4]]))
    row = np.array([[[0], [50], [100], [150], [200]]], dtype=np.uint8).repeat(4, axis=2)
    level = box_chain(np.repeat(row, 2, axis=0))[0]  # 5 x 2 -> 2 x 1
    assert level[0, :, 0].tolist() == [40, 160]  # (0 + 50 + 50) / 2.5, (50 + 150 + 200) / 2.5
    for taps_n in (3, 7, 37, 2047):
        assert odd_taps(taps_n)[1].sum(axis=1) == pytest.approx(1.0)


def test_srgb_chain_averages_in_linear_light():
    image = np.zeros((2, 2, 4), dtype=np.uint8)
    image[0, 0] = image[1, 1] = (255, 255, 255, 255)
    image[0, 1] = image[1, 0] = (0, 0, 0, 255)
    naive, srgb = box_chain(image)[0][0, 0], box_chain(image, srgb=True)[0][0, 0]
    assert naive[0] == 128  # half of the stored values
    assert srgb[0] == 188  # half the light: encode(0.5) = 187.5 -> 188, much brighter
    assert srgb[3] == 255
    rng = np.random.default_rng(2)
    picture = rng.integers(0, 256, (32, 32, 4)).astype(np.uint8)
    level = box_chain(picture, srgb=True)[1].astype(int)  # 8 x 8: 4 x 4 texels each
    linear = srgb_to_linear(picture[..., :3] / 255.0).reshape(8, 4, 8, 4, 3).mean(axis=(1, 3))
    exact = 255 * np.where(linear < 0.0031308, linear * 12.92,
                           1.055 * linear ** (1 / 2.4) - 0.055)
    assert np.abs(level[..., :3] - np.floor(exact + 0.5)).max() <= 1


def test_a_chain_texture_checks_its_level_sizes():
    image = np.zeros((8, 8, 4), dtype=np.uint8)
    ImageTexture(image, mipmaps="chain", levels=tuple(box_chain(image)))
    with pytest.raises(ValueError, match="levels must be"):
        ImageTexture(image, mipmaps="chain", levels=tuple(box_chain(image))[:-1])


def test_hardware_levels_are_a_box_filter_of_the_level_above_within_one_step(renderer):
    rng = np.random.default_rng(9)
    for shape in ((64, 64), (16, 64), (1, 32)):
        image = rng.integers(0, 256, (*shape, 4)).astype(np.uint8)
        levels = renderer.texture_levels(ImageTexture(image, mipmaps="hardware"))
        assert [level.shape[:2][::-1] for level in levels] == level_sizes(shape[1], shape[0])
        for above, level in zip(levels, levels[1:], strict=False):
            box = box_chain(above)[0].astype(int)
            assert np.abs(box - level.astype(int)).max() <= 1


def test_llvmpipe_generates_levels_with_two_rounded_eight_bit_lerps(renderer):
    """The finding behind that 1 step: each level is the bilinear sample at the centre of
    four texels, with llvmpipe's 8-bit lerps (weight 128/256, rounded) along rows first."""
    if "llvmpipe" not in renderer.gl.renderer:
        pytest.skip(f"a measurement of llvmpipe, not of {renderer.gl.renderer}")
    image = np.random.default_rng(4).integers(0, 256, (64, 64, 4)).astype(np.uint8)
    levels = renderer.texture_levels(ImageTexture(image, mipmaps="hardware"))
    lerp = lambda a, b: np.floor(a + (b - a) * 128 / 256 + 0.5)  # noqa: E731
    for above, level in zip(levels, levels[1:], strict=False):
        q = above.astype(float).reshape(level.shape[0], 2, level.shape[1], 2, 4)
        rows = lerp(lerp(q[:, 0, :, 0], q[:, 0, :, 1]), lerp(q[:, 1, :, 0], q[:, 1, :, 1]))
        assert np.array_equal(rows, level)


def test_a_cpu_chain_uploads_level_for_level(renderer):
    image = np.random.default_rng(6).integers(0, 256, (32, 32, 4)).astype(np.uint8)
    texture = ImageTexture(image, mipmaps="chain", levels=tuple(box_chain(image)))
    read = renderer.texture_levels(texture)
    assert np.array_equal(read[0], image)
    assert all(np.array_equal(a, b) for a, b in zip(read[1:], texture.levels, strict=True))
