"""The textures techniques draw with, built once and shared: the shipped images of
assets/textures/ and bitmap-font labels."""

from __future__ import annotations

from app.imaging.font import label_image
from app.imaging.io import asset_image
from app.memo import memo
from app.scene import ImageTexture


@memo(size=32)
def shipped(name: str) -> ImageTexture:
    """assets/textures/NAME.png (checker, bricks, pebbles; `make assets` regenerates them)."""
    return ImageTexture(asset_image(name), label=f"asset:{name}")


@memo(size=256)
def label(text: str, scale: int) -> ImageTexture:
    """`text` in the bitmap font at `scale`; its label is the text (tests read it back)."""
    return ImageTexture(label_image(text, scale), label=f"label:{scale}:{text}")


def user_image(user_texture: ImageTexture | None) -> ImageTexture:
    """The user's image (--texture FILE), or pebbles where none was given: what every
    technique's `image` value shows."""
    return user_texture if user_texture is not None else shipped("pebbles")
