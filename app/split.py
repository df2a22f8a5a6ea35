"""Split screen: two states of one technique side by side, for `shot --split` and the
window's Tab. Each half is a whole frame kept to its half by the scissor (so neither is
squeezed). A divider marks the middle and each half carries the values that differ, so a
picture says which side is which. An inset (the magnifier) that the other half would cut
away is moved into its own half."""

from __future__ import annotations

from dataclasses import replace

from app.core.scene import Frame, Inset
from app.imaging.font import text_mask
from app.techniques.base import State, Technique
from app.techniques.canvas import label_inset

DIVIDER = (1.0, 1.0, 1.0, 1.0)
LABEL_BACKGROUND = (0.0, 0.0, 0.0, 1.0)
LABEL_GAP = 6  # pixels between the divider and each label


def differences(technique: Technique, left: State, right: State) -> list[str]:
    """The options whose values differ between the two pictures (those that matter)."""
    a, b = technique.canonical(left), technique.canonical(right)
    return [name for name in a if a[name] != b[name]]


def half_label(state: State, names: list[str]) -> str:
    """`FILTER=NEAREST`: upper case, in the bitmap font's glyphs."""
    text = "  ".join(f"{name}={state[name]}" for name in names).upper()
    return "".join(char if _drawable(char) else "?" for char in text)


def _drawable(char: str) -> bool:
    try:
        text_mask(char)
    except ValueError:
        return False
    return True


def labelled_halves(technique: Technique, left_state: State, right_state: State,
                    left: Frame, right: Frame, size: tuple[int, int]) -> tuple[Frame, Frame]:
    """The two frames with the divider, their labels and their insets in their own half."""
    names = differences(technique, left_state, right_state)
    half = size[0] // 2
    x = half - 2 if half % 2 == 0 else half - 1
    divider = Inset(Frame(left.camera, (), clear_color=DIVIDER), (x, 0, 2 * (half - x), size[1]))
    framed = []
    for side, (frame, state) in enumerate(((left, left_state), (right, right_state))):
        insets = [_into_half(inset, side, half) for inset in frame.insets]
        if names and size[0] >= 64 and size[1] >= 24:
            text = half_label(state, names)
            width = text_mask(text).shape[1] + 2
            left_x = half - LABEL_GAP - width if side == 0 else half + LABEL_GAP
            if (side == 0 and left_x >= 0) or (side == 1 and left_x + width <= size[0]):
                insets.append(label_inset(text, left_x, size[1], LABEL_BACKGROUND))
        framed.append(replace(frame, insets=(*insets, divider)))
    return framed[0], framed[1]


def _into_half(inset: Inset, side: int, half: int) -> Inset:
    """`inset` moved by half the picture if it lies wholly in the other half."""
    x, y, width, height = inset.rect
    shift = half & ~1
    if side == 0 and x >= half and x - shift + width <= half:
        return Inset(inset.frame, (x - shift, y, width, height))
    if side == 1 and x + width <= half and x + shift >= half:
        return Inset(inset.frame, (x + shift, y, width, height))
    return inset
