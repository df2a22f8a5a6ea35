"""The heads-up display: text drawn with Pillow into a texture and put over the picture.

What it says is typed rows (`Row`: a label, the values beside it, and its kind, which gives
its colour), built by plain functions so it can be tested without a window: the technique,
every option's value with its OpenGL meaning, the frame time. The help's rows come from the
key table (app.ui.session).
"""

from __future__ import annotations

from enum import Enum
from functools import lru_cache
from typing import NamedTuple

import moderngl
import numpy as np
from PIL import Image, ImageDraw, ImageFont

from app.gpu.renderer import gl_rows
from app.gpu.shaders import ShaderLibrary
from app.techniques import TECHNIQUES, Technique
from app.techniques.base import State, format_value
from app.ui.present import release_screen_texture, screen_texture

WHITE, GREY, YELLOW, RED = (235, 235, 235), (150, 150, 150), (255, 215, 90), (255, 110, 110)
Line = tuple[str, tuple[int, int, int]]
MARGIN = 10


class Kind(Enum):
    """What a HUD row is; its colour follows from it."""

    TITLE = "title"  # the technique, the tour's stop, a caption's title
    OPTION = "option"  # an option that shapes this picture, a key in the help
    UNUSED = "unused"  # an option that does nothing in this state, greyed
    NOTE = "note"  # a technique's note, the split, a caption's formula
    STATUS = "status"  # frame time, renderer; the help's "unavailable here"
    TEXT = "text"  # a caption's point
    MESSAGE = "message"  # a screenshot's path, "shaders reloaded"
    ERROR = "error"  # a shader error, a failed screenshot


COLOURS = {Kind.TITLE: YELLOW, Kind.OPTION: WHITE, Kind.UNUSED: GREY, Kind.NOTE: YELLOW,
           Kind.STATUS: GREY, Kind.TEXT: WHITE, Kind.MESSAGE: WHITE, Kind.ERROR: RED}


class Row(NamedTuple):
    """One HUD row: a label and the values beside it (tab-aligned columns), and its kind.
    (A named tuple: the HUD compares a frame's rows with the last frame's, every frame.)"""

    label: str
    values: tuple[str, ...] = ()
    kind: Kind = Kind.TEXT

    @property
    def text(self) -> str:
        return "\t".join((self.label, *self.values))

    @property
    def line(self) -> Line:
        return self.text, COLOURS[self.kind]


def hud_rows(technique: Technique, state: State, frame_ms: float, renderer: str,
             paused: bool, message: Row | None, split_left: State | None = None,
             max_anisotropy: float | None = None) -> list[Row]:
    number = [t.name for t in TECHNIQUES].index(technique.name) + 1  # configured copies too
    rows = [Row(f"{number}  {technique.title}", kind=Kind.TITLE)]
    rows += option_rows(technique, state)
    rows += [Row(note, kind=Kind.NOTE) for note in technique.notes(state)]
    if technique.model is not None:  # --mesh FILE
        rows.append(model_row(technique.model))
    if split_left is not None:
        changed = [f"{k}={v}" for k, v in split_left.items() if v != state[k]]
        rows.append(Row("split", (f"left: {', '.join(changed)}", "right: as above (Tab: off)"),
                        Kind.NOTE))
    renderer_cell = renderer if max_anisotropy is None else \
        f"{renderer}, max anisotropy {max_anisotropy:g}"
    status = (renderer_cell, "paused") if paused else (renderer_cell,)
    rows.append(Row(f"{frame_ms:5.1f} ms/frame", (*status, "H: help"), Kind.STATUS))
    if message is not None:
        rows.append(message)
    return rows


def model_row(model) -> Row:
    """The model from a file the technique draws (--mesh): its name and triangle count, and
    where it is past the CPU reference's limit, that the reference does not draw it."""
    from app.meshfile import REFERENCE_TRIANGLES

    values = (f"{model.triangles:,} triangles, {len(model.mesh.positions):,} vertices",)
    if model.triangles > REFERENCE_TRIANGLES:
        values += (f"CPU reference: at most {REFERENCE_TRIANGLES:,}",)
    return Row(f"model {model.path.name}", values, Kind.NOTE)


def option_rows(technique: Technique, state: State) -> list[Row]:
    """`[f] filter  NEAREST  GL_... = GL_NEAREST` per option; one that does nothing in this
    state says so, greyed."""
    rows = []
    for option in technique.options:
        value = state[option.name]
        used = option.used_when(state)
        rows.append(Row(f"[{option.key}] {option.name}",
                        (format_value(value), option.gl(value) if used else "unused here"),
                        Kind.OPTION if used else Kind.UNUSED))
    return rows


@lru_cache(maxsize=1)
def _font():
    try:
        return ImageFont.load_default(13)
    except TypeError:  # Pillow without FreeType
        return ImageFont.load_default()


def render_text(lines: tuple[Line, ...]) -> np.ndarray:
    """The lines on a translucent dark panel, RGBA, row 0 on top. Tabs align columns.

    Each cell's letters are rasterised once (`_letters`, memoised by text and sub-pixel
    start) and painted in its colour, as ImageDraw.text paints them: a HUD whose frame time
    changes re-rasterises that one figure, not every row (Pillow's FreeType text costs about
    a millisecond a cell on llvmpipe's machine, and the HUD has dozens)."""
    font = _font()
    cells = [text.split("\t") for text, _ in lines]
    columns = max(len(row) for row in cells)
    widths = [max((_length(row[c]) for row in cells if len(row) > max(c, 1)), default=0)
              for c in range(columns)]
    line_height = round(font.size * 1.35) if hasattr(font, "size") else 14
    width = int(sum(widths) + 16 * (columns - 1) + 2 * MARGIN)
    width = max(width, int(max(_length(t) for t, _ in lines)) + 2 * MARGIN)
    height = line_height * len(lines) + 2 * MARGIN
    image = Image.new("RGBA", (width, height), (12, 12, 16, 190))
    draw = ImageDraw.Draw(image)
    for index, (row, (_, colour)) in enumerate(zip(cells, lines, strict=True)):
        x, y = MARGIN, MARGIN + index * line_height
        for column, cell in enumerate(row):
            _paint(draw, x, y, cell, colour)
            x += widths[column] + 16
    return np.asarray(image)


@lru_cache(maxsize=4096)
def _length(text: str) -> float:
    return ImageDraw.Draw(Image.new("RGBA", (1, 1))).textlength(text, font=_font())


@lru_cache(maxsize=1024)  # a few kilobytes each: the frame times seen lately, every label
def _letters(text: str, start_x: float, start_y: float) -> tuple[Image.Image, int]:
    """The coverage of `text` drawn at (start_x, start_y) (the fractions of a pixel), on a
    tile whose top left lies `pad` pixels up and left of the drawing's whole-pixel origin."""
    font = _font()
    left, top, right, bottom = font.getbbox(text)
    pad = 2 + max(0, -int(np.floor(left)), -int(np.floor(top)))
    tile = Image.new("L", (int(np.ceil(right)) + 2 * pad + 2,
                           int(np.ceil(bottom)) + 2 * pad + 2), 0)
    ImageDraw.Draw(tile).text((pad + start_x, pad + start_y), text, fill=255, font=font)
    return tile, pad


def _paint(draw: ImageDraw.ImageDraw, x: float, y: float, text: str, colour) -> None:
    """`draw.text((x, y), text, fill=colour)` from the memoised coverage: the same pixels."""
    if not text:
        return
    whole_x, whole_y = int(x), int(y)
    tile, pad = _letters(text, x - whole_x, y - whole_y)
    draw.bitmap((whole_x - pad, whole_y - pad), tile, fill=colour)


class Hud:
    """Draws text panels on the window's framebuffer. It has its own shader library, so the
    renderer's release on a technique switch leaves it alone."""

    def __init__(self, gl):
        self.gl = gl
        self.ctx = gl.ctx
        self.program = ShaderLibrary(self.ctx).program("hud")
        self.vao = self.ctx.vertex_array(self.program, [])
        self.texture: moderngl.Texture | None = None
        self.shown: tuple[Row, ...] | None = None

    def draw(self, rows: list[Row], viewport: tuple[int, int], bottom: bool = False) -> None:
        """The rows on a panel in the top-left corner (`bottom`: the bottom-left one)."""
        rows = tuple(rows)
        if rows != self.shown:
            self._upload(render_text(tuple(row.line for row in rows)))
            self.shown = rows
        width, height = self.texture.size
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.gl.gl.glBindSampler(0, 0)  # the scene's sampler objects must not filter the HUD
        self.texture.use(location=0)
        self.program["u_text"].value = 0
        y = MARGIN if bottom else viewport[1] - MARGIN - height
        self.program["u_rect"].value = (MARGIN, y, width, height)
        self.program["u_viewport"].value = viewport
        self.vao.render(moderngl.TRIANGLES, vertices=6)
        self.ctx.disable(moderngl.BLEND)

    def _upload(self, image: np.ndarray) -> None:
        size = (image.shape[1], image.shape[0])
        data = gl_rows(image).tobytes()
        if self.texture is not None and self.texture.size == size:
            self.texture.write(data, alignment=1)
            return
        if self.texture is not None:
            release_screen_texture(self.gl, self.texture)
        self.texture = screen_texture(self.gl, size, data)  # llvmpipe's fast path (present)

    def release(self) -> None:
        if self.texture is not None:
            release_screen_texture(self.gl, self.texture)
        self.vao.release()
        self.program.release()
