"""Interval arithmetic on numpy arrays: `Span(lo, hi)`, elementwise.

The conformance model (app.core.conformance) carries, for every fragment, the range of values an
implementation within the specification's freedom may produce. The texture environment's
formulas (app.cpu.texenv) are sums and products of such values, so they run on Spans
unchanged: numpy's ufuncs and the few array functions they use are overloaded here.
Products take the least and greatest of the four corner products, so a formula in which each
value appears once gets its exact range, and one in which a value appears twice (DECAL's As,
INTERPOLATE's third argument) a range at most a little wider: never narrower.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.mixins import NDArrayOperatorsMixin


class Span(NDArrayOperatorsMixin):
    """Every value between `lo` and `hi` (arrays of one shape, lo <= hi)."""

    __slots__ = ("lo", "hi")

    def __init__(self, lo, hi=None):
        self.lo = np.asarray(lo, dtype=np.float64)
        self.hi = self.lo if hi is None else np.asarray(hi, dtype=np.float64)

    @staticmethod
    def of(value) -> Span:
        return value if isinstance(value, Span) else Span(value)

    @property
    def shape(self):
        return self.lo.shape

    def __len__(self) -> int:
        return len(self.lo)

    def __getitem__(self, index) -> Span:
        return Span(self.lo[index], self.hi[index])

    def __setitem__(self, index, value) -> None:
        value = Span.of(value)
        self.lo = self.lo.copy()
        self.hi = self.hi.copy()
        self.lo[index], self.hi[index] = value.lo, value.hi

    def hull(self, other) -> Span:
        """The smallest Span holding both."""
        other = Span.of(other)
        return Span(np.minimum(self.lo, other.lo), np.maximum(self.hi, other.hi))

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        if method != "__call__" or ufunc not in _UFUNCS or kwargs.get("out") is not None:
            return NotImplemented
        return _UFUNCS[ufunc](*(Span.of(value) for value in inputs))

    def __array_function__(self, func, types, args, kwargs):
        if func not in _FUNCTIONS:
            return NotImplemented
        return _FUNCTIONS[func](*args, **kwargs)


def _multiply(a: Span, b: Span) -> Span:
    corners = (a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi)
    return Span(np.minimum.reduce(corners), np.maximum.reduce(corners))


_UFUNCS = {
    np.add: lambda a, b: Span(a.lo + b.lo, a.hi + b.hi),
    np.subtract: lambda a, b: Span(a.lo - b.hi, a.hi - b.lo),
    np.multiply: _multiply,
    np.negative: lambda a: Span(-a.hi, -a.lo),
}


def _both(function):
    """An array function applied to the lows and to the highs (it must be monotonic and
    keep the elements apart: concatenation, repetition, clamping, copying)."""
    def apply(values, *args, **kwargs):
        if isinstance(values, (list, tuple)):
            spans = [Span.of(v) for v in values]
            return Span(function([s.lo for s in spans], *args, **kwargs),
                        function([s.hi for s in spans], *args, **kwargs))
        values = Span.of(values)
        return Span(function(values.lo, *args, **kwargs), function(values.hi, *args, **kwargs))
    return apply


def _sum(values, axis=None, **kwargs):
    values = Span.of(values)
    return Span(np.sum(values.lo, axis=axis, **kwargs), np.sum(values.hi, axis=axis, **kwargs))


_FUNCTIONS = {
    np.concatenate: _both(np.concatenate),
    np.repeat: _both(np.repeat),
    np.clip: _both(np.clip),
    np.zeros_like: lambda values, **kw: Span(np.zeros_like(values.lo, **kw)),
    np.ones_like: lambda values, **kw: Span(np.ones_like(values.lo, **kw)),
    np.sum: _sum,
}
