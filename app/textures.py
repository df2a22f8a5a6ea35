"""The textures techniques draw with, built once and shared: the shipped images of
assets/textures/ and bitmap-font labels; and the user's image (--texture FILE), fitted to
the GPU that draws it."""

from __future__ import annotations

from app.core.memo import memo
from app.core.scene import ImageTexture
from app.imaging.font import label_image
from app.imaging.io import asset_image, fit_to_texture_size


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


def fitted(user_texture: ImageTexture | None, largest: int, name) -> ImageTexture | None:
    """The user's image as a texture a GPU whose GL_MAX_TEXTURE_SIZE is `largest` can hold:
    one over it is scaled down (with a warning naming `name`), so that both renderers sample
    the same smaller image."""
    if user_texture is None or max(user_texture.size) <= largest:
        return user_texture
    pixels = fit_to_texture_size(user_texture.pixels, largest, name)
    return ImageTexture(pixels, label=user_texture.label)
