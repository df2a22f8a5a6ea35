"""The normal-map studio's window: the panel (Dear ImGui, app.ui.imgui_layer), the photo and
its maps, and the lit preview, all following the sliders live.

Each frame: if a value changed, the maps are made again at preview resolution (on the path
app.studio.engine measured faster) and the preview is drawn again by the GPU renderer into
its own framebuffer; then the panels are drawn over the window. Screenshots (P, F12) read
the preview's framebuffer, so they never hold a panel; Shift+P saves the whole window.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import moderngl
import numpy as np
from PIL import Image

from app.errors import EXIT_OK, TexlabError
from app.gpu.renderer import GpuRenderer, read_rgba
from app.imaging.io import unique_path, write_picture
from app.studio.engine import PREVIEW_LONG_SIDE
from app.studio.live import Live
from app.studio.preview import METHOD_TITLES, METHODS, SHAPES, View
from app.studio.settings import outputs_for
from app.tools.normalmap import BANDS, MAX_DENOISE, height_from_image
from app.tools.preview import grey_rgba
from app.ui.window import glfw_window

PANEL_WIDTH = 360
ITEM_WIDTH = 170  # sliders' width in the panel: their labels fit beside them
STRIP_HEIGHT = 190  # the photo and its three maps, side by side above the preview
PREVIEW_ONLY = {"height_scale"}  # no part of the maps: only the preview is drawn again
STATUS_HEIGHT = 80  # under the preview: its title bar and the status lines
FLAT = "every band's weight is 0: the normal map would be flat"
IDLE_WAIT_S = 0.05  # nothing changing: wait for input instead of drawing flat out
SLIDERS = (  # name, label, low, high, format
    ("intensity", "intensity", 0.0, 10.0, "%.2f"),
    ("height_scale", "height scale (preview)", 0.0, 0.2, "%.2f"),
    ("sharpen", "sharpen", 0.0, 5.0, "%.2f"),
)
BAND_LABELS = {"fine": "fine", "medium": "medium", "large": "large",
               "very_large": "very large", "coarse": "coarse", "very_coarse": "very coarse"}
CHOICES = (  # recipe field, label, (value, shown), ...
    ("convention", "normals", (("opengl", "OpenGL (green up)"), ("directx", "DirectX"))),
    ("wrap", "edges", ((True, "wrap"), (False, "clamp"))),
    ("bits", "bits", ((8, "8"), (16, "16"))),
)


def run_window(image_path: Path, image: np.ndarray, stem: Path, args, save_maps) -> int:
    """`save_maps`: the Save button's writer (texlab studio's save: the normalmap command)."""
    with glfw_window(args.size, f"studio: {image_path.name}") as (glfw, window):
        studio = Studio(glfw, window, image_path, image, stem, args, save_maps)
        try:
            studio.loop()
        finally:
            studio.release()
    return EXIT_OK


class Studio:
    def __init__(self, glfw, window, image_path: Path, image: np.ndarray, stem: Path, args,
                 save_maps):
        from app.gpu.context import window_context
        from app.ui.imgui_layer import ImguiLayer, imgui

        self.imgui = imgui
        self.glfw, self.window = glfw, window
        self.gl = window_context()
        self.renderer = GpuRenderer(self.gl)
        self.image_path, self.stem_text = image_path, str(stem)
        self.shots_dir = Path(args.shots_dir)
        chosen = {"auto": None, "numpy": "numpy", "gpu": "GPU"}[args.maps_on]
        self.live = Live(self.renderer, height_from_image(image), chosen)
        self.textures: dict[str, moderngl.Texture] = {}
        self._show("photo", _photo_thumbnail(image))
        self.preview_fbo = None
        self.maps_stale = self.preview_stale = True
        self.update_ms = 0.0
        self.message = ""
        self.shot_requested = self.window_shot_requested = False
        self.settled = False  # the last frame's panels changed nothing, all input acted on
        self.save_requested = False
        self.save_maps = save_maps
        self.ready_said = False
        glfw.set_key_callback(window, self.on_key)
        self.layer = ImguiLayer(self.gl, glfw, window)  # after our own callbacks: in front
        print(self.live.maker.status, flush=True)

    # -- the loop --------------------------------------------------------------------------

    def loop(self) -> None:
        glfw = self.glfw
        while not glfw.window_should_close(self.window):
            if self.maps_stale or self.preview_stale or not self.settled:
                glfw.poll_events()
            else:
                glfw.wait_events_timeout(IDLE_WAIT_S)
            width, height = glfw.get_framebuffer_size(self.window)
            if width <= 0 or height <= 0:
                continue
            self.frame((width, height))
            glfw.swap_buffers(self.window)

    def frame(self, size) -> None:
        side = self.preview_side(size)
        started = time.perf_counter()
        changed = self.maps_stale or self.preview_stale
        if self.maps_stale:
            self.update_maps()
        if self.preview_stale or self.preview_fbo is None or self.preview_fbo.size != (side,) * 2:
            self.draw_preview(side)
        if changed:
            self.update_ms = (time.perf_counter() - started) * 1000.0
        if self.shot_requested and self.settled and not changed:
            # what the key was pressed after (a drag's last moves) is in the picture
            self.shot_requested = False
            self.screenshot(read_rgba(self.preview_fbo, self.preview_fbo.size), "studio")
        self.gl.ctx.screen.use()
        self.gl.ctx.viewport = (0, 0, *size)
        self.gl.ctx.clear(0.09, 0.09, 0.11)
        self.layer.new_frame()
        layout = self.panels(size, side)
        self.layer.render()
        self.settled = not (self.maps_stale or self.preview_stale or self.layer.input_pending)
        if self.window_shot_requested:  # the whole window, panels and all
            self.window_shot_requested = False
            self.screenshot(read_rgba(self.gl.ctx.screen, size), "studio-window")
        if not self.ready_said:
            self.ready_said = True
            print(f"studio ready: {size[0]}x{size[1]}; " + "; ".join(
                f"{name} at {x:.0f},{y:.0f} size {w:.0f}x{h:.0f}"
                for name, (x, y, w, h) in layout.items()), flush=True)

    @staticmethod
    def preview_side(size) -> int:
        room = min(size[0] - PANEL_WIDTH - 24, size[1] - STRIP_HEIGHT - STATUS_HEIGHT)
        return int(max(64, min(PREVIEW_LONG_SIDE, room)))

    # -- maps and preview ------------------------------------------------------------------

    def update_maps(self) -> None:
        self.maps_stale = False
        pictures = self.live.update_maps()
        if pictures is None:
            self.message = FLAT
            return
        if self.message == FLAT:
            self.message = ""
        for name in ("normal", "height", "cavity"):
            self._show(name, getattr(pictures, name))
        self.preview_stale = True

    def draw_preview(self, side: int) -> None:
        self.preview_stale = False
        size = (side, side)
        target = self.live.draw_preview(side)
        if self.preview_fbo is None or self.preview_fbo.size != size:
            self._release_preview()
            texture = self.gl.ctx.texture(size, 4)
            self.preview_fbo = self.gl.ctx.framebuffer([texture])
            self.textures["preview"] = texture
        self.gl.ctx.copy_framebuffer(self.preview_fbo, target)

    def _show(self, name: str, rgba: np.ndarray) -> None:
        """A picture for a panel (row 0 on top, as ImGui's (0, 0) is the top-left)."""
        size = (rgba.shape[1], rgba.shape[0])
        texture = self.textures.get(name)
        if texture is None or texture.size != size:
            if texture is not None:
                texture.release()
            texture = self.textures[name] = self.gl.ctx.texture(size, 4)
            texture.filter = moderngl.LINEAR, moderngl.LINEAR
        texture.write(np.ascontiguousarray(rgba).tobytes(), alignment=1)

    def _release_preview(self) -> None:
        if self.preview_fbo is not None:
            self.preview_fbo.release()
            self.textures.pop("preview").release()
            self.preview_fbo = None

    # -- the panels ------------------------------------------------------------------------

    def panels(self, size, side) -> dict:
        """Draw the three panels; returns where the controls a test drives are."""
        imgui = self.imgui
        fixed = (imgui.WindowFlags_.no_move | imgui.WindowFlags_.no_resize
                 | imgui.WindowFlags_.no_collapse | imgui.WindowFlags_.no_saved_settings)
        layout = {}
        self._place(0, 0, PANEL_WIDTH, size[1])
        imgui.begin("texlab studio", flags=fixed)
        self.settings_panel(layout)
        imgui.end()
        self._place(PANEL_WIDTH, 0, size[0] - PANEL_WIDTH, STRIP_HEIGHT)
        imgui.begin("photo and maps", flags=fixed | imgui.WindowFlags_.no_scrollbar)
        self.maps_strip()
        imgui.end()
        self._place(PANEL_WIDTH, STRIP_HEIGHT, size[0] - PANEL_WIDTH, size[1] - STRIP_HEIGHT)
        imgui.begin("preview", flags=fixed | imgui.WindowFlags_.no_scrollbar)
        layout["preview"] = self.preview_panel(side)
        imgui.end()
        return layout

    def _place(self, x, y, width, height) -> None:
        self.imgui.set_next_window_pos(self.imgui.ImVec2(x, y))
        self.imgui.set_next_window_size(self.imgui.ImVec2(width, height))

    def settings_panel(self, layout: dict) -> None:
        imgui = self.imgui
        recipe = self.live.settings.recipe
        width, height = self.live.maker.size
        imgui.text(f"{self.image_path.name}, live maps at {width}x{height}")
        imgui.push_item_width(ITEM_WIDTH)
        imgui.separator_text("height and slopes")
        for name, label, low, high, shown in SLIDERS:
            if name == "intensity":  # where a test's pointer finds the slider's frame
                corner = imgui.get_cursor_screen_pos()
                layout[name] = (corner.x, corner.y, imgui.calc_item_width(),
                                imgui.get_frame_height())
            changed, value = imgui.slider_float(label, self.live.settings.value(name), low, high,
                                                shown)
            if changed:
                self.change(name, value)
        changed, radius = imgui.slider_int("noise removal", recipe.denoise, 0, MAX_DENOISE)
        if changed:
            self.change("denoise", min(radius, MAX_DENOISE))
        changed, invert = imgui.checkbox("invert (darker = higher)", self.live.settings.invert)
        if changed:
            self.change("invert", invert)
        imgui.separator_text("detail bands (weights)")
        for name, radius in BANDS.items():
            width = "as it is" if radius == 0 else f"{2 * radius + 1} texels"
            changed, weight = imgui.slider_float(f"{BAND_LABELS[name]} ({width})",
                                                 self.live.settings.value(name), 0.0, 2.0, "%.2f")
            if changed:
                self.change(name, weight)
        imgui.separator_text("the maps")
        for name, label, options in CHOICES:
            imgui.text(label)
            for value, shown in options:
                imgui.same_line()
                if imgui.radio_button(f"{shown}##{name}", getattr(recipe, name) == value):
                    self.change(name, value)
        imgui.separator_text("preview")
        self.view_choices()
        imgui.separator_text("save")
        self.save_controls()
        imgui.pop_item_width()

    def view_choices(self) -> None:
        imgui = self.imgui
        disabled = self.live.view.method == "displacement"  # always the tessellated sphere
        imgui.text("shape")
        for shape in SHAPES:
            imgui.same_line()
            chosen = self.live.view.shape == shape and not disabled
            if imgui.radio_button(shape, chosen) and not disabled:
                self.look(shape=shape)
        for method in METHODS:
            if imgui.radio_button(METHOD_TITLES[method], self.live.view.method == method):
                self.look(method=method)
        imgui.text_disabled("drag: turn it; right-drag: move the light")

    def save_controls(self) -> None:
        imgui = self.imgui
        changed, text = imgui.input_text("save as", self.stem_text)
        if changed:
            self.stem_text = text
        command = self.live.settings.command(self.image_path, self.outputs(), self.on_gpu)
        imgui.text_wrapped(command)
        if imgui.button("copy command"):
            self.glfw.set_clipboard_string(self.window, command)
            self.message = "command copied"
        imgui.same_line()
        if imgui.button("save maps (Ctrl+S)") or self.save_requested:
            self.save_requested = False
            self.ask_to_save()
        if imgui.begin_popup_modal("replace?", None, imgui.WindowFlags_.always_auto_resize)[0]:
            taken = [str(path) for path in self.outputs().values() if path.exists()]
            imgui.text("These files exist already:\n" + "\n".join(taken))
            if imgui.button("replace them"):
                self.save(force=True)
                imgui.close_current_popup()
            imgui.same_line()
            if imgui.button("cancel"):
                self.message = "not saved"
                imgui.close_current_popup()
            imgui.end_popup()

    @property
    def on_gpu(self) -> bool:
        return self.live.maker.path == "GPU"

    def outputs(self) -> dict[str, Path]:
        return outputs_for(Path(self.stem_text or self.image_path.stem))

    def ask_to_save(self) -> None:
        if self.live.settings.flat():
            self.message = f"not saved: {FLAT}"
        elif any(path.exists() for path in self.outputs().values()):
            self.imgui.open_popup("replace?")
        else:
            self.save(force=False)

    def save(self, force: bool) -> None:
        stem = Path(self.stem_text or self.image_path.stem)
        try:
            written = self.save_maps(self.image_path, self.live.settings, stem, force,
                                     self.on_gpu)
        except TexlabError as error:
            self.message = f"not saved: {error}"
        else:
            self.message = "saved " + ", ".join(str(path) for path in written)
        finally:
            self.glfw.make_context_current(self.window)  # --gpu made its own context current
        print(self.message, flush=True)

    def maps_strip(self) -> None:
        imgui = self.imgui
        thumb = STRIP_HEIGHT - 50
        for index, (name, title) in enumerate((("photo", "photo"), ("height", "height"),
                                               ("normal", "normal"), ("cavity", "cavity"))):
            if index:
                imgui.same_line()
            imgui.begin_group()
            imgui.text(title)
            texture = self.textures.get(name)
            if texture is not None:
                width = thumb * texture.size[0] / max(texture.size)
                height = thumb * texture.size[1] / max(texture.size)
                imgui.image(self.layer.texture_ref(texture), imgui.ImVec2(width, height))
            imgui.end_group()

    def preview_panel(self, side: int) -> tuple:
        imgui = self.imgui
        origin = imgui.get_cursor_screen_pos()
        imgui.invisible_button("preview-area", imgui.ImVec2(side, side),
                               imgui.ButtonFlags_.mouse_button_left
                               | imgui.ButtonFlags_.mouse_button_right)
        if imgui.is_item_active():
            self.drag(origin, side)
        texture = self.textures.get("preview")
        if texture is not None:  # the framebuffer's row 0 is the bottom: flip v
            imgui.get_window_draw_list().add_image(
                self.layer.texture_ref(texture), origin,
                imgui.ImVec2(origin.x + side, origin.y + side),
                imgui.ImVec2(0, 1), imgui.ImVec2(1, 0))
        imgui.text_wrapped(f"{self.live.maker.status}; last update {self.update_ms:.0f} ms")
        if self.message:
            imgui.text_wrapped(self.message)
        return (origin.x, origin.y, side, side)

    def drag(self, origin, side: int) -> None:
        imgui = self.imgui
        io = imgui.get_io()
        if imgui.is_mouse_down(imgui.MouseButton_.right):
            x = (io.mouse_pos.x - origin.x) / side * 2.0 - 1.0
            y = 1.0 - (io.mouse_pos.y - origin.y) / side * 2.0
            self.look_at(self.live.view.lit_from(x, y))
        elif io.mouse_delta.x or io.mouse_delta.y:
            self.look_at(self.live.view.turned(io.mouse_delta.x, io.mouse_delta.y))

    # -- changes ---------------------------------------------------------------------------

    def change(self, name: str, value) -> None:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = max(value, 0)  # Ctrl+click types any number; the command takes none < 0
        self.live.settings = self.live.settings.with_value(name, value)
        if name in PREVIEW_ONLY:
            self.preview_stale = True
        else:
            self.maps_stale = True

    def look(self, **changes) -> None:
        from dataclasses import replace

        self.look_at(replace(self.live.view, **changes))

    def look_at(self, view: View) -> None:
        if view != self.live.view:
            self.live.view = view
            self.preview_stale = True

    def on_key(self, window, key, scancode, action, mods) -> None:
        glfw = self.glfw
        if action != glfw.PRESS:
            return
        if key == glfw.KEY_ESCAPE:
            glfw.set_window_should_close(window, True)
        elif key in (glfw.KEY_P, glfw.KEY_F12):
            if mods & glfw.MOD_SHIFT:
                self.window_shot_requested = True
            else:
                self.shot_requested = True
        elif key == glfw.KEY_S and mods & glfw.MOD_CONTROL:
            self.save_requested = True

    def screenshot(self, image, stem: str) -> None:
        try:
            self.shots_dir.mkdir(parents=True, exist_ok=True)
            path = write_picture(unique_path(self.shots_dir, stem, ".png"), image)
        except (OSError, TexlabError) as error:
            self.message = f"screenshot failed: {error}"
            print(f"texlab: screenshot failed: {error}", file=sys.stderr, flush=True)
            return
        self.message = f"screenshot: {path}"
        print(self.message, flush=True)

    def release(self) -> None:
        self.layer.release()
        self._release_preview()
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        self.live.release()
        self.renderer.release_all()


def _photo_thumbnail(image: np.ndarray) -> np.ndarray:
    """The photo as RGBA8 at most 512 on the long side (16-bit grey shown in 8 bits)."""
    rgba = grey_rgba(image) if image.ndim == 2 else image
    picture = Image.fromarray(rgba)
    picture.thumbnail((PREVIEW_LONG_SIDE, PREVIEW_LONG_SIDE), Image.Resampling.BOX)
    return np.asarray(picture)
