"""A 5 x 7 bitmap font for text that is part of a picture (cell numbers on the checker
texture, axis labels in the texture-space view). Bitmaps, not a system font, so the pixels
are the same on every machine and both renderers see the very same texels."""

from __future__ import annotations

import numpy as np

_GLYPHS = {
    "0": ("01110", "10001", "10011", "10101", "11001", "10001", "01110"),
    "1": ("00100", "01100", "00100", "00100", "00100", "00100", "01110"),
    "2": ("01110", "10001", "00001", "00010", "00100", "01000", "11111"),
    "3": ("11110", "00001", "00001", "01110", "00001", "00001", "11110"),
    "4": ("00010", "00110", "01010", "10010", "11111", "00010", "00010"),
    "5": ("11111", "10000", "11110", "00001", "00001", "10001", "01110"),
    "6": ("00110", "01000", "10000", "11110", "10001", "10001", "01110"),
    "7": ("11111", "00001", "00010", "00100", "01000", "01000", "01000"),
    "8": ("01110", "10001", "10001", "01110", "10001", "10001", "01110"),
    "9": ("01110", "10001", "10001", "01111", "00001", "00010", "01100"),
    "u": ("00000", "00000", "10001", "10001", "10001", "10011", "01101"),
    "v": ("00000", "00000", "10001", "10001", "10001", "01010", "00100"),
    "(": ("00010", "00100", "01000", "01000", "01000", "00100", "00010"),
    ")": ("01000", "00100", "00010", "00010", "00010", "00100", "01000"),
    ",": ("00000", "00000", "00000", "00000", "01100", "00100", "01000"),
    ".": ("00000", "00000", "00000", "00000", "00000", "01100", "01100"),
    "-": ("00000", "00000", "00000", "11111", "00000", "00000", "00000"),
    "t": ("01000", "01000", "11100", "01000", "01000", "01001", "00110"),
    "x": ("00000", "00000", "10001", "01010", "00100", "01010", "10001"),
    "=": ("00000", "00000", "11111", "00000", "11111", "00000", "00000"),
    "/": ("00001", "00010", "00010", "00100", "01000", "01000", "10000"),
    " ": ("00000",) * 7,
}
GLYPH_WIDTH, GLYPH_HEIGHT = 5, 7


def text_mask(text: str, scale: int = 1) -> np.ndarray:
    """A boolean mask of `text`, row 0 on top, one blank column between glyphs, each font
    pixel repeated `scale` times in both directions."""
    unknown = sorted(set(text) - set(_GLYPHS))
    if unknown:
        raise ValueError(f"the bitmap font has no glyph for {''.join(unknown)!r}")
    columns = []
    for index, char in enumerate(text):
        if index:
            columns.append(np.zeros((GLYPH_HEIGHT, 1), dtype=bool))
        columns.append(np.array([[bit == "1" for bit in row] for row in _GLYPHS[char]]))
    mask = np.concatenate(columns, axis=1) if columns else np.zeros((GLYPH_HEIGHT, 0), bool)
    return mask.repeat(scale, axis=0).repeat(scale, axis=1)


def label_image(text: str, scale: int = 1, color=(255, 255, 255),
                outline=(0, 0, 0)) -> np.ndarray:
    """Text as an RGBA image with a one-pixel outline (readable on any background) and an
    alpha of exactly 0 or 255, so an alpha test cuts it out without blending."""
    mask = np.pad(text_mask(text, scale), 1)
    grown = mask.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            grown |= np.roll(np.roll(mask, dy, axis=0), dx, axis=1)
    image = np.zeros((*mask.shape, 4), dtype=np.uint8)
    image[grown] = (*outline, 255)
    image[mask] = (*color, 255)
    return image
