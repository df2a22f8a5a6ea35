"""What the studio does when a value changes, without the window: the maps again at preview
resolution, the pictures the panel shows, then the preview drawn. The window and the bench
(`texlab bench --only studio`) run this same code."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.gpu.renderer import GpuRenderer
from app.studio.engine import MapMaker
from app.studio.preview import View, preview_frame
from app.studio.settings import Settings
from app.tools.preview import eight_bit, grey_rgba, preview_textures


@dataclass(frozen=True)
class Pictures:
    """The maps as the panel shows them, RGBA8, row 0 on top: as saved (DirectX's green
    stays down)."""

    normal: np.ndarray
    height: np.ndarray
    cavity: np.ndarray


class Live:
    def __init__(self, renderer: GpuRenderer, height: np.ndarray, path: str | None = None):
        self.renderer = renderer
        self.maker = MapMaker(height, renderer.gl, path)
        self.settings, self.view = Settings(), View()
        self.textures = None  # the preview's (heights, normals) ImageTextures

    def update_maps(self) -> Pictures | None:
        """The maps of the current settings; None where every band weighs 0 (no map)."""
        if self.settings.flat():
            return None
        recipe = self.settings.recipe
        maps = self.maker.maps(recipe, self.settings.invert)
        self.textures = preview_textures(maps, recipe)
        normal = eight_bit(maps.normal[..., :3])
        opaque = np.full(normal.shape[:2], 255, np.uint8)
        return Pictures(np.dstack([normal, opaque]), grey_rgba(maps.height),
                        grey_rgba(maps.cavity))

    def draw_preview(self, side: int):
        """The preview, side x side, into the renderer's framebuffer of that size."""
        size = (side, side)
        heights, normals = self.textures
        frame = preview_frame(self.view, heights, normals, self.settings.recipe.intensity,
                              self.settings.height_scale)
        target = self.renderer.target(size)
        self.renderer.draw(frame, target, size)
        return target

    def release(self) -> None:
        self.maker.release()
