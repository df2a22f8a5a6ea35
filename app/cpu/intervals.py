"""Texture sampling as a range (app.core.conformance): every value that texture() may return on
an implementation within the precision parameters (`Precision`), as a `Span`.

What the specification leaves free, and how each becomes part of the range:
- lambda (GL 4.6 section 8.14.1): rho anywhere from max(mu, mv) to mu + mv, from coarse or
  fine derivatives, each within the coordinates' error, lambda within `lod_error`. The result
  is the hull over that range of lambda: magnification and minification both where it
  straddles 0, every *_MIPMAP_NEAREST level it reaches, and for *_MIPMAP_LINEAR the blend
  (continuous and piecewise linear in lambda) at both ends and at each whole level between.
- texel selection (8.14.2): coordinates within their interpolation error, their relative
  error and 2^-subtexel_bits; NEAREST may take any texel that reaches, LINEAR's weights may
  be that far off (the hull of the bilinear surface over that box of coordinates: its
  corners, and where the box crosses a texel centre, the points on those lines).
- a LINEAR result stored at 8 bits between lerps: `filter_lsb`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.core.scene import Sampler
from app.cpu.sampling import (
    MAX_TEXTURE_LOD_BIAS,
    Footprint,
    Levels,
    _border,
    _incomplete,
    _level_filter,
    wrap,
)
from app.cpu.span import Span


@dataclass(frozen=True)
class LodRange:
    """Per sample the least and greatest lambda an implementation may compute."""

    lo: np.ndarray
    hi: np.ndarray

    def __getitem__(self, where) -> LodRange:
        return LodRange(self.lo[where], self.hi[where])


def lod_bounds(footprint: Footprint, size, sampler: Sampler, precision,
               shader_bias: float = 0.0, clamp: bool = True) -> LodRange:
    """lambda's range per sample, from the footprint's quad derivatives (s, t): the
    reference's (`ddx`, `ddy`) and, where fine derivatives are allowed, the quad's other row
    and column; each coordinate within the footprint's `error`, so a derivative may be off
    by twice it."""
    width, height = size
    fine = "fine" in precision.derivatives
    choices_x = [footprint.ddx] + ([footprint.other_ddx] if fine else [])
    choices_y = [footprint.ddy] + ([footprint.other_ddy] if fine else [])
    slack = 2.0 * np.abs(footprint.error)
    x_lo = np.maximum(np.minimum.reduce([np.abs(d) for d in choices_x]) - slack, 0.0)
    x_hi = np.maximum.reduce([np.abs(d) for d in choices_x]) + slack
    y_lo = np.maximum(np.minimum.reduce([np.abs(d) for d in choices_y]) - slack, 0.0)
    y_hi = np.maximum.reduce([np.abs(d) for d in choices_y]) + slack
    scale = np.array([width, height], dtype=np.float64)
    x_lo, x_hi, y_lo, y_hi = (part * scale for part in (x_lo, x_hi, y_lo, y_hi))
    if precision.rho == "exact":  # equation 8.6
        f_lo = np.maximum(np.hypot(*x_lo.T), np.hypot(*y_lo.T))
        f_hi = np.maximum(np.hypot(*x_hi.T), np.hypot(*y_hi.T))
    else:  # the conditions after equation 8.7: max(mu, mv) <= f <= mu + mv
        f_lo = np.max(np.maximum(x_lo, y_lo), axis=1)
        f_hi = np.sum(np.maximum(x_hi, y_hi), axis=1)
    bias = np.clip(sampler.lod_bias + shader_bias, -MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS)
    with np.errstate(divide="ignore"):
        lam_lo = np.log2(f_lo) + bias - precision.lod_error
        lam_hi = np.log2(f_hi) + bias + precision.lod_error
    if clamp:
        lam_lo = np.clip(lam_lo, sampler.min_lod, sampler.max_lod)
        lam_hi = np.clip(lam_hi, sampler.min_lod, sampler.max_lod)
    return LodRange(lam_lo, lam_hi)


def needs_lod(sampler: Sampler, footprint: Footprint) -> bool:
    """Whether lambda can change what texture() returns here. Without mipmaps, and with
    one filter for magnification and minification, every sample reads level 0 through that
    filter whether lambda says it is magnified, minified or both (sample_span's hull of a
    range with itself is that range), so `sample_span` needs no LodRange (None). Where a
    derivative or the coordinates' error is not finite lambda could be NaN, which reads
    neither: lod_bounds decides there, as everywhere else."""
    if sampler.uses_mipmaps or sampler.min_filter != sampler.mag_filter:
        return True
    parts = (footprint.ddx, footprint.ddy, footprint.other_ddx, footprint.other_ddy,
             footprint.error)
    return not all(part is None or np.isfinite(part).all() for part in parts)


def sample_span(levels: Levels, sampler: Sampler, footprint: Footprint,
                lod: LodRange | None, precision, anisotropy: float = 1.0) -> Span:
    """texture(sampler, st): the hull of what it may return for lambda in the range `lod`,
    N x channels in [0, 1]. With anisotropy, finer levels by up to log2(N) are reachable
    (the probes' lambda' = log2(Pmax / N)); anisotropic results are judged statistically
    all the same (app.compare), the footprint's shape being the implementation's."""
    if not levels.base_defined or (sampler.uses_mipmaps and not levels.mipmap_complete):
        return Span(_incomplete(len(footprint))[0])  # (0, 0, 0, 1): GL 4.6 8.17
    count, channels = len(footprint), levels.channels
    spans = _LevelSpans(levels, sampler, footprint.coordinates(), precision)
    if lod is None:  # no lambda needed (needs_lod): level 0 through the one filter
        return spans(0, sampler.mag_filter, np.arange(count))
    lo, hi = np.full((count, channels), np.inf), np.full((count, channels), -np.inf)
    result = Span(lo, hi)
    magnified = np.flatnonzero(lod.lo <= 0.0)
    if len(magnified):
        _hull_into(result, magnified, spans(0, sampler.mag_filter, magnified))
    minified = np.flatnonzero(lod.hi > 0.0)
    if len(minified):
        low = np.maximum(lod.lo[minified], 0.0)
        if anisotropy > 1.0:
            low = np.maximum(low - np.log2(anisotropy), 0.0)
        part = _minify_span(levels, sampler, spans, minified, LodRange(low, lod.hi[minified]),
                            precision)
        _hull_into(result, minified, part)
    return result


class _LevelSpans:
    """One level through one filter (`_filter_span`) for the samples asked (indices into
    the coordinates, increasing), each sample's range found once: a lambda range that
    straddles 0 reads level 0 for magnification and again for minification, with the same
    filter where GL_TEXTURE_MAG_FILTER and the minification filter's own agree. A sample's
    range is its own, so the ranges found for some samples are those of any other call."""

    def __init__(self, levels, sampler, coordinates: Footprint, precision):
        self.levels, self.sampler, self.precision = levels, sampler, precision
        self.coordinates = coordinates
        self.found: dict = {}  # (level, filter) -> (indices, Span)

    def __call__(self, level: int, name: str, index: np.ndarray) -> Span:
        known = self.found.get((level, name))
        if known is None:
            part = self._filtered(level, name, index)
            self.found[level, name] = (index, part)
            return part
        known_index, known_span = known
        at = np.minimum(np.searchsorted(known_index, index), len(known_index) - 1)
        have = known_index[at] == index
        if have.all():
            return known_span[at]
        lo = np.empty((len(index), self.levels.channels))
        hi = np.empty_like(lo)
        lo[have], hi[have] = known_span.lo[at[have]], known_span.hi[at[have]]
        fresh = self._filtered(level, name, index[~have])
        lo[~have], hi[~have] = fresh.lo, fresh.hi
        return Span(lo, hi)

    def _filtered(self, level, name, index) -> Span:
        return _filter_span(self.levels, level, name, self.sampler, self.coordinates[index],
                            self.precision)


def _hull_into(result: Span, where, part: Span) -> None:
    result.lo[where] = np.minimum(result.lo[where], part.lo)
    result.hi[where] = np.maximum(result.hi[where], part.hi)


def _minify_span(levels, sampler, spans: _LevelSpans, samples, lod: LodRange,
                 precision) -> Span:
    """The minified `samples` (indices for `spans`; `lod` theirs, in their order)."""
    if not sampler.uses_mipmaps:
        return spans(0, sampler.min_filter, samples)
    within, q = _level_filter(sampler.min_filter), levels.last
    lam_lo, lam_hi = lod.lo, lod.hi
    count = len(samples)
    if sampler.min_filter.endswith("MIPMAP_NEAREST"):  # level ceil(lambda + 1/2) - 1
        first = np.clip(np.ceil(lam_lo + 0.5) - 1, 0, q).astype(int)
        last = np.clip(np.ceil(lam_hi + 0.5) - 1, 0, q).astype(int)
        result = Span(np.full((count, levels.channels), np.inf),
                      np.full((count, levels.channels), -np.inf))
        for level in range(first.min(), last.max() + 1):
            where = np.flatnonzero((first <= level) & (level <= last))
            if len(where):
                _hull_into(result, where, spans(level, within, samples[where]))
        return result
    # *_MIPMAP_LINEAR: the blend is continuous and linear in lambda between whole levels, so
    # its extremes over [a, b] lie at a, at b, or at a whole level between (that level alone);
    # the weight's 2^-mipmap_bits precision widens [a, b].
    weight_error = 2.0 ** -precision.mipmap_bits
    a = np.clip(lam_lo - weight_error, 0.0, q)
    b = np.clip(lam_hi + weight_error, 0.0, q)
    first, last = np.floor(a).astype(int), np.minimum(np.floor(b).astype(int) + 1, q)
    reached = _Reached(first, last, levels.channels)
    for level in range(first.min(), last.max() + 1):
        index = np.flatnonzero((first <= level) & (level <= last))
        if len(index):
            reached.put(level, index, spans(level, within, samples[index]))
    at_a = reached.blend(a, q)
    return at_a.hull(reached.blend(b, q)).hull(_finite(reached.knots(a, b), at_a))


def _finite(knots: Span, fallback: Span) -> Span:
    """Knot hulls where a sample had a knot, the fallback (already in the hull) elsewhere."""
    missing = ~np.isfinite(knots.lo)
    return Span(np.where(missing, fallback.lo, knots.lo), np.where(missing, fallback.hi,
                                                                     knots.hi))


class _Reached:
    """The levels each sample's lambda range reaches, `first` to `last`, kept side by side as
    steps from its first (step x sample x channel, lows and highs), so that each end's blend
    and the knots between read them as planes; the step past a sample's last holds 0, what a
    weight of 0 reads at the last level q."""

    def __init__(self, first, last, channels):
        self.first = first
        steps = int((last - first).max()) + 2
        self.lo = np.zeros((steps, len(first), channels))
        self.hi = np.zeros_like(self.lo)

    def put(self, level, index, texel: Span) -> None:
        """Level `level`'s ranges of the samples `index` (in their order)."""
        step = level - self.first[index]
        self.lo[step, index] = texel.lo
        self.hi[step, index] = texel.hi

    def blend(self, lam, q) -> Span:
        """(1 - f) tau(d) + f tau(d + 1) at a lambda per sample (d = floor, f = frac; at the
        last level q, tau(q) alone); the weights are not negative, so the ranges add as lows
        and highs."""
        base = np.floor(lam).astype(int)
        fraction = np.where(base >= q, 0.0, lam - base)[:, None]
        step = base - self.first
        return Span(*((1.0 - fraction) * _step(planes, step) + fraction * _step(planes, step + 1)
                      for planes in (self.lo, self.hi)))

    def knots(self, a, b) -> Span:
        """The hull of the whole levels strictly inside each sample's (a, b); +-inf where
        there is none (a sample's first level, floor(a), never is)."""
        lo, hi = np.full(self.lo.shape[1:], np.inf), np.full(self.lo.shape[1:], -np.inf)
        for step in range(1, len(self.lo) - 1):
            level = self.first + step
            inner = ((a < level) & (level < b))[:, None]
            if inner.any():
                np.minimum(lo, np.where(inner, self.lo[step], np.inf), out=lo)
                np.maximum(hi, np.where(inner, self.hi[step], -np.inf), out=hi)
        return Span(lo, hi)


def _step(planes, step):
    """Per sample its plane at `step` (one plane where every sample's step is the same)."""
    if (step == step[0]).all():
        return planes[step[0]]
    return np.take_along_axis(planes, step[None, :, None], axis=0)[0]


def _filter_span(levels: Levels, level: int, name: str, sampler, coordinates: Footprint,
                 precision) -> Span:
    """One level through NEAREST or LINEAR, as the hull over the coordinates' freedom, in
    [0, 1]."""
    st, error = coordinates.st, coordinates.error
    texels = levels.texels[level]
    width, height = texels.width, texels.height
    u, v = st[:, 0] * width, st[:, 1] * height
    slack_u = error[:, 0] * width + np.abs(u) * precision.relative_error + precision.subtexel
    slack_v = error[:, 1] * height + np.abs(v) * precision.relative_error + precision.subtexel
    # Channels after the first `varying` hold one value on every texel the sampler can read
    # (an opaque texture's alpha): their range is that value, worked out without them.
    varying, constant = _constant_tail(texels, _border(sampler))
    read = _reading(texels, varying)
    if name == "NEAREST":
        lo, hi = _nearest_range(read, u, v, slack_u, slack_v, sampler)
    else:
        lo, hi = _bilinear_range(read, u, v, slack_u, slack_v, sampler)
        lo, hi = lo - precision.filter_lsb, hi + precision.filter_lsb
    # Coordinates known to no better than half a texel (minified without mipmaps, where a
    # vertex's sub-pixel step moves the sample over texels): any texel the box of
    # coordinates reaches, up to BLOCK_REACH texels away; beyond that any texel of the level.
    blurred = np.flatnonzero((slack_u >= 0.5) | (slack_v >= 0.5))
    if len(blurred):
        reach = 0.5 if name == "LINEAR" else 0.0
        lo[:, blurred], hi[:, blurred] = _block_range(
            read, u[blurred], v[blurred], slack_u[blurred] + reach, slack_v[blurred] + reach,
            sampler)
    if varying < texels.channels:
        lo, hi = (_with_constant(part, constant, name, blurred, sign * precision.filter_lsb)
                  for part, sign in ((lo, -1.0), (hi, 1.0)))
    return Span(np.clip(lo.T, 0, 255) / 255.0, np.clip(hi.T, 0, 255) / 255.0)


def _constant_tail(texels, border) -> tuple[int, np.ndarray]:
    """(k, values): the channels the sampler reads from the k-th on each hold one value on
    every texel of the level, and in the border colour where the wrap modes reach it
    (`values`, 0..255). On such a channel every gathered texel is that value c, so every
    bilinear point is c + (c - c) * weight = c exactly, every block's extremes are c, and
    its range is [c, c] (LINEAR: widened by filter_lsb, as the other channels): the other
    channels' ranges are the same computed without it. Found once per level and border."""
    known = texels.__dict__.setdefault("_constant_tails", {})
    key = (texels.channels, border)
    if key not in known:
        planes = texels.words.view(np.uint8).reshape(-1, 4)[:, :texels.channels]
        first = planes[0].astype(np.float64)
        same = (planes == planes[0]).all(axis=0)
        if border is not None:
            same &= np.asarray(border, dtype=np.float64)[:texels.channels] * 255.0 == first
        varying = texels.channels
        while varying > 0 and same[varying - 1]:
            varying -= 1
        known[key] = (varying, first[varying:])
    return known[key]


def _reading(texels, count: int):
    """The level read on its first `count` channels: itself, or a copy kept with it (so
    the copy's float64 planes are made once, as the level's own are)."""
    if count == texels.channels:
        return texels
    copies = texels.__dict__.setdefault("_readings", {})
    if count not in copies:
        copies[count] = texels.first_channels(count)
    return copies[count]


def _with_constant(part, constant, name, blurred, lsb):
    """Planes of the varying channels with the constant ones below them: the constant c,
    c + lsb for LINEAR's filter_lsb, c alone where the block range was taken (`blurred`)."""
    tail = np.repeat(constant[:, None] + (lsb if name == "LINEAR" else 0.0), part.shape[1],
                     axis=1)
    if len(blurred):
        tail[:, blurred] = constant[:, None]
    return np.concatenate([part, tail])


BLOCK_REACH = 2  # texels each way: a block of up to 6 x 6 texels is gathered


def _block_range(texels, u, v, reach_u, reach_v, sampler):
    """Channel planes (0..255): least and greatest texel with (i + 1/2, j + 1/2) within the
    reach of (u, v); where the reach exceeds BLOCK_REACH, of the whole level."""
    border = _border(sampler)
    first_i, last_i = np.floor(u - reach_u), np.floor(u + reach_u)
    first_j, last_j = np.floor(v - reach_v), np.floor(v + reach_v)
    lo = np.full((texels.channels, len(u)), np.inf)
    hi = np.full((texels.channels, len(u)), -np.inf)
    span = 2 * BLOCK_REACH + 2
    for di in range(span):
        for dj in range(span):
            i, j = first_i + di, first_j + dj
            inside = np.flatnonzero((i <= last_i) & (j <= last_j))
            if not len(inside):
                continue
            texel = texels.gather64(wrap(i[inside].astype(np.intp), texels.width,
                                         sampler.wrap_s),
                                    wrap(j[inside].astype(np.intp), texels.height,
                                         sampler.wrap_t), border)
            lo[:, inside] = np.minimum(lo[:, inside], texel)
            hi[:, inside] = np.maximum(hi[:, inside], texel)
    far = (reach_u > BLOCK_REACH) | (reach_v > BLOCK_REACH)
    if far.any():
        least, greatest = _texel_extremes(texels, sampler)
        lo[:, far], hi[:, far] = least[:, None], greatest[:, None]
    return lo, hi


def _texel_extremes(texels, sampler):
    """Per channel the least and greatest texel of a level (and its border colour, where
    the wrap modes can reach it)."""
    planes = texels.words.view(np.uint8).reshape(-1, 4)[:, :texels.channels].astype(np.float64)
    least, greatest = planes.min(axis=0), planes.max(axis=0)
    border = _border(sampler)
    if border is not None:
        edge = np.asarray(border, dtype=np.float64)[:texels.channels] * 255.0
        least, greatest = np.minimum(least, edge), np.maximum(greatest, edge)
    return least, greatest


def _nearest_range(texels, u, v, slack_u, slack_v, sampler):
    """Channel planes (0..255): least and greatest texel any (u, v) within the slack reads."""
    border = _border(sampler)
    columns = [wrap(np.floor(u + d).astype(np.intp), texels.width, sampler.wrap_s)
               for d in (-slack_u, slack_u)]
    rows = [wrap(np.floor(v + d).astype(np.intp), texels.height, sampler.wrap_t)
            for d in (-slack_v, slack_v)]
    lo = hi = texels.gather64(columns[0], rows[0], border)
    for i, j in ((columns[1], rows[0]), (columns[0], rows[1]), (columns[1], rows[1])):
        other = np.flatnonzero((i != columns[0]) | (j != rows[0]))
        if len(other):
            texel = texels.gather64(i[other], j[other], border)
            lo, hi = lo.copy(), hi.copy()
            lo[:, other] = np.minimum(lo[:, other], texel)
            hi[:, other] = np.maximum(hi[:, other], texel)
    return lo, hi


def _bilinear_range(texels, u, v, slack_u, slack_v, sampler):
    """Channel planes (0..255): the bilinear surface's least and greatest value over the box
    (u, v) +- slack. Inside one cell of four texels the surface is bilinear, so its extremes
    are at the box's corners; a box that crosses a texel centre spans cells, and the
    surface's extremes there are at the corners of its part in each: the 3 x 3 points of its
    corners, edge midlines and that centre (`_points_range`)."""
    column = _axis(u, texels.width, sampler.wrap_s)
    row = _axis(v, texels.height, sampler.wrap_t)
    alpha, beta = column[2], row[2]
    # Boxes of half a texel or more are the block range's (_filter_span puts it in their
    # place): they are taken as boxes in one cell, clamped to it. Only boxes narrower than a
    # texel, which cross two cells at most, are worked on across cells.
    crossing = (((alpha < slack_u) | (alpha + slack_u > 1) | (beta < slack_v)
                 | (beta + slack_v > 1)) & (slack_u < 0.5) & (slack_v < 0.5))
    if not crossing.any():
        return _cell_range(texels, column, row, slack_u, slack_v, sampler)
    lo, hi = np.empty((2, texels.channels, len(u)))
    within = np.flatnonzero(~crossing)
    if len(within):
        lo[:, within], hi[:, within] = _cell_range(
            texels, tuple(part[within] for part in column), tuple(part[within] for part in row),
            slack_u[within], slack_v[within], sampler)
    crossing = np.flatnonzero(crossing)
    cu, cv = u[crossing], v[crossing]
    su, sv = slack_u[crossing], slack_v[crossing]
    knot_u = np.clip(np.round(cu - 0.5) + 0.5 - cu, -su, su)
    knot_v = np.clip(np.round(cv - 0.5) + 0.5 - cv, -sv, sv)
    # A knot clipped to the box's edge is that edge's points again, bit for bit: only the
    # boxes whose knot lies inside need its column (or row).
    inner_u, inner_v = (-su < knot_u) & (knot_u < su), (-sv < knot_v) & (knot_v < sv)
    for has_u in (False, True):
        for has_v in (False, True):
            group = np.flatnonzero((inner_u == has_u) & (inner_v == has_v))
            if len(group):
                lo[:, crossing[group]], hi[:, crossing[group]] = _points_range(
                    texels, sampler, cu[group], cv[group], su[group], sv[group],
                    knot_u[group] if has_u else None, knot_v[group] if has_v else None)
    return lo, hi


def _cell_range(texels, column, row, slack_u, slack_v, sampler):
    """The bilinear surface's extremes over boxes inside the cell of (u, v) (`_axis`'s
    column and row): at the box's corners, clamped to the cell."""
    (t00, t10, t01, t11), alpha, beta = _corners64(texels, column, row, sampler)
    across_bottom, across_top = t10 - t00, t11 - t01
    lo = hi = None
    for a in (np.clip(alpha - slack_u, 0, 1), np.clip(alpha + slack_u, 0, 1)):
        bottom, top = t00 + across_bottom * a, t01 + across_top * a
        up = top - bottom
        for b in (np.clip(beta - slack_v, 0, 1), np.clip(beta + slack_v, 0, 1)):
            value = bottom + up * b
            if lo is None:
                lo, hi = value, value.copy()
            else:  # in place: the same values, without a fresh pair of planes each time
                np.minimum(lo, value, out=lo)
                np.maximum(hi, value, out=hi)
    return lo, hi


def _points_range(texels, sampler, u, v, su, sv, knot_u, knot_v):
    """The least and greatest bilinear value over the box's corners, edge midlines and
    centre: columns u - su, u + knot_u, u + su by rows likewise (without a knot, its
    column or row is left out: it would be an edge's again), each point the bilinear
    surface of its own cell there. The points of a box reach a few texel columns and rows
    (three where it is narrower than a texel, as every box asked is), so those texels are
    gathered once and each column's lerps along u at those rows found once; a point takes
    its cell's from them: the same texels and the same arithmetic as on its own."""
    columns = _points_axis(u, (-su, su) if knot_u is None else (-su, knot_u, su),
                           texels.width, sampler.wrap_s)
    rows = _points_axis(v, (-sv, sv) if knot_v is None else (-sv, knot_v, sv),
                        texels.height, sampler.wrap_t)
    (texel_columns, steps_u, alphas), (texel_rows, steps_v, betas) = columns, rows
    border = _border(sampler)
    block = [[texels.gather64(i, j, border) for j in texel_rows] for i in texel_columns]
    least = greatest = None
    for step_u, alpha in zip(steps_u, alphas, strict=True):
        # along u at each texel row j: t(i0, j) + (t(i1, j) - t(i0, j)) * alpha
        along = []
        for b in range(len(texel_rows)):
            at_row = [column[b] for column in block]
            t0, t1 = _pick(step_u, at_row, 0), _pick(step_u, at_row, 1)
            along.append(t0 + (t1 - t0) * alpha)
        for step_v, beta in zip(steps_v, betas, strict=True):
            bottom, top = _pick(step_v, along, 0), _pick(step_v, along, 1)
            value = bottom + (top - bottom) * beta
            least, greatest = (value, value) if least is None else (
                np.minimum(least, value), np.maximum(greatest, value))
    return least, greatest


def _points_axis(u, offsets, size: int, mode: str):
    """Along one axis, for the points u + d (d in `offsets`, increasing): the wrapped texel
    indices of the first point's cell and the next one or two (as many as the points
    reach), each point's cell as a step from the first (0 or 1 per sample, or one number
    where every sample agrees), and each point's weight frac(u + d - 1/2), as `_axis`."""
    firsts, weights = [], []
    for d in offsets:
        x = u + d - 0.5
        x0 = np.floor(x)
        firsts.append(x0.astype(np.intp))
        weights.append(x - x0)
    steps = [first - firsts[0] for first in firsts]
    steps = [int(step[0]) if (step == step[0]).all() else step for step in steps]
    reach = max(int(np.max(step)) for step in steps)  # 1 at most under half a texel's slack
    indices = [wrap(firsts[0] + k, size, mode) for k in range(reach + 2)]
    return indices, steps, weights


def _pick(step, planes: list, offset: int):
    """Per sample the plane `step + offset` of `planes` (a point's cell's texels or lerps,
    its step counted from the first point's cell)."""
    if isinstance(step, int):
        return planes[step + offset]
    return np.choose(step + offset, planes)


def _axis(u, size: int, mode: str):
    """Along one axis, what `_bilinear_corners` finds for (u, v) - 1/2: the two texel
    indices, wrapped, and the weight frac(u - 1/2)."""
    x = u - 0.5
    x0 = np.floor(x)
    first = x0.astype(np.intp)
    return wrap(first, size, mode), wrap(first + 1, size, mode), x - x0


def _corners64(texels, column, row, sampler):
    """The four texels of a cell in float64 planes, and the weights (as
    `_bilinear_corners`)."""
    (i0, i1, alpha), (j0, j1, beta) = column, row
    border = _border(sampler)
    return ([texels.gather64(i, j, border) for i, j in ((i0, j0), (i1, j0), (i0, j1),
                                                         (i1, j1))], alpha, beta)


def procedural_span(pattern_at, st, error, precision) -> Span:
    """A procedural pattern (float32 GLSL on the GPU) at coordinates within their error: the
    hull of the pattern at the corners of the box, widened by `shader_lsb`."""
    values = [pattern_at(st)] + [pattern_at(st + np.array([du, dv]) * error)
                                 for du in (-1, 1) for dv in (-1, 1)]
    slack = precision.shader_lsb / 255.0
    return Span(np.minimum.reduce(values) - slack, np.maximum.reduce(values) + slack)
