"""Helpers the tests of the CPU reference share: texels written down as numbers, and
footprints built from coordinates and derivatives given by hand."""

from __future__ import annotations

import numpy as np

from app.core.scene import gl_rows
from app.cpu.sampling import Footprint, Texels


def texel_rows(pixels: np.ndarray) -> np.ndarray:
    """RGBA8 image (row 0 on top) to float texels indexed [j, i] with j = 0 at the bottom."""
    return gl_rows(pixels).astype(np.float64) / 255.0


def as_texels(values) -> Texels:
    """A level for the filters from an array indexed [j, i] of 8-bit values, as uint8 or as
    floats k / 255 (`texel_rows`)."""
    values = np.asarray(values)
    if values.dtype != np.uint8:
        scaled = np.round(values * 255.0)
        if not np.array_equal(scaled / 255.0, values):
            raise ValueError("the reference samples 8-bit texels: values must be k / 255")
        values = scaled.astype(np.uint8)
    return Texels(values)


def footprint(st, ddx, ddy=None, error=None) -> Footprint:
    """A footprint of N samples (each argument N x 2, or broadcast to it): derivatives along
    y and the coordinates' error default to zero."""
    st = np.asarray(st, dtype=np.float64)
    ddx = np.broadcast_to(np.asarray(ddx, dtype=np.float64), st.shape)
    ddy = np.zeros_like(st) if ddy is None else np.broadcast_to(
        np.asarray(ddy, dtype=np.float64), st.shape)
    error = np.zeros_like(st) if error is None else np.broadcast_to(
        np.asarray(error, dtype=np.float64), st.shape)
    return Footprint(st, ddx, ddy, error)
