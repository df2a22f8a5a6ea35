"""The conformance reference's shortcuts (what makes the window's reference view fit its
150 ms, issue 13) give the intervals the long way gives, bit for bit: the float64 texel
planes kept with a level, the bilinear range's 3 x 3 points found as three columns by three
rows (its floats to the last bits: a point on a texel centre line is worked out in one cell,
where the long way also took it in the other), the levels a *_MIPMAP_LINEAR lambda range
reaches kept side by side for its two ends and the whole levels between, and the early depth
test on ranges. The long ways are written out here as they were; and the reference view's
Budget, which draws a technique's next update on fewer pixels where one took too long."""

from __future__ import annotations

import numpy as np
import pytest

from app.core.conformance import SPEC_MINIMUM
from app.core.scene import Sampler
from app.cpu import intervals
from app.cpu import renderer as cpu
from app.cpu.sampling import Texels, _bilinear_corners
from app.cpu.span import Span
from app.techniques import Inputs, get
from app.ui.reference_view import HEADROOM, Budget

WRAPS = ("REPEAT", "CLAMP_TO_EDGE", "CLAMP_TO_BORDER", "MIRRORED_REPEAT")


def _texels(width=8, height=6, stored=4, seed=0):
    rows = np.random.default_rng(seed).integers(0, 256, (height, width, stored), np.uint8)
    return Texels(rows)


def _sampler(wrap_s, wrap_t="REPEAT"):
    return Sampler(wrap_s=wrap_s, wrap_t=wrap_t, border_color=(0.25, 0.5, 0.75, 1.0))


# -- float64 planes, made once per level ----------------------------------------------------

@pytest.mark.parametrize("border", [None, (0.25, 0.5, 0.75, 1.0)])
def test_gather64_is_gather_in_float64_and_the_planes_are_made_once(border):
    texels = _texels()
    rng = np.random.default_rng(1)
    low = -1 if border else 0
    i, j = rng.integers(low, 8 - low, 500), rng.integers(low, 6 - low, 500)
    if border is None:
        i, j = np.clip(i, 0, 7), np.clip(j, 0, 5)
    wide = texels.gather64(i, j, border)
    assert wide.dtype == np.float64
    assert np.array_equal(wide, texels.gather(i, j, border).astype(np.float64))
    planes = texels._planes64
    texels.gather64(i, j, border)
    assert texels._planes64 is planes  # kept with the level
    red = texels.first_channels(1)  # a copy that reads one channel shares the planes
    assert np.array_equal(red.gather64(i, j, border), red.gather(i, j, border))
    assert red._planes64 is planes


# -- the bilinear range -----------------------------------------------------------------------

def _bilinear_range_long_way(texels, u, v, slack_u, slack_v, sampler):
    """app.cpu.intervals._bilinear_range as it was: the 3 x 3 points as one array of 9N
    points, each through _bilinear_corners (float32 texels, made float64)."""
    corners, alpha, beta = _bilinear_corners(texels, u, v, sampler)
    t00, t10, t01, t11 = (c.astype(np.float64) for c in corners)
    values = []
    for a in (np.clip(alpha - slack_u, 0, 1), np.clip(alpha + slack_u, 0, 1)):
        bottom, top = t00 + (t10 - t00) * a, t01 + (t11 - t01) * a
        for b in (np.clip(beta - slack_v, 0, 1), np.clip(beta + slack_v, 0, 1)):
            values.append(bottom + (top - bottom) * b)
    lo, hi = np.minimum.reduce(values), np.maximum.reduce(values)
    crossing = np.flatnonzero((alpha < slack_u) | (alpha + slack_u > 1)
                              | (beta < slack_v) | (beta + slack_v > 1))
    if len(crossing):
        cu, cv = u[crossing], v[crossing]
        su, sv = slack_u[crossing], slack_v[crossing]
        knot_u = np.clip(np.round(cu - 0.5) + 0.5 - cu, -su, su)
        knot_v = np.clip(np.round(cv - 0.5) + 0.5 - cv, -sv, sv)
        points_u = np.concatenate([cu + d for d in (-su, knot_u, su) for _ in range(3)])
        points_v = np.concatenate([cv + d for _ in range(3) for d in (-sv, knot_v, sv)])
        corners, alpha9, beta9 = _bilinear_corners(texels, points_u, points_v, sampler)
        t00, t10, t01, t11 = (c.astype(np.float64) for c in corners)
        bottom, top = t00 + (t10 - t00) * alpha9, t01 + (t11 - t01) * alpha9
        sampled = (bottom + (top - bottom) * beta9).reshape(texels.channels, 9, len(crossing))
        lo[:, crossing] = np.minimum(lo[:, crossing], sampled.min(axis=1))
        hi[:, crossing] = np.maximum(hi[:, crossing], sampled.max(axis=1))
    return lo, hi


def _assert_same_hull(lo, hi, long_lo, long_hi):
    """The long way's hull, but for the last bits: the long way also takes a crossing box's
    corners clamped to the centre cell, which are points of its 3 x 3 on a texel centre line
    worked out in the cell on the line's other side (the same value, rounded apart). Never
    wider, and every channel within 1e-9 of a level's 0..255."""
    assert np.all(lo >= long_lo) and np.all(hi <= long_hi)
    assert np.allclose(lo, long_lo, rtol=0, atol=1e-9)
    assert np.allclose(hi, long_hi, rtol=0, atol=1e-9)


@pytest.mark.parametrize("wrap", WRAPS)
@pytest.mark.parametrize("size", [(8, 6), (16, 16)])
def test_the_bilinear_range_is_the_long_ways(wrap, size):
    texels = _texels(*size, stored=3, seed=2)
    rng = np.random.default_rng(3)
    count = 4000
    u = rng.uniform(-1.5, size[0] + 1.5, count)
    v = rng.uniform(-1.5, size[1] + 1.5, count)
    u[:200] = np.round(u[:200]) + 0.5  # on texel centres
    slack_u, slack_v = rng.uniform(0, 0.5, count), rng.uniform(0, 0.5, count)
    slack_v[::7] = 1e-6
    sampler = _sampler(wrap, "CLAMP_TO_EDGE" if wrap == "REPEAT" else wrap)
    lo, hi = intervals._bilinear_range(texels, u, v, slack_u, slack_v, sampler)
    long_lo, long_hi = _bilinear_range_long_way(texels, u, v, slack_u, slack_v, sampler)
    _assert_same_hull(lo, hi, long_lo, long_hi)


def test_points_whose_cells_differ_between_boxes_take_each_its_own_cell(monkeypatch):
    """A box whose edge lies exactly on a texel centre (u + su - 1/2 whole: no knot inside,
    but that column's cell is the next one) among boxes whose columns stay in one cell: the
    points of one column then come from different cells box by box, and still match the
    long way bit for bit."""
    texels = _texels(8, 6, stored=3, seed=4)
    rng = np.random.default_rng(5)
    count = 400
    u, v = rng.uniform(1, 7, count), rng.uniform(1, 5, count)
    slack_u, slack_v = rng.uniform(0, 0.05, count), rng.uniform(0.2, 0.45, count)
    u[::3] = np.floor(u[::3]) + 0.25  # with slack_u 1/4: the right edge on a texel centre
    slack_u[::3] = 0.25
    picked = []
    original = intervals._pick
    monkeypatch.setattr(intervals, "_pick", lambda step, planes, offset: (
        picked.append(isinstance(step, np.ndarray)), original(step, planes, offset))[1])
    sampler = _sampler("REPEAT", "CLAMP_TO_EDGE")
    lo, hi = intervals._bilinear_range(texels, u, v, slack_u, slack_v, sampler)
    long_lo, long_hi = _bilinear_range_long_way(texels, u, v, slack_u, slack_v, sampler)
    _assert_same_hull(lo, hi, long_lo, long_hi)
    assert any(picked) and not all(picked)  # some columns mixed their cells, most did not


# -- constant channels (an opaque texture's alpha) ----------------------------------------

def _filter_both_ways(texels, name, sampler, monkeypatch, count=3000, seed=5):
    """_filter_span with its constant-channel shortcut and without it (every channel
    filtered), on coordinates that include blurred ones (slack over half a texel)."""
    from app.core.conformance import SPEC_MINIMUM
    from app.cpu.sampling import Footprint, Levels

    rng = np.random.default_rng(seed)
    levels = Levels([])
    levels.texels, levels.mipmap_complete, levels.base_defined = [texels], True, True
    st = rng.uniform(-0.2, 1.2, (count, 2))
    error = rng.uniform(0, 0.4, (count, 2)) / np.array([texels.width, texels.height])
    error[::11] *= 8.0  # blurred: the block range
    error[::97] *= 40.0  # past BLOCK_REACH: the whole level's extremes
    footprint = Footprint.at(st, error)
    short = intervals._filter_span(levels, 0, name, sampler, footprint, SPEC_MINIMUM)
    monkeypatch.setattr(intervals, "_constant_tail",
                        lambda texels, border: (texels.channels, np.zeros(0)))
    long = intervals._filter_span(levels, 0, name, sampler, footprint, SPEC_MINIMUM)
    monkeypatch.undo()
    return short, long


@pytest.mark.parametrize("name", ["NEAREST", "LINEAR"])
@pytest.mark.parametrize("wrap", WRAPS)
def test_a_constant_alpha_is_not_filtered_and_the_ranges_are_the_long_ways(name, wrap,
                                                                           monkeypatch):
    rows = np.random.default_rng(6).integers(0, 256, (6, 8, 4), np.uint8)
    rows[..., 3] = 255  # opaque
    texels = Texels(rows)
    sampler = _sampler(wrap, wrap)
    varying, _ = intervals._constant_tail(texels, intervals._border(sampler))
    # the border's alpha (1.0) is the texels' too, so even CLAMP_TO_BORDER leaves it constant
    assert varying == 3
    short, long = _filter_both_ways(texels, name, sampler, monkeypatch)
    assert np.array_equal(short.lo, long.lo) and np.array_equal(short.hi, long.hi)


def test_a_channel_is_constant_only_where_the_border_it_reaches_is_that_value_too():
    rows = np.random.default_rng(7).integers(0, 256, (4, 4, 4), np.uint8)
    rows[..., 2:] = 255  # blue and alpha
    texels = Texels(rows)
    assert intervals._constant_tail(texels, None)[0] == 2
    assert intervals._constant_tail(texels, (0.1, 0.2, 1.0, 1.0))[0] == 2
    assert intervals._constant_tail(texels, (0.1, 0.2, 0.5, 1.0))[0] == 3  # blue reaches 127
    assert intervals._constant_tail(texels, (0.1, 0.2, 1.0, 0.0))[0] == 4  # alpha reaches 0
    rows[0, 0, 3] = 254
    assert intervals._constant_tail(Texels(rows), None)[0] == 4  # one texel not opaque


@pytest.mark.parametrize("name", ["NEAREST", "LINEAR"])
def test_a_level_of_one_colour_is_its_colour_and_the_long_ways(name, monkeypatch):
    texels = Texels(np.full((4, 4, 4), (10, 20, 30, 255), np.uint8))
    assert intervals._constant_tail(texels, None)[0] == 0
    short, long = _filter_both_ways(texels, name, _sampler("REPEAT"), monkeypatch)
    assert np.array_equal(short.lo, long.lo) and np.array_equal(short.hi, long.hi)


def test_a_reading_of_fewer_channels_is_kept_with_its_level_and_gathers_unstrided():
    texels = _texels()
    reading = intervals._reading(texels, 3)
    assert intervals._reading(texels, 3) is reading and intervals._reading(texels, 4) is texels
    i, j = np.arange(8) % 8, np.arange(8) % 6
    three = reading.gather64(i, j)
    assert np.array_equal(three, texels.gather64(i, j)[:3])
    assert three.flags["F_CONTIGUOUS"]  # rows of three: channel planes without gaps


# -- no lambda where it changes nothing ------------------------------------------------------

@pytest.mark.parametrize("name", ["NEAREST", "LINEAR"])
def test_a_sampler_without_mipmaps_and_one_filter_reads_the_same_without_lambda(name):
    from app.core.conformance import SPEC_MINIMUM
    from app.cpu.sampling import Footprint, Levels

    rng = np.random.default_rng(8)
    count = 4000
    levels = Levels([rng.integers(0, 256, (16, 16, 4), np.uint8)])
    sampler = Sampler(min_filter=name, mag_filter=name)
    st = rng.uniform(0, 1, (count, 2))
    # derivatives from far below a texel per pixel to far above: magnified, minified, both
    scale = 10.0 ** rng.uniform(-3, 0, (count, 1)) / 16.0
    ddx, ddy = rng.normal(0, 1, (count, 2)) * scale, rng.normal(0, 1, (count, 2)) * scale
    footprint = Footprint(st, ddx, ddy, np.full((count, 2), 1e-4), ddx * 1.1, ddy * 0.9)
    assert not intervals.needs_lod(sampler, footprint)
    lod = intervals.lod_bounds(footprint, (16, 16), sampler, SPEC_MINIMUM)
    assert (lod.lo <= 0).any() and (lod.hi > 0).any() and ((lod.lo <= 0) & (lod.hi > 0)).any()
    with_lod = intervals.sample_span(levels, sampler, footprint, lod, SPEC_MINIMUM)
    without = intervals.sample_span(levels, sampler, footprint, None, SPEC_MINIMUM)
    assert np.array_equal(with_lod.lo, without.lo) and np.array_equal(with_lod.hi, without.hi)


def test_lambda_is_needed_with_mipmaps_two_filters_or_a_derivative_not_finite():
    from app.cpu.sampling import Footprint

    finite = Footprint(np.zeros((2, 2)), np.ones((2, 2)), np.ones((2, 2)), np.zeros((2, 2)),
                       np.ones((2, 2)), np.ones((2, 2)))
    assert intervals.needs_lod(Sampler(min_filter="NEAREST_MIPMAP_NEAREST",
                                       mag_filter="NEAREST"), finite)
    assert intervals.needs_lod(Sampler(min_filter="LINEAR", mag_filter="NEAREST"), finite)
    assert not intervals.needs_lod(Sampler(min_filter="LINEAR", mag_filter="LINEAR"), finite)
    broken = Footprint(finite.st, np.array([[1.0, np.nan], [1, 1]]), finite.ddy, finite.error,
                       finite.other_ddx, finite.other_ddy)
    assert intervals.needs_lod(Sampler(min_filter="LINEAR", mag_filter="LINEAR"), broken)


@pytest.mark.parametrize("name", ["blend-modes", "seams", "magnification"])
def test_skipping_lambda_changes_no_interval_of_a_frame(name, monkeypatch):
    technique = get(name)
    size = (64, 40)
    device = cpu.Device(precision=SPEC_MINIMUM)
    for state in [technique.state()] + technique.showcase_states()[:3]:
        frame = technique.frame(state, Inputs(size, 0.0, None))
        short = cpu.render(frame, size, device)
        with monkeypatch.context() as patch:
            patch.setattr(intervals, "needs_lod", lambda sampler, footprint: True)
            long = cpu.render(frame, size, device)
        assert np.array_equal(short.lo, long.lo) and np.array_equal(short.hi, long.hi)


# -- *_MIPMAP_LINEAR: the ends of the lambda range --------------------------------------------

def _ends_long_way(lam, q, levels_reached):
    """Each end's blend as it was once summed: every level the sample's range reaches
    added with its weight, 0 but for the floor and the ceiling level."""
    base = np.floor(lam).astype(int)[:, None]
    fraction = np.where(base[:, 0] >= q, 0.0, lam - base[:, 0])[:, None]
    channels = levels_reached[0][2].lo.shape[1]
    lo, hi = np.zeros((len(lam), channels)), np.zeros((len(lam), channels))
    for level, index, texel in levels_reached:
        weight = np.where(base[index] == level, 1.0 - fraction[index], 0.0) + \
            np.where(base[index] + 1 == level, fraction[index], 0.0)
        lo[index] += weight * texel.lo
        hi[index] += weight * texel.hi
    return lo, hi


def test_each_end_of_the_lambda_range_sums_its_two_levels_as_the_long_way():
    """The levels a sample reaches kept side by side (_Reached): each end's blend and the
    knots between are what adding every level with its weight, and the hull of the whole
    levels inside (a, b) one by one, give."""
    rng = np.random.default_rng(4)
    count, channels, q = 3000, 4, 5
    a = rng.uniform(0, q, count)
    a[:100] = np.round(a[:100])  # whole levels, the last one included
    b = np.clip(a + rng.uniform(0, 2.5, count), 0, q)  # the other end, as _minify_span
    b[100:150] = a[100:150]  # a range of one lambda
    first = np.floor(a).astype(int)
    last = np.minimum(np.floor(b).astype(int) + 1, q)
    reached, levels_reached = intervals._Reached(first, last, channels), []
    for level in range(q + 1):
        index = np.flatnonzero((first <= level) & (level <= last))
        low = rng.uniform(0, 1, (len(index), channels))
        texel = Span(low, low + rng.uniform(0, 0.1, low.shape))
        reached.put(level, index, texel)
        levels_reached.append((level, index, texel))
    for end in (a, b):
        blend = reached.blend(end, q)
        long_lo, long_hi = _ends_long_way(end, q, levels_reached)
        assert np.array_equal(blend.lo, long_lo) and np.array_equal(blend.hi, long_hi)
    knots = reached.knots(a, b)
    long_lo, long_hi = np.full((count, channels), np.inf), np.full((count, channels), -np.inf)
    for level, index, texel in levels_reached:
        inner = (a[index] < level) & (level < b[index])
        long_lo[index[inner]] = np.minimum(long_lo[index[inner]], texel.lo[inner])
        long_hi[index[inner]] = np.maximum(long_hi[index[inner]], texel.hi[inner])
    assert np.array_equal(knots.lo, long_lo) and np.array_equal(knots.hi, long_hi)
    assert np.isfinite(knots.lo).any() and not np.isfinite(knots.lo).all()


# -- the early depth test on ranges -----------------------------------------------------------

def _both_ways(frame, size, monkeypatch):
    """The intervals of `frame` with the early depth test and without it (nothing hidden),
    and how many fragments it hid."""
    device = cpu.Device(precision=SPEC_MINIMUM)
    culled = []
    hidden = cpu._hidden_fragments

    def counted(*args):
        result = hidden(*args)
        culled.append(sum(int(mask.sum()) for mask in result.unseen.values()))
        return result

    def nothing_hidden(*args):
        result = hidden(*args)
        return cpu._Hidden(result.fragments, {index: np.zeros(len(mask), dtype=bool)
                                              for index, mask in result.unseen.items()})

    monkeypatch.setattr(cpu, "_hidden_fragments", counted)
    early = cpu.render(frame, size, device)
    monkeypatch.setattr(cpu, "_hidden_fragments", nothing_hidden)
    late = cpu.render(frame, size, device)
    return early, late, sum(culled)


@pytest.mark.parametrize("name", [
    "lightmaps",  # a room: walls behind the furniture
    "blend-modes",  # blended draws over opaque ones
    "seams",  # alpha-tested labels
])
def test_the_early_depth_test_changes_no_interval(name, monkeypatch):
    technique = get(name)
    size = (64, 40)
    frame = technique.frame(technique.state(), Inputs(size, 0.0, None))
    early, late, culled = _both_ways(frame, size, monkeypatch)
    assert np.array_equal(early.lo, late.lo) and np.array_equal(early.hi, late.hi)
    if name == "lightmaps":
        assert culled > 0  # the room does hide some of its fragments


def test_an_alpha_tested_draw_hides_nothing_before_its_colour_is_known(monkeypatch):
    """A label's quad covers the white plane behind it, but its transparent texels (its
    corners) are discarded: the plane shows through them, so it is not hidden there."""
    from app.core.geometry import rectangle
    from app.core.scene import Draw, Frame, Material
    from app.techniques.canvas import Canvas

    size = (48, 16)
    canvas = Canvas(size, 24.0, 8.0, 8.0)
    left, right, bottom, top = canvas.bounds
    plane = Draw(rectangle(left, bottom, right, top), Material())  # white, at z = 0
    frame = Frame(canvas.camera(), (plane, canvas.label("AB", (left, bottom), (8, 2))))
    early, late, _ = _both_ways(frame, size, monkeypatch)
    assert np.array_equal(early.lo, late.lo) and np.array_equal(early.hi, late.hi)
    dark = early.hi[..., 0] == 0  # the label's box and letters
    assert 0 < dark.sum() < size[0] * size[1] / 4
    rows, columns = np.flatnonzero(dark.any(axis=1)), np.flatnonzero(dark.any(axis=0))
    corners = early.lo[[rows[0], rows[0], rows[-1], rows[-1]],
                       [columns[0], columns[-1], columns[0], columns[-1]], 0]
    assert (corners == 255).sum() >= 2  # transparent corners: the plane's white


# -- the reference view's budget ------------------------------------------------------------

FULL = (320, 200)


def test_the_budget_keeps_the_whole_size_while_updates_are_within_the_target():
    budget = Budget(150.0)
    assert budget.size("seams", FULL) == FULL
    budget.record("seams", FULL, FULL, 149.0)
    assert budget.size("seams", FULL) == FULL


def test_the_budget_reduces_updates_over_the_target_and_grows_back():
    budget = Budget(150.0)
    budget.record("lightmaps", FULL, FULL, 300.0)
    assert budget.size("lightmaps", FULL) == FULL  # once may be the machine's noise
    budget.record("lightmaps", FULL, FULL, 300.0)
    width, height = budget.size("lightmaps", FULL)
    assert width % 2 == 0 and height % 2 == 0 and width / height == pytest.approx(1.6, 0.05)
    assert width * height <= FULL[0] * FULL[1] * 150.0 * HEADROOM / 300.0
    assert width * height >= FULL[0] * FULL[1] * 150.0 * HEADROOM / 300.0 * 0.95
    assert budget.size("seams", FULL) == FULL  # per technique
    budget.record("lightmaps", (width, height), FULL, 50.0)  # a cheaper state
    bigger = budget.size("lightmaps", FULL)
    assert bigger[0] * bigger[1] > width * height
    budget.record("lightmaps", bigger, FULL, 10.0)
    assert budget.size("lightmaps", FULL) == FULL  # never past the whole size


def test_the_budget_returns_to_the_whole_size_once_its_time_per_pixel_fits():
    budget = Budget(150.0)
    for _ in range(2):
        budget.record("seams", FULL, FULL, 400.0)
    size = budget.size("seams", FULL)
    share = size[0] * size[1] / (FULL[0] * FULL[1])
    budget.record("seams", size, FULL, 140.0 * share)  # 140 ms at the whole size
    assert budget.size("seams", FULL) == FULL
    budget.record("seams", FULL, FULL, 160.0)
    assert budget.size("seams", FULL) == FULL
    budget.record("seams", FULL, FULL, 160.0)
    assert budget.size("seams", FULL) != FULL


def test_one_update_over_the_target_between_updates_within_it_changes_nothing():
    """On a shared machine one update now and then runs long: the view keeps its size."""
    budget = Budget(150.0)
    for elapsed in (140.0, 165.0, 140.0, 170.0, 145.0, 158.0):
        budget.record("lightmaps", FULL, FULL, elapsed)
        assert budget.size("lightmaps", FULL) == FULL
    budget.record("lightmaps", FULL, FULL, 158.0)  # two in a row: this machine is slower
    assert budget.size("lightmaps", FULL) != FULL


def test_a_reduced_update_is_drawn_at_the_budgets_size_and_its_caption_says_so(renderer):
    from app.cpu.sampling import TextureStore
    from app.ui.reference_view import CAPTION_HEIGHT, reference_view

    technique = get("magnification")
    state = technique.state()
    full = (96, 60)
    budget = Budget(150.0)
    budget.shares["magnification"] = 0.25
    picture, caption = reference_view(
        renderer, technique, state, lambda at: technique.frame(state, Inputs(at, 0.0, None)),
        full, TextureStore(), budget)
    assert "at 48x30 (reduced from 96x60" in caption
    assert picture.shape[0] == 30 + CAPTION_HEIGHT and budget.drawn["magnification"] == (48, 30)
    _, whole = reference_view(
        renderer, technique, state, lambda at: technique.frame(state, Inputs(at, 0.0, None)),
        full, TextureStore())
    assert "at 96x60:" in whole and "reduced" not in whole


def test_a_cold_update_leaves_the_share_as_it_was():
    budget = Budget(150.0)
    budget.record("seams", FULL, FULL, 400.0, cold=True)  # textures read back and built
    assert budget.size("seams", FULL) == FULL and budget.drawn["seams"] == FULL
    budget.record("seams", FULL, FULL, 400.0)  # the same time, warm, twice: reduced
    budget.record("seams", FULL, FULL, 400.0)
    size = budget.size("seams", FULL)
    assert size != FULL
    budget.record("seams", size, FULL, 1000.0, cold=True)
    assert budget.size("seams", FULL) == size


def test_the_reference_views_first_update_of_a_store_is_cold_and_the_next_is_not(renderer,
                                                                                  monkeypatch):
    """An update that builds a texture's levels does not shrink the view (however long it
    took); the next ones, with the levels kept, are measured."""
    from app.cpu.sampling import TextureStore
    from app.ui import reference_view as view

    clock = iter(range(0, 10_000, 1))  # every update takes 1 s
    monkeypatch.setattr(view.time, "perf_counter", lambda: float(next(clock)))
    technique = get("seams")
    state = technique.state()
    full, store, budget = (64, 40), TextureStore(), Budget(150.0)

    def update():
        view.reference_view(renderer, technique, state,
                            lambda at: technique.frame(state, Inputs(at, 0.0, None)), full,
                            store, budget)

    update()
    assert store.built > 0 and budget.size("seams", full) == full
    built = store.built
    update()
    assert store.built == built and budget.size("seams", full) == full  # one: noise, maybe
    update()
    assert budget.size("seams", full) != full


# -- the rasteriser's grid: each batch's largest box, not its power of two --------------------

@pytest.mark.parametrize("name", ["seams", "lightmaps", "blend-modes"])
@pytest.mark.parametrize("band", [0.0, 0.01])
def test_a_batch_on_its_largest_box_has_the_fragments_of_its_power_of_two_grid(name, band,
                                                                               monkeypatch):
    from app.cpu import raster

    technique = get(name)
    size = (90, 56)
    frame = technique.frame(technique.state(), Inputs(size, 0.0, None))
    device = cpu.Device(precision=SPEC_MINIMUM if band else None)
    grids = []
    fitted = raster._grid

    def recorded(extents, bucket):
        grids.append((fitted(extents, bucket), bucket))
        return grids[-1][0]

    monkeypatch.setattr(raster, "_grid", recorded)
    monkeypatch.setattr(cpu, "coverage_band", lambda precision: band)
    short = [cpu._rasterized(frame, draw, size, device, (0, 0, *size))
             for _, draw in frame.drawing_order]
    monkeypatch.setattr(raster, "_grid", lambda extents, bucket: bucket)
    long = [cpu._rasterized(frame, draw, size, device, (0, 0, *size))
            for _, draw in frame.drawing_order]
    assert any(np.prod(grid) < np.prod(bucket) for grid, bucket in grids)  # smaller grids
    for a, b in zip(short, long, strict=True):
        for field in ("x", "y", "depth", "primitive", "ulps", "covered", "certain"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
        assert all(np.array_equal(p, q) for p, q in zip(a.tie_pixels, b.tie_pixels, strict=True))
        for part in ("values", "ddx", "ddy", "other_ddx", "other_ddy"):
            one, other = getattr(a, part), getattr(b, part)
            assert one.keys() == other.keys()
            assert all(np.array_equal(one[k], other[k]) for k in one), part
