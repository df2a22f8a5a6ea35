"""The gallery: every technique in its showcase states, one PNG each, and a contact sheet."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from app.errors import UsageError, warn
from app.imaging.io import write_json, write_picture, write_png
from app.progress import Progress
from app.techniques import TECHNIQUES, Inputs, Technique
from app.techniques.base import State, format_value

CONTACT_SHEET = "contact-sheet.png"
SHEET_COLUMNS = 3
SHEET_BACKGROUND = (16, 17, 21)


def caption(technique: Technique, state: State) -> str:
    """The technique and what differs from its default state."""
    default = technique.state()
    changed = [f"{k}={format_value(v)}" for k, v in state.items() if v != default[k]]
    return f"{technique.title}: {', '.join(changed) if changed else 'default'}"


def plan(techniques=TECHNIQUES, settings=()) -> list[tuple[Technique, dict, str]]:
    """(technique, state, file name) of every picture of the gallery, in order. `settings`
    ((option, value) pairs, as --set gives them) override the showcase states of every
    technique that has the option."""
    names = {option.name for technique in techniques for option in technique.options}
    unknown = [name for name, _ in settings if name not in names]
    if unknown:
        raise UsageError(f"gallery: no technique has an option {unknown[0]!r}")
    pictures = []
    for technique in techniques:
        own = {option.name for option in technique.options}
        overrides = {name: value for name, value in settings if name in own}
        for index, showcase in enumerate(technique.showcase, start=1):
            state = technique.state({**showcase, **overrides})
            pictures.append((technique, state, f"{technique.name}-{index:02d}.png"))
    return pictures


def file_names(techniques=TECHNIQUES, settings=()) -> list[str]:
    """The pictures render_gallery writes (its gallery.json index aside, which it renews)."""
    return [name for _, _, name in plan(techniques, settings)] + [CONTACT_SHEET]


def render_gallery(renderer, folder: Path, size: tuple[int, int], force: bool = False,
                   techniques=TECHNIQUES, user_texture=None, settings=()) -> list[Path]:
    folder = Path(folder)
    pictures = plan(techniques, settings)
    folder.mkdir(parents=True, exist_ok=True)
    progress = Progress("gallery", len(pictures))
    images, written, index = [], [], []
    for number, (technique, state, name) in enumerate(pictures):
        if number and technique is not pictures[number - 1][0]:
            renderer.release_all()  # as the window does: one technique's GL objects at a time
        reason = technique.unavailable(state, renderer.features)
        if reason:
            warn(f"gallery: {name} skipped, {technique.name} {reason}")
            progress.step(name)
            continue
        image = renderer.render(technique.frame(state, Inputs(size, 0.0, user_texture)), size)
        written.append(write_picture(folder / name, image, force))
        images.append((image, caption(technique, state)))
        index.append({"file": name, "technique": technique.name, "state": state})
        progress.step(name)
    written.append(write_png(folder / CONTACT_SHEET, contact_sheet(images), force))
    write_json(folder / "gallery.json", index, force=True)
    progress.done(f"{len(written)} files in {folder}")
    return written


def contact_sheet(images: list[tuple[np.ndarray, str]], columns: int = SHEET_COLUMNS,
                  thumb_width: int = 320) -> np.ndarray:
    """Thumbnails in a grid, each with its whole caption underneath, wrapped to its width."""
    font = _font(13)
    height, width = images[0][0].shape[:2]
    thumb = (thumb_width, round(height * thumb_width / width))
    pad, line_height = 8, 17
    draw = ImageDraw.Draw(Image.new("RGB", (1, 1)))
    captions = [_wrap(draw, text, font, thumb[0]) for _, text in images]
    text_height = 4 + line_height * max(len(lines) for lines in captions)
    rows = -(-len(images) // columns)
    sheet = Image.new("RGB", (pad + columns * (thumb[0] + pad),
                              pad + rows * (thumb[1] + text_height + pad)), SHEET_BACKGROUND)
    draw = ImageDraw.Draw(sheet)
    for number, ((image, _), lines) in enumerate(zip(images, captions, strict=True)):
        x = pad + (number % columns) * (thumb[0] + pad)
        y = pad + (number // columns) * (thumb[1] + text_height + pad)
        picture = Image.fromarray(image).convert("RGB").resize(thumb, Image.Resampling.BOX)
        sheet.paste(picture, (x, y))
        for row, line in enumerate(lines):
            draw.text((x, y + thumb[1] + 3 + row * line_height), line, fill=(220, 220, 220),
                      font=font)
    return np.asarray(sheet.convert("RGBA"))


def _font(size: int):
    try:
        return ImageFont.load_default(size)
    except TypeError:  # Pillow built without FreeType: the fixed bitmap font
        return ImageFont.load_default()


def _wrap(draw, text: str, font, width: int) -> list[str]:
    """`text` in lines no wider than `width` pixels, broken after spaces; a word longer than
    a line is cut where it must be."""
    lines, line = [], ""
    for word in text.replace(" ", " \0").split("\0"):
        if line and draw.textlength(line + word, font=font) > width:
            lines.append(line.rstrip())
            line = ""
        while draw.textlength(word, font=font) > width:
            cut = max(k for k in range(1, len(word) + 1)
                      if draw.textlength(word[:k], font=font) <= width)
            lines.append(word[:cut])
            word = word[cut:]
        line += word
    return [*lines, line.rstrip()] if line.strip() else lines
