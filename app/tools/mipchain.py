"""`texlab mipchain`'s contact sheet: a chain of mipmap levels laid out as one picture
(app.imaging.mipmap builds the chain)."""

from __future__ import annotations

import numpy as np

from app.imaging.font import label_image


def contact_sheet(levels: list[np.ndarray]) -> np.ndarray:
    """The classic layout: level 0, and beside it the smaller levels stacked from the top
    (they fit: their heights sum to less than level 0's). Transparent elsewhere. Each level
    large enough to hold it carries its name, t0, t1, ..., in its top-left corner."""
    height, width = levels[0].shape[:2]
    column = levels[1].shape[1] if len(levels) > 1 else 0
    sheet = np.zeros((height, width + column, 4), dtype=np.uint8)
    places = [(0, 0)]
    top = 0
    for level in levels[1:]:
        places.append((width, top))
        top += level.shape[0]
    for k, (level, (x, y)) in enumerate(zip(levels, places, strict=True)):
        h, w = level.shape[:2]
        sheet[y:y + h, x:x + w] = level
        _label(sheet, f"t{k}", x, y, w, h)
    return sheet


def _label(sheet: np.ndarray, text: str, x: int, y: int, width: int, height: int) -> None:
    """`text` in white with a black outline, 2 pixels into the rectangle, where it fits."""
    label = label_image(text, 2 if min(width, height) >= 128 else 1)
    h, w = label.shape[:2]
    if w + 4 > width or h + 4 > height:
        return
    region = sheet[y + 2:y + 2 + h, x + 2:x + 2 + w]
    ink = label[..., 3] == 255
    region[ink] = label[ink]
