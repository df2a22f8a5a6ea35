"""The reference sampler against values worked out by hand from GL 4.6 section 8.14."""

import numpy as np
import pytest
from reference_helpers import as_texels, footprint, texel_rows

from app.core.scene import ImageTexture, Sampler, TextureUnit, gl_rows
from app.cpu import sampling


@pytest.mark.parametrize("mode, expected", [
    ("REPEAT", [2, 3, 0, 1, 2, 3, 0, 1]),
    ("CLAMP_TO_EDGE", [0, 0, 0, 1, 2, 3, 3, 3]),
    ("CLAMP_TO_BORDER", [-1, -1, 0, 1, 2, 3, 4, 4]),
    # mirrored: ... 1 0 | 0 1 2 3 | 3 2 1 0 | 0 ...
    ("MIRRORED_REPEAT", [1, 0, 0, 1, 2, 3, 3, 2]),
])
def test_wrap_modes_on_a_four_texel_row(mode, expected):
    indices = np.array([-2, -1, 0, 1, 2, 3, 4, 5])
    assert sampling.wrap(indices, 4, mode).tolist() == expected


def test_mirrored_repeat_has_period_twice_the_size():
    indices = np.arange(-16, 16)
    wrapped = sampling.wrap(indices, 4, "MIRRORED_REPEAT")
    assert (wrapped[:8] == wrapped[8:16]).all() and (wrapped[:8] == wrapped[16:24]).all()
    assert wrapped[16:24].tolist() == [0, 1, 2, 3, 3, 2, 1, 0]


def _texels(rows_top_first):
    """A level of grey texels given top row first, as an image is written down."""
    return as_texels(texel_rows(_grey_image(rows_top_first)))


def _grey_image(rows_top_first):
    grey = np.array(rows_top_first, dtype=np.uint8)
    return np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=-1)


def test_texel_rows_put_the_bottom_of_the_picture_at_t_0():
    texels = texel_rows(_grey_image([[10, 20], [30, 40]]))  # 30 is the bottom-left texel
    assert texels[0, 0, 0] * 255 == pytest.approx(30)
    assert texels[1, 1, 0] * 255 == pytest.approx(20)
    levels = sampling.Levels([_grey_image([[10, 20], [30, 40]])])  # the sampler's rows too
    assert levels.texels[0].gather(np.array([0, 1]), np.array([0, 1]))[0].tolist() == [30, 20]


def test_nearest_picks_the_texel_containing_the_point():
    texels = _texels([[10, 20], [30, 40]])
    u = np.array([0.2, 1.7, 0.99, 1.01])
    v = np.array([0.2, 0.2, 1.5, 1.5])
    colour, ties = sampling.nearest(texels, u, v, Sampler(), np.zeros(4), np.zeros(4))
    assert np.round(colour[:, 0] * 255).tolist() == [30, 40, 10, 20]
    assert not ties.any()


def test_nearest_flags_a_sample_within_its_error_bound_of_a_texel_edge():
    texels = _texels([[10, 20], [30, 40]])
    _, ties = sampling.nearest(texels, np.array([1.0004, 1.2]), np.array([0.5, 0.5]), Sampler(),
                               np.full(2, 1e-3), np.full(2, 1e-3))
    assert ties.tolist() == [True, False]


def test_bilinear_weights_the_four_texels_around_the_point_minus_a_half():
    texels = _texels([[0, 100], [200, 40]])  # bottom row: 200, 40; top row: 0, 100
    # At (1, 1), the texture's centre, all four weigh 1/4.
    colour, _ = sampling.bilinear(texels, np.array([1.0]), np.array([1.0]),
                                  Sampler(wrap_s="CLAMP_TO_EDGE", wrap_t="CLAMP_TO_EDGE"),
                                  np.zeros(1), np.zeros(1))
    assert colour[0, 0] * 255 == pytest.approx((0 + 100 + 200 + 40) / 4)
    # At (0.75, 0.5): alpha = 0.25, beta = 0 -> 0.75 * 200 + 0.25 * 40 = 160.
    colour, _ = sampling.bilinear(texels, np.array([0.75]), np.array([0.5]),
                                  Sampler(wrap_s="CLAMP_TO_EDGE", wrap_t="CLAMP_TO_EDGE"),
                                  np.zeros(1), np.zeros(1))
    assert colour[0, 0] * 255 == pytest.approx(160)


def test_bilinear_at_a_texel_centre_is_that_texel():
    texels = _texels([[0, 100], [200, 40]])
    colour, _ = sampling.bilinear(texels, np.array([1.5]), np.array([1.5]), Sampler(),
                                  np.zeros(1), np.zeros(1))
    assert colour[0, 0] * 255 == pytest.approx(100)


def test_bilinear_repeat_blends_across_the_wrap():
    texels = _texels([[0, 100], [200, 40]])
    # u = 0: halfway between texel -1 (= texel 1 under REPEAT) and texel 0, bottom row.
    colour, _ = sampling.bilinear(texels, np.array([0.0]), np.array([0.5]), Sampler(),
                                  np.zeros(1), np.zeros(1))
    assert colour[0, 0] * 255 == pytest.approx((200 + 40) / 2)


def test_clamp_to_border_blends_towards_the_border_colour():
    texels = _texels([[0, 100], [200, 40]])
    border = (1.0, 0.0, 0.0, 1.0)
    sampler = Sampler(wrap_s="CLAMP_TO_BORDER", wrap_t="CLAMP_TO_BORDER", border_color=border)
    colour, _ = sampling.bilinear(texels, np.array([0.0]), np.array([0.5]), sampler,
                                  np.zeros(1), np.zeros(1))
    assert colour[0, :3] * 255 == pytest.approx([(255 + 200) / 2, 100, 100])
    colour, _ = sampling.nearest(texels, np.array([-0.1]), np.array([0.5]), sampler,
                                 np.zeros(1), np.zeros(1))
    assert colour[0].tolist() == list(border)


def test_level_of_detail_is_log2_of_the_longer_texel_footprint():
    sampler = Sampler()
    # d(s, t)/dx = (4/64, 0) and d/dy = (0, 1/64) on a 64 x 64 texture: rho = 4 texels.
    lod = sampling.level_of_detail(footprint([[0.5, 0.5]], [[4 / 64, 0.0]], [[0.0, 1 / 64]]),
                                   (64, 64), sampler)
    assert lod[0] == pytest.approx(2.0)
    # diagonal footprint: rho = sqrt(3^2 + 4^2) = 5 texels
    lod = sampling.level_of_detail(footprint([[0.5, 0.5]], [[3 / 64, 4 / 64]]), (64, 64),
                                   sampler)
    assert lod[0] == pytest.approx(np.log2(5.0))


def test_level_of_detail_adds_bias_then_clamps():
    along_x = footprint([[0.5, 0.5]], [[4 / 64, 0.0]])
    biased = sampling.level_of_detail(along_x, (64, 64), Sampler(lod_bias=-1.5))
    clamped = sampling.level_of_detail(along_x, (64, 64), Sampler(max_lod=1.0))
    assert biased[0] == pytest.approx(0.5) and clamped[0] == pytest.approx(1.0)


def test_magnification_filter_applies_where_lambda_is_at_most_zero():
    image = np.zeros((2, 2, 4), dtype=np.uint8)
    image[..., 3] = 255
    image[1, 0, :3] = 255  # bottom-left texel white
    sampler = Sampler(min_filter="NEAREST", mag_filter="LINEAR")
    st = np.array([[0.5, 0.25], [0.5, 0.25]])  # on the edge between two texels
    ddx = np.array([[0.1, 0.0], [2.0, 0.0]])  # magnified (0.2 texel/pixel), minified (4)
    colour, _ = sampling.sample_image(sampling.Levels([image]), sampler, footprint(st, ddx))
    assert colour[0, 0] == pytest.approx(0.5)  # LINEAR: half white
    assert colour[1, 0] in (0.0, 1.0)  # NEAREST: one texel or the other


def test_procedural_rings_are_continuous_across_the_repeat_seam():
    left = sampling.rings(np.array([[0.0, 0.3]]))
    right = sampling.rings(np.array([[1.0, 0.3]]))
    assert left == pytest.approx(right)


def test_gl_rows_puts_the_bottom_row_first_and_undoes_itself():
    picture = np.arange(2 * 3 * 4, dtype=np.uint8).reshape(2, 3, 4)  # row 0 on top
    rows = gl_rows(picture)
    assert rows[0].tolist() == picture[1].tolist() and rows.flags.c_contiguous
    assert np.array_equal(gl_rows(rows), picture)


def test_the_texture_store_builds_a_texture_s_levels_once_from_the_gpu_s_read_back():
    image = np.zeros((4, 4, 4), dtype=np.uint8)
    texture = ImageTexture(image, mipmaps="hardware")
    generated = [image, np.full((2, 2, 4), 7, np.uint8), np.full((1, 1, 4), 9, np.uint8)]
    store = sampling.TextureStore({texture.key: generated})
    assert texture not in store
    levels = store.levels(texture)
    assert texture in store and store.levels(texture) is levels  # built once
    assert levels.last == 2 and levels.texels[2].gather(np.array([0]), np.array([0]))[0] == 9
    store.receive({texture.key: [image]})  # a later read-back changes nothing already built
    assert store.levels(texture) is levels
    red = store.levels(texture, 1)
    assert red.channels == 1 and store.levels(texture, 1) is red and red.last == 2
    # no read-back: the box filter the GPU follows
    assert sampling.TextureStore().levels(texture).last == 2


def test_a_unit_samples_its_levels_from_base_to_max_level():
    image = np.zeros((4, 4, 4), dtype=np.uint8)
    texture = ImageTexture(image, mipmaps="hardware")
    unit = TextureUnit(texture, base_level=1, max_level=1)
    levels = sampling.TextureStore().unit_levels(unit)
    assert levels.size(0) == (2, 2) and levels.last == 0


def test_a_footprint_selects_its_samples_and_drops_derivatives_for_texel_selection():
    prints = footprint([[0.1, 0.2], [0.3, 0.4]], [[1.0, 0.0], [2.0, 0.0]])
    second = prints[np.array([False, True])]
    assert len(second) == 1 and second.st.tolist() == [[0.3, 0.4]]
    assert second.ddx.tolist() == [[2.0, 0.0]] and second.other_ddx is None
    coordinates = prints.coordinates()
    assert coordinates.ddx is None and coordinates.error is prints.error
