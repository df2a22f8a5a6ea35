"""The textures techniques draw with, built once and shared: the shipped images of
assets/textures/ and bitmap-font labels; and the user's image (--texture FILE), fitted to
the GPU that draws it."""

from __future__ import annotations

from functools import cache, lru_cache

from app.core.scene import ImageTexture
from app.imaging.font import label_image
from app.imaging.io import asset_image, fit_to_texture_size


@cache
def shipped(name: str) -> ImageTexture:
    """assets/textures/NAME.png (checker, bricks, pebbles; `make assets` regenerates them)."""
    return ImageTexture(f"asset:{name}", asset_image(name))


@lru_cache(maxsize=256)
def label(text: str, scale: int) -> ImageTexture:
    return ImageTexture(f"label:{scale}:{text}", label_image(text, scale))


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
    return ImageTexture(f"{user_texture.key}:fit{largest}", pixels)
