"""The reference view: GPU | CPU reference | difference for the window's current state, side
by side, judged as `texlab compare` judges it: under the conformance model the reference is
the middle of each pixel's interval and the difference is the verdict per pixel
(app.compare.interval_heat_map); states without an interval model (anisotropy, perturbed
normals) keep the spec model's tolerance and heat map. The reference costs
tens of milliseconds per 10,000 pixels (its right part drawn by a second process,
app.ui.reference_helper), so the three are drawn at a reduced size when the window is larger
than REFERENCE_VIEW_SIZE, and the caption says so. An update should take
at most UPDATE_TARGET_MS: where they take longer (the lightmap room's intervals on a slow
machine), `Budget` draws the technique's next ones on fewer pixels, and the caption says
that too; an update that first built a texture's levels (read back from the GPU, once per
texture while the store lives: a technique's first; in the helper process, the first to
sample it there) is not taken as the measure of the next ones."""

from __future__ import annotations

import time

import numpy as np
from PIL import Image, ImageDraw

from app.compare import IntervalMetrics, hardware_mipmapped, heat_map, interval_heat_map, judge
from app.cpu import renderer as cpu
from app.cpu.sampling import TextureStore

REFERENCE_VIEW_SIZE = (320, 200)  # at most this many pixels per picture (width x height)
MODEL = "conformance"  # how the window judges the GPU (texlab compare's default)
CAPTION_HEIGHT = 18
UPDATE_TARGET_MS = 150.0  # issue 13's target for one update at REFERENCE_VIEW_SIZE
# The share of the target an update is sized for: the time per pixel varies a little from
# one update to the next.
HEADROOM = 0.85


class Budget:
    """Per technique, the share of the view's area its updates are drawn at: 1 until updates
    take longer than UPDATE_TARGET_MS, then the area that time per pixel allows (with
    HEADROOM), taken again after each update, so it grows back on a faster machine or a
    cheaper state, never past the whole size; the whole size again as soon as the last
    update's time per pixel says it fits (an update's time grows less than its pixels). One
    whole-size update over the target after one within it is taken for the machine's noise
    (another program's moment on a shared core): the view shrinks when the next is over too."""

    def __init__(self, target_ms: float = UPDATE_TARGET_MS):
        self.target_ms = target_ms
        self.shares: dict[str, float] = {}
        self.drawn: dict[str, tuple[int, int]] = {}  # the size of each one's last update
        self.over: set[str] = set()  # those whose last update at the whole size was over

    def size(self, name: str, full: tuple[int, int]) -> tuple[int, int]:
        """The size to draw technique `name` at: `full` scaled to its share of the area
        (the same aspect ratio, even sides as `reduced_size` gives)."""
        share = self.shares.get(name, 1.0)
        if share >= 1.0:
            return full
        scale = share ** 0.5
        return (max(2, int(full[0] * scale) & ~1), max(2, int(full[1] * scale) & ~1))

    def record(self, name: str, size: tuple[int, int], full: tuple[int, int],
               elapsed_ms: float, cold: bool = False) -> None:
        """An update of `name` at `size` took `elapsed_ms`: the share the next one gets. A
        `cold` update (one that read textures' levels back from the GPU and built them, once
        per texture while the store lives) says nothing of the next one's time: the share
        stays as it was."""
        self.drawn[name] = size
        if cold:
            return
        drawn = size[0] * size[1] / (full[0] * full[1])
        if elapsed_ms / drawn <= self.target_ms:  # the whole size in time, were the whole
            self.shares[name] = 1.0  # time in proportion to the pixels (it is less)
            self.over.discard(name)
        elif drawn >= 1.0 and name not in self.over:  # once: perhaps the machine's noise
            self.over.add(name)
        else:
            self.shares[name] = min(1.0, drawn * self.target_ms * HEADROOM / elapsed_ms)


def reduced_size(window: tuple[int, int], limit=REFERENCE_VIEW_SIZE) -> tuple[int, int]:
    """The window's aspect ratio, three pictures across its width, at most `limit`'s area
    each; even sides (the insets some techniques draw sit on even pixels)."""
    scale = min(1.0 / 3.0, (limit[0] * limit[1] / (window[0] * window[1])) ** 0.5)
    width = max(2, int(window[0] * scale) & ~1)
    height = max(2, int(window[1] * scale) & ~1)
    return width, height


def reference_view(renderer, technique, state, frame_at, size: tuple[int, int],
                   textures: TextureStore | None = None, budget: Budget | None = None,
                   helper=None):
    """(picture RGBA, caption): the three pictures of the state at `size`, drawn by
    `frame_at(size)`, with the verdict of texlab compare for them. `textures` keeps the
    textures' levels from one update to the next (a texture's key names its pixels, and the
    levels the GPU generates from them do not change), so only new textures are read back.
    With a `budget`, at the size it gives the technique, and the update's time recorded;
    with a `helper` (app.ui.reference_helper), the reference's right half drawn by its
    process."""
    start = time.perf_counter()
    full = size
    if budget is not None:
        size = budget.size(technique.name, full)
    textures = TextureStore() if textures is None else textures
    built = _built(textures, helper)
    draw_reference = cpu.render if helper is None else helper.render
    picture, caption = _view(renderer, technique, state, frame_at, size, full, textures,
                             draw_reference)
    if budget is not None:
        budget.record(technique.name, size, full, (time.perf_counter() - start) * 1000.0,
                      cold=_built(textures, helper) != built)
    return picture, caption


def _built(textures, helper) -> tuple[int, int]:
    """How many textures' levels each process has built: an update that built some, in
    this process or in the helper (which builds its own, the first time its part samples
    a texture), is cold."""
    return textures.built, 0 if helper is None else helper.built


def _view(renderer, technique, state, frame_at, size, full, textures, draw_reference):
    frame = frame_at(size)
    gpu = renderer.render(frame, size)
    read_back = {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)
                 if t not in textures}
    reference, bound, metrics = judge(renderer, technique.name, state, frame, size, gpu, MODEL,
                                      read_back, textures, draw_reference)
    verdict, where = ("PASS" if metrics.passed else "FAIL"), f"at {size[0]}x{size[1]}"
    if size != full:
        where += f" (reduced from {full[0]}x{full[1]}: an update within {UPDATE_TARGET_MS:.0f} ms)"
    if isinstance(metrics, IntervalMetrics):
        difference = interval_heat_map(gpu, reference)
        caption = (f"GPU | interval middle | verdict {where}: {verdict}, {metrics.pixels_over} "
                   f"pixels outside their interval, unconstrained {metrics.tie_share:.1%} (cap "
                   f"{bound.max_unconstrained:.0%})")
    else:
        difference = heat_map(gpu, reference, bound)
        caption = (f"GPU | CPU reference | difference {where}: {verdict}, max "
                   f"{max(metrics.max_lsb)} LSB outside ties, {metrics.within_1:.1%} within 1, "
                   f"ties {metrics.tie_share:.1%} (tolerance {bound.max_lsb} LSB)")
    return compose([gpu, reference.image, difference], caption), caption


def compose(pictures: list[np.ndarray], caption: str) -> np.ndarray:
    """Pictures side by side, 4 pixels apart, over a caption line; RGBA, row 0 on top."""
    height, width = pictures[0].shape[:2]
    gap = 4
    sheet = Image.new("RGBA", (len(pictures) * width + (len(pictures) - 1) * gap,
                               height + CAPTION_HEIGHT), (12, 12, 16, 230))
    for index, picture in enumerate(pictures):
        rgba = np.asarray(picture)
        if rgba.shape[2] == 3:
            rgba = np.concatenate([rgba, np.full((*rgba.shape[:2], 1), 255, np.uint8)], 2)
        opaque = rgba.copy()
        opaque[..., 3] = 255
        sheet.paste(Image.fromarray(opaque), (index * (width + gap), CAPTION_HEIGHT))
    ImageDraw.Draw(sheet).text((4, 3), caption, fill=(235, 235, 235))
    return np.asarray(sheet)
