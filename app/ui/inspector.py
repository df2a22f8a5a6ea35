"""The window's pixel inspector and reference view.

Click a pixel (or F2, then the arrow keys, Shift for 10 pixels) and a panel shows that pixel's
trace (app.probe): the reference's own steps, each a header that folds open with a click
(Enter opens or folds them all). With Dear ImGui (app.ui.trace_panel) the panel is an ImGui
window with the footprint inset in it; without, the same steps are drawn as text. The inset
draws the footprint of the pixel in texel space: the derivative parallelogram, the texels read
with their weights as dot sizes, and the anisotropic probes. In texture-mapping's
texture-space view the last scene pixel's footprint is drawn on the (u, v) plane itself. F3
shows GPU | reference | difference for the current state (app.ui.reference_view). Neither
runs the CPU reference on a model from a file of more than meshfile.REFERENCE_TRIANGLES
triangles: the panel and the reference view each say so in one line instead (the window
draws it all).

The crosshair, the plane's footprint and the reference view (and, without ImGui, the text
panel and the inset) are drawn with Pillow into one overlay picture over the scene (after the
copy to the screen, so screenshots never contain it) and re-drawn only when what it shows
changes. Both panels show the trace's own steps (`Step.title`, `.spec`, `.lines`), the very
strings `texlab probe` prints.

The inspector's keys are the arrows and Enter only: PageUp, PageDown and Home stay a tour's
(app.ui.tour) while the inspector is open, and a tour's Left and Right give way to the
crosshair.
"""

from __future__ import annotations

import json
import textwrap
import time

import numpy as np
from PIL import Image, ImageDraw

from app import meshfile
from app.compare import arithmetic_of, hardware_mipmapped
from app.core.scene import ImageTexture, gl_rows
from app.cpu import renderer as cpu
from app.cpu.sampling import TextureStore, image_levels
from app.gpu.renderer import read_rgba
from app.probe import Trace, probe_frame
from app.ui.hud import GREY, MARGIN, WHITE, YELLOW, Hud, render_text
from app.ui.keys import Binding, Layer
from app.ui.reference_helper import ReferenceHelper
from app.ui.reference_view import MODEL, Budget, reduced_size, reference_view

INSET = 168  # the footprint inset's side in pixels
CROSSHAIR = (255, 64, 200, 255)
TEXEL_DOT, SECOND_LEVEL_DOT, PROBE = (255, 215, 90, 255), (90, 220, 255, 255), (255, 64, 200, 255)
PANEL_SHARE = 0.55  # of the window's width, at most, for the panel (the HUD is on the left)
PIXELS_PER_CHARACTER = 7.0  # the HUD font's average advance
REFERENCE_VIEW_INTERVAL_S = 1.0
CLICK_SLOP = 3.0  # a press and release closer than this (pixels) is a click, not a drag


ARROWS = {"Left": (-1, 0), "Right": (1, 0), "Up": (0, -1), "Down": (0, 1)}


def _move(session, press) -> None:
    step = 10 if press.shift else 1
    dx, dy = ARROWS[press.key]
    session.inspector.move(dx * step, dy * step, session.size)


def _all(session, press) -> None:
    session.inspector.toggle_all()


KEYS = Layer("inspector", (  # while the inspector is on, before every other layer
    Binding(tuple(ARROWS), "move (Shift: 10)", _move, shown="arrows"),
    Binding(("Enter",), "opens or folds every step", _all),
    Binding((), "off", shown="F2"),  # F2 is the window's key: it turns the inspector on too
))


def summary(trace: Trace) -> str:
    """The panel's first line: the pixel, the reference's RGBA8 and the GPU's, the verdict."""
    return (f"pixel ({trace.pixel[0]}, {trace.pixel[1]}): reference {trace.reference}"
            + (f", GPU {trace.gpu} {trace.verdict.upper()}" if trace.gpu else ""))


def panel_lines(trace: Trace, open_steps: set[int],
                columns: int | None = None) -> list[tuple[str, tuple]]:
    """The trace as HUD lines (the panel without ImGui, and `texlab probe --picture`): one
    title per step, [+] folded, [-] open with its lines; with `columns`, long lines wrapped
    to that many characters."""
    lines = _panel_lines(trace, open_steps)
    if columns is None:
        return lines
    wrapped = []
    for text, colour in lines:
        indent = " " * (len(text) - len(text.lstrip()) + 2)
        wrapped += [(part, colour) for part in textwrap.wrap(
            text, columns, subsequent_indent=indent, drop_whitespace=False) or [text]]
    return wrapped


def _panel_lines(trace: Trace, open_steps: set[int]):
    lines = [(summary(trace), YELLOW)]
    for number, step in enumerate(trace.steps):
        is_open = number in open_steps
        lines.append((f" [{'-' if is_open else '+'}] {number + 1}. {step.title}",
                      WHITE if is_open else GREY))
        if is_open:
            lines.append((f"      [{step.spec}]", GREY))
            lines += [(f"      {line}", WHITE) for line in step.lines]
    lines.append((KEYS.hint(), GREY))
    return lines


class OverlayPicture(Hud):
    """A picture the size of the window, drawn over it with alpha (the HUD's program)."""

    def draw_picture(self, picture: np.ndarray, viewport: tuple[int, int], key) -> None:
        if key != self.shown:
            self._upload(picture)
            self.shown = key
        import moderngl

        width, height = self.texture.size
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        self.ctx.disable(moderngl.DEPTH_TEST)
        self.gl.gl.glBindSampler(0, 0)
        self.texture.use(location=0)
        self.program["u_text"].value = 0
        self.program["u_rect"].value = (0, viewport[1] - height, width, height)
        self.program["u_viewport"].value = viewport
        self.vao.render(moderngl.TRIANGLES, vertices=6)
        self.ctx.disable(moderngl.BLEND)


class Inspector:
    def __init__(self, gl=None):
        self.overlay = OverlayPicture(gl) if gl is not None else None  # None: pictures only
        self.on = False
        self.pixel: tuple[int, int] | None = None
        self.trace: Trace | None = None
        self.traced = None  # what the trace was made for
        self.device, self.textures, self.device_for = None, TextureStore(), None  # one state
        self.open_steps: set[int] = set()
        self.open_request: bool | None = None  # Enter: every step to open (True) or fold
        self.imgui = False  # an ImGui panel (app.ui.trace_panel) shows the trace and inset
        self.reference_on = False
        self.reference = None  # (picture, caption)
        self.referenced, self.referenced_at = None, 0.0
        self.reference_textures = TextureStore()  # the reference view's textures, kept
        self.reference_budget = Budget()  # its size per technique, to keep to its target
        self.reference_helper = None  # the process drawing its right half, from its first
        self.scene_footprint = None  # texture-mapping's last scene footprint, for its (u, v) view
        self.frame = None
        self.texture_space = False
        self.refusal = None  # the line saying the model is too big for the CPU reference

    # -- input -------------------------------------------------------------------------------

    def toggle(self, size) -> None:
        """F2: on (at the window's middle the first time) or off."""
        self.on = not self.on
        if self.on and self.pixel is None:
            self.pixel = (size[0] // 2, size[1] // 2)

    def toggle_reference(self) -> None:
        self.reference_on = not self.reference_on

    def close(self) -> None:
        """Ends the reference view's helper process."""
        if self.reference_helper is not None:
            self.reference_helper.close()

    def move(self, dx: int, dy: int, size) -> None:
        """The crosshair by (dx, dy) pixels, kept inside the window."""
        self.pixel = (min(max(self.pixel[0] + dx, 0), size[0] - 1),
                      min(max(self.pixel[1] + dy, 0), size[1] - 1))

    def toggle_all(self) -> None:
        """Enter: every step open, or every step folded where all are open already."""
        count = len(self.trace.steps) if self.trace else 0
        self.open_request = not (count and self.open_steps >= set(range(count)))
        self.open_steps = set(range(count)) if self.open_request else set()

    def click(self, x: int, y: int, size) -> None:
        if 0 <= x < size[0] and 0 <= y < size[1]:
            self.on, self.pixel = True, (x, y)

    # -- tracing -----------------------------------------------------------------------------

    def update(self, renderer, technique, state, frame, frame_at, target, size, view,
               split=None) -> None:
        """After the scene is drawn into `target` (and copied to the screen): trace the pixel
        and make the reference view again where what they show has changed. `view` holds the
        rest of what the picture depends on (camera orbit, split, time); `split`, the left
        half's (frame, state) of a split screen."""
        shown = (technique.name, tuple(sorted(state.items())), size, view)
        if self.pixel is not None:  # a window made smaller keeps its crosshair inside
            self.pixel = (min(self.pixel[0], size[0] - 1), min(self.pixel[1], size[1] - 1))
        traced_frame, traced_state = frame, state
        if split is not None and self.pixel is not None and self.pixel[0] < size[0] // 2:
            traced_frame, traced_state = split  # renderer.draw_split's left half
        self.frame = traced_frame
        self.refusal = refusal = meshfile.reference_refusal(technique.model,
                                                            "probe and reference view")
        if refusal is not None:
            self._refuse(refusal, shown)
        elif self.on and self.traced != (shown, self.pixel):
            said = self.traced is not None and _timeless(self.traced[0]) == _timeless(shown) \
                and self.traced[1] == self.pixel  # the same but for the animation's time
            gpu = read_rgba(target, size)
            if self.device_for != _timeless(shown):  # the levels stay while the state does
                self.device_for, self.textures = _timeless(shown), TextureStore()
                self.device = cpu.Device(arithmetic_of(MODEL), renderer.max_anisotropy,
                                         {t.key: renderer.texture_levels(t)
                                          for t in hardware_mipmapped(traced_frame)})
            self.trace = probe_frame(traced_frame, size, self.pixel, self.device,
                                     technique.name, traced_state, MODEL, view[-1], gpu,
                                     self.textures)
            self.traced = (shown, self.pixel)
            if technique.name == "texture-mapping" and traced_state.get("view") == "scene" \
                    and self.trace.footprints:
                self.scene_footprint = self.trace.footprints[0]
            if not said:  # what the panel shows, for scripts (once, not every animated frame)
                print("inspector: " + json.dumps({"pixel": list(self.pixel), "steps": [
                    [step.title, *step.lines] for step in self.trace.steps]}), flush=True)
        if refusal is None and self.reference_on and self.referenced != shown \
                and not self._reference_fresh(shown):
            if self.reference_helper is None:  # it starts while this first update draws alone
                self.reference_helper = ReferenceHelper()
            self.reference = reference_view(renderer, technique, state, frame_at,
                                            reduced_size(size), self.reference_textures,
                                            self.reference_budget, self.reference_helper)
            self.referenced, self.referenced_at = shown, time.perf_counter()
            print(f"reference view: {self.reference[1]}", flush=True)
        renderer.ctx.screen.use()
        self.texture_space = technique.name == "texture-mapping" and \
            state.get("view") == "texture-space"

    def _refuse(self, refusal: str, shown) -> None:
        """A model too big for the CPU reference: the trace and the reference view are its
        one line, said once on stdout (where their results would be) when first asked."""
        still = _timeless(shown)  # an animation's time changes nothing here
        if self.on and (self.traced is None or self.trace is not None
                        or (_timeless(self.traced[0]), self.traced[1]) != (still, self.pixel)):
            if self.traced is None or self.trace is not None \
                    or _timeless(self.traced[0]) != still:
                print(f"inspector: {refusal}", flush=True)
            self.trace, self.traced = None, (shown, self.pixel)
        if self.reference_on and (self.referenced is None or self.reference[1] != refusal
                                  or _timeless(self.referenced) != still):
            print(f"reference view: {refusal}", flush=True)
            self.reference = (caption_sheet(refusal), refusal)
            self.referenced, self.referenced_at = shown, time.perf_counter()

    def _reference_fresh(self, shown) -> bool:
        """While only the animation's time moves on, the reference view is made again at most
        every REFERENCE_VIEW_INTERVAL_S: it costs a CPU reference picture each time."""
        return self.referenced is not None and _timeless(self.referenced) == _timeless(shown) \
            and time.perf_counter() - self.referenced_at < REFERENCE_VIEW_INTERVAL_S

    # -- drawing -----------------------------------------------------------------------------

    def draw(self, size) -> None:
        if not (self.on or self.reference_on):
            return
        key = (size, self.on, self.pixel, self.traced, self.reference_on, self.referenced,
               tuple(sorted(self.open_steps)), self.imgui, self.texture_space)
        if key != self.overlay.shown:
            picture = self.picture(size)
        else:
            picture = None
        self.overlay.draw_picture(picture, size, key)

    def picture(self, size) -> np.ndarray:
        """The overlay: RGBA of the window's size, transparent where the scene shows."""
        width, height = size
        sheet = Image.new("RGBA", size, (0, 0, 0, 0))
        if self.reference_on and self.reference is not None:
            composite = Image.fromarray(self.reference[0])
            sheet.alpha_composite(composite, (0, max(0, height - composite.height)))
        if self.on and self.pixel is not None:
            draw = ImageDraw.Draw(sheet)
            draw_crosshair(draw, self.pixel)
            if self.texture_space and self.scene_footprint is not None:
                self.footprint_on_plane(draw, self.scene_footprint, size)
            if self.trace is None and self.refusal is not None:  # the model is too big
                panel = Image.fromarray(render_text(((self.refusal, YELLOW),)))
                sheet.alpha_composite(panel, (MARGIN, MARGIN))
            if self.trace is not None and not self.imgui:  # else the ImGui panel has them
                columns = max(40, int(width * PANEL_SHARE / PIXELS_PER_CHARACTER))
                panel = Image.fromarray(render_text(tuple(panel_lines(
                    self.trace, self.open_steps, columns))))
                if panel.height > height - 2 * MARGIN:
                    panel = panel.crop((0, 0, panel.width, height - 2 * MARGIN))
                right = max(0, width - panel.width - MARGIN)
                covers_pixel = right - MARGIN <= self.pixel[0] and \
                    self.pixel[1] <= panel.height + MARGIN
                sheet.alpha_composite(panel, (MARGIN if covers_pixel else right, MARGIN))
                inset = self.inset()
                if inset is not None:
                    sheet.alpha_composite(inset, (MARGIN, max(0, height - INSET - MARGIN)))
        return np.asarray(sheet)

    def _texture(self, key: str):
        def search(frame):
            for draw in frame.draws:
                for unit in draw.material.units:
                    if unit.texture.key == key:
                        return unit.texture
            for inset in frame.insets:
                found = search(inset.frame)
                if found is not None:
                    return found
            return None

        return search(self.frame) if self.frame is not None else None

    def inset(self):
        """The first unit's footprint in texel space, or None where no texels were read."""
        footprint = next((f for f in self.trace.footprints if f["texels"]), None)
        if footprint is None:
            return None
        texture = self._texture(footprint["texture"])
        if not isinstance(texture, ImageTexture):
            return None
        return footprint_picture(footprint, image_levels(texture))

    def footprint_on_plane(self, draw, footprint, size) -> None:
        """The footprint on texture-mapping's (u, v) plane: its plane's world coordinates are
        (s, t), so the plane's transform carries them to the window."""
        plane = self.frame.draws[0]
        mvp = np.array(self.frame.mvp(plane, size), dtype=np.float64)

        def to_window(st):
            clip = mvp @ np.array([st[0], st[1], 0.0, 1.0])
            ndc = clip[:2] / clip[3]
            return ((ndc[0] + 1) * 0.5 * size[0], (1 - ndc[1]) * 0.5 * size[1])

        st, ddx, ddy = (np.asarray(footprint[k], dtype=np.float64) for k in ("st", "ddx", "ddy"))
        corners = [st + (sx * ddx + sy * ddy) / 2 for sx, sy in ((-1, -1), (1, -1), (1, 1),
                                                                (-1, 1))]
        draw.polygon([to_window(c) for c in corners], outline=TEXEL_DOT)
        centre = to_window(st)
        # A ring around it: at this view's scale a footprint is often smaller than a pixel.
        draw.ellipse([centre[0] - 6, centre[1] - 6, centre[0] + 6, centre[1] + 6],
                     outline=TEXEL_DOT)
        draw.ellipse([centre[0] - 1, centre[1] - 1, centre[0] + 1, centre[1] + 1],
                     fill=CROSSHAIR)


def caption_sheet(caption: str) -> np.ndarray:
    """The reference view's place when it does not run: its caption line alone (RGBA)."""
    from app.ui.reference_view import CAPTION_HEIGHT

    width = 8 + int(len(caption) * PIXELS_PER_CHARACTER)
    sheet = Image.new("RGBA", (width, CAPTION_HEIGHT), (12, 12, 16, 230))
    ImageDraw.Draw(sheet).text((4, 3), caption, fill=YELLOW + (255,))
    return np.asarray(sheet)


def _timeless(shown):
    """What the picture shows but the time (the last of `view`, the last of `shown`)."""
    return (*shown[:-1], shown[-1][:-1])


def draw_crosshair(draw: ImageDraw.ImageDraw, pixel) -> None:
    """Four ticks around the pixel and a box one pixel out from it: the pixel stays visible."""
    x, y = pixel
    ticks = (((x - 12, y), (x - 3, y)), ((x + 3, y), (x + 12, y)),
             ((x, y - 12), (x, y - 3)), ((x, y + 3), (x, y + 12)))
    for width, colour in ((4, (0, 0, 0, 255)), (2, CROSSHAIR)):  # dark edges: seen on any texture
        for a, b in ticks:
            draw.line([a, b], fill=colour, width=width)
    draw.rectangle([x - 1, y - 1, x + 1, y + 1], outline=CROSSHAIR)


def _nearest_copy(point, centre, size):
    period = np.asarray(size, dtype=np.float64)
    return point + np.round((centre - point) / period) * period


def footprint_picture(footprint: dict, levels) -> Image.Image:
    """INSET x INSET pixels of texel space around the footprint, in the texels of the first
    level read: the texels as they are, their grid, the derivative parallelogram (centre
    (u, v), sides d(u, v)/dx and d(u, v)/dy), a dot per texel read (area by weight; a second
    level's texels in blue), and the anisotropic probes as magenta crosses."""
    texels = footprint["texels"]
    level = min(t["level"] for t in texels)
    width, height = levels.size(level)
    st = np.asarray(footprint["st"], dtype=np.float64)
    centre = st * (width, height)
    ddx = np.asarray(footprint["ddx"]) * (width, height)
    ddy = np.asarray(footprint["ddy"]) * (width, height)
    scales = {t["level"]: np.array((width, height)) / levels.size(t["level"]) for t in texels}
    # A wrapped texel is drawn at its copy nearest the footprint (REPEAT's, in effect).
    points = [_nearest_copy(np.array((t["i"] + 0.5, t["j"] + 0.5)) * scales[t["level"]],
                            centre, (width, height)) for t in texels]
    points += [centre + (sx * ddx + sy * ddy) / 2 for sx in (-1, 1) for sy in (-1, 1)]
    points += [np.asarray(p["st"]) * (width, height) for p in footprint["probes"]]
    spread = max(4.0, 2.0 * float(np.max(np.abs(np.array(points) - centre))) + 2.0)
    pixels_per_texel = INSET / spread
    low = centre - spread / 2

    def at(point):  # texel space (v up) to inset pixels (y down)
        return ((point[0] - low[0]) * pixels_per_texel,
                INSET - (point[1] - low[1]) * pixels_per_texel)

    # The texels under the inset, repeated as REPEAT would (the dots say what was read).
    first_i, first_j = int(np.floor(low[0])), int(np.floor(low[1]))
    count = int(np.ceil(spread)) + 1
    i, j = np.meshgrid(np.arange(first_i, first_i + count), np.arange(first_j, first_j + count))
    planes = levels.texels[level].gather((i % width).ravel(), (j % height).ravel())
    block = np.full((count * count, 4), 255, dtype=np.uint8)
    block[:, :3] = (planes[:3] if len(planes) >= 3 else planes[:1].repeat(3, axis=0)).T
    block = gl_rows(block.reshape(count, count, 4))  # row 0 on top: the highest j
    side = count * pixels_per_texel
    picture = Image.new("RGBA", (INSET, INSET), (12, 12, 16, 230))
    texels_image = Image.fromarray(block).resize((max(1, round(side)),) * 2, Image.NEAREST)
    x0, y0 = at((first_i, first_j + count))
    picture.paste(texels_image, (round(x0), round(y0)))
    draw = ImageDraw.Draw(picture)
    if pixels_per_texel >= 6:
        for k in range(count + 1):
            gx, _ = at((first_i + k, 0))
            _, gy = at((0, first_j + k))
            draw.line([(gx, 0), (gx, INSET)], fill=(60, 60, 70, 255))
            draw.line([(0, gy), (INSET, gy)], fill=(60, 60, 70, 255))
    corners = [centre + (sx * ddx + sy * ddy) / 2 for sx, sy in ((-1, -1), (1, -1), (1, 1),
                                                                (-1, 1))]
    draw.polygon([at(c) for c in corners], outline=(255, 255, 255, 255))
    for texel, point in zip(texels, points, strict=False):
        radius = max(1.0, np.sqrt(texel["weight"]) * pixels_per_texel * 0.45)
        x, y = at(point)
        colour = TEXEL_DOT if texel["level"] == level else SECOND_LEVEL_DOT
        draw.ellipse([x - radius, y - radius, x + radius, y + radius], outline=(0, 0, 0, 255),
                     fill=colour)
    for probe in footprint["probes"]:
        x, y = at(np.asarray(probe["st"]) * (width, height))
        draw.line([(x - 4, y - 4), (x + 4, y + 4)], fill=PROBE, width=2)
        draw.line([(x - 4, y + 4), (x + 4, y - 4)], fill=PROBE, width=2)
    draw.text((4, 2), f"unit {footprint['unit']}, level {level} ({width}x{height})",
              fill=(235, 235, 235, 255))
    return picture


def trace_picture(trace: Trace, frame, gpu: np.ndarray) -> np.ndarray:
    """The GPU's picture with the inspector over it, every step open: `texlab probe
    --picture`, the README's trace."""
    inspector = Inspector()
    inspector.on, inspector.pixel, inspector.trace, inspector.frame = True, trace.pixel, \
        trace, frame
    inspector.open_steps = set(range(len(trace.steps)))
    scene = Image.fromarray(gpu).convert("RGBA")
    draw_crosshair(ImageDraw.Draw(scene), trace.pixel)
    panel = Image.fromarray(render_text(tuple(panel_lines(trace, inspector.open_steps)[:-1])))
    inset = inspector.inset()
    below = INSET + MARGIN if inset is not None else 0
    sheet = Image.new("RGBA", (scene.width + MARGIN + panel.width,
                               max(scene.height + below, panel.height)), (12, 12, 16, 255))
    sheet.alpha_composite(scene, (0, 0))
    if inset is not None:
        sheet.alpha_composite(inset, (0, scene.height + MARGIN))
    sheet.alpha_composite(panel, (scene.width + MARGIN, 0))
    return np.asarray(sheet.convert("RGB"))
