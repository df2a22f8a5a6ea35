"""Pixel-exact 2D drawing for diagrams inside a frame (texture-space views, insets): an
orthographic view of the plane z = 0, strokes as thin quads, and bitmap labels placed on
whole pixels so that every label pixel samples the centre of its own texel."""

from __future__ import annotations

from dataclasses import dataclass

from app import textures
from app.core.geometry import rectangle, squares, strokes
from app.core.memo import memo
from app.core.scene import Camera, Draw, Frame, Inset, Material, Sampler, TexEnvStage, TextureUnit

LABEL_SAMPLER = Sampler("NEAREST", "NEAREST", "CLAMP_TO_EDGE", "CLAMP_TO_EDGE")
LABEL_DEPTH = 0.5  # in front of the diagram's plane (z = 0) and of every line layer


@dataclass(frozen=True)
class Canvas:
    """World rectangle centred on (cx, cy), `half_height` world units from centre to top,
    shown on a viewport of `size` pixels (the width follows the aspect ratio)."""

    size: tuple[int, int]
    cx: float
    cy: float
    half_height: float

    @property
    def units_per_pixel(self) -> float:
        return 2.0 * self.half_height / self.size[1]

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(left, right, bottom, top) in world units."""
        half_width = self.units_per_pixel * self.size[0] / 2.0
        return (self.cx - half_width, self.cx + half_width,
                self.cy - self.half_height, self.cy + self.half_height)

    def camera(self) -> Camera:
        return Camera(eye=(self.cx, self.cy, 1.0), target=(self.cx, self.cy, 0.0),
                      near=0.5, far=2.0, ortho=self._ortho())

    def _ortho(self):
        left, right, bottom, top = self.bounds
        return (left - self.cx, right - self.cx, bottom - self.cy, top - self.cy)

    def to_pixel(self, x: float, y: float) -> tuple[float, float]:
        left, _, bottom, _ = self.bounds
        return (x - left) / self.units_per_pixel, (y - bottom) / self.units_per_pixel

    def to_world(self, px: float, py: float) -> tuple[float, float]:
        left, _, bottom, _ = self.bounds
        return left + px * self.units_per_pixel, bottom + py * self.units_per_pixel

    def lines(self, segments, color, width_pixels: float = 2.0, layer: int = 1) -> Draw:
        """Segments drawn `width_pixels` wide. Each layer (1 to 9) has its own depth, so that
        crossing lines of two layers never meet at equal depth, where the depth test could
        go either way."""
        segments = tuple(tuple(map(tuple, segment)) for segment in segments)
        width = width_pixels * self.units_per_pixel
        return Draw(_stroke_mesh(segments, width, tuple(color), self.depth(layer)), Material())

    @staticmethod
    def depth(layer: int) -> float:
        """The z of a line layer (1 to 9)."""
        return 0.05 * layer

    def dots(self, centres, color, size_pixels: float = 3.0, layer: int = 5) -> Draw:
        """Squares `size_pixels` wide at world positions (sample points, texel centres)."""
        centres = tuple(tuple(c) for c in centres)
        half = size_pixels * self.units_per_pixel / 2.0
        return Draw(_dot_mesh(centres, half, tuple(color), 0.05 * layer), Material())

    def inset(self, pixels: float = 1.0) -> tuple[float, float, float, float]:
        """The bounds moved `pixels` inwards: lines ending there stay inside the viewport,
        so the GPU never clips (and re-snaps) them."""
        left, right, bottom, top = self.bounds
        margin = pixels * self.units_per_pixel
        return left + margin, right - margin, bottom + margin, top - margin

    def label(self, text: str, anchor, offset=(4, 4), scale: int = 1) -> Draw:
        """`text` with its bottom-left corner `offset` pixels from `anchor` (world), snapped
        to whole pixels; a negative offset puts the label left of or below the anchor."""
        texture = textures.label(text, scale)
        width, height = texture.size
        px, py = self.to_pixel(*anchor)
        left = round(px + (offset[0] if offset[0] >= 0 else offset[0] - width))
        bottom = round(py + (offset[1] if offset[1] >= 0 else offset[1] - height))
        x0, y0 = self.to_world(left, bottom)
        x1, y1 = self.to_world(left + width, bottom + height)
        unit = TextureUnit(texture, LABEL_SAMPLER, TexEnvStage("REPLACE"))
        return Draw(rectangle(x0, y0, x1, y1, z=LABEL_DEPTH), Material((unit,), alpha_test=0.5))


@memo(size=64)
def label_inset(text: str, x: int, top: int, background, scale: int = 1) -> Inset:
    """A label in a small inset of its own, its top 6 pixels below `top` (for labels over a
    picture whose camera is not a Canvas: a perspective view, a split screen's half)."""
    width, height = textures.label(text, scale).size
    canvas = Canvas((width, height), width / 2, height / 2, height / 2)
    frame = Frame(canvas.camera(), (canvas.label(text, (0, 0), (0, 0), scale),),
                  clear_color=background)
    return Inset(frame, (x & ~1, (top - height - 6) & ~1, width, height))


LEGEND_HEIGHT = 16  # pixels: one row of swatches and names
SWATCH = 8  # pixels


def legend_inset(entries, x: int, top: int, background, title: str = "") -> Inset:
    """A legend in a row: `title`, then for each (colour, name) a swatch of that solid colour
    and its name, in an inset whose top edge is 4 pixels below `top`;
    its width is the inset's rect[2], for the caller to check against the picture. The same
    legend every frame: built once (its labels and swatches are most of a diagram's frame)."""
    entries = tuple((tuple(colour), name) for colour, name in entries)
    return _legend_inset(entries, x, top, tuple(background), title)


@memo(size=64)
def _legend_inset(entries, x: int, top: int, background, title: str) -> Inset:
    names = [name for _, name in entries]
    widths = [textures.label(name, 1).size[0] for name in names]
    title_width = textures.label(title, 1).size[0] + 8 if title else 0
    width = (title_width + sum(SWATCH + 3 + w + 8 for w in widths) + 4) & ~1
    canvas = Canvas((width, LEGEND_HEIGHT), width / 2, LEGEND_HEIGHT / 2, LEGEND_HEIGHT / 2)
    draws = [canvas.label(title, (4, 4), (0, 0))] if title else []
    left = 4 + title_width
    for (colour, name), label_width in zip(entries, widths, strict=True):
        steps = tuple(round(c * 255) / 255 for c in colour)  # whole 8-bit steps: no ties
        draws.append(canvas.dots([(left + SWATCH / 2, LEGEND_HEIGHT / 2)], steps, SWATCH))
        draws.append(canvas.label(name, (left + SWATCH + 3, 4), (0, 0)))
        left += SWATCH + 3 + label_width + 8
    frame = Frame(canvas.camera(), tuple(draws), clear_color=background)
    return Inset(frame, (x & ~1, (top - LEGEND_HEIGHT - 4) & ~1, width, LEGEND_HEIGHT))


@memo(size=512)
def _stroke_mesh(segments, width, color, depth):
    return strokes(segments, width, color, z=depth)


@memo(size=512)
def _dot_mesh(centres, half, color, depth):
    return squares(centres, half, color, z=depth)
