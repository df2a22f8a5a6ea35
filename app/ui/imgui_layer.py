"""Dear ImGui (imgui-bundle) drawn in texlab's glfw window through its moderngl context.

Why a moderngl renderer of ImGui's draw data, and not imgui-bundle's Python OpenGL backend:
that backend drives OpenGL through PyOpenGL, a second binding beside moderngl, with its own
view of the bound program, buffers and textures, and one more dependency. Here the widgets are
drawn like everything else in texlab: a program from shaders/ through the ShaderLibrary (so
`R` reloads it and a broken one reports shaders/imgui.frag:LINE), one vertex and one index
buffer, moderngl textures, all released by `release()` and provable gone with glIs*.

The layer is an overlay: draw the scene (and read any screenshot from it) first, then call
`render()`, which draws into the window's default framebuffer. It never touches an offscreen
target, so a screenshot can never contain it, like the HUD.

Input: create the layer after the window's own glfw callbacks are set. It puts its callbacks
in front of them. Every event goes to ImGui. A key goes on to the window's callback unless
a text field is being edited (a slider held by the mouse keeps no key), a click or a wheel
turn unless ImGui wants the mouse (the pointer is over a panel). Releases and cursor moves
always go on, so a drag the window started ends in the window. ImGui gets the events at its
next frame, and never a button change in the frame of the moves before it (see _hand_over).
A key that comes while ImGui has a click still to take (one that may open or close a text
field) is judged in the frame ImGui takes it; a frame that does not draw the layer calls
`idle()`, which judges every waiting key at once.
"""

from __future__ import annotations

import ctypes
import os
import string
from collections import deque

# imgui-bundle ships its own libglfw and, on import, points PYGLFW_LIBRARY at it. The window is
# made by the glfw package's library; import that first, and leave the environment as it was,
# so that child processes load the same library as before.
import glfw as _glfw  # noqa: F401
import moderngl
import numpy as np

from app.gpu.shaders import ShaderLibrary
from app.ui.present import release_screen_texture, screen_texture

_before = os.environ.get("PYGLFW_LIBRARY")
from imgui_bundle import imgui  # noqa: E402

if _before is None:
    os.environ.pop("PYGLFW_LIBRARY", None)

VERTEX_FORMAT = "2f 2f 4f1"  # ImDrawVert: pos, uv, col (RGBA bytes, normalised)
_NAMED_KEYS = {
    "TAB": "tab", "BACKSPACE": "backspace", "ENTER": "enter", "KP_ENTER": "keypad_enter",
    "ESCAPE": "escape", "INSERT": "insert", "DELETE": "delete", "SPACE": "space",
    "LEFT": "left_arrow", "RIGHT": "right_arrow", "UP": "up_arrow", "DOWN": "down_arrow",
    "PAGE_UP": "page_up", "PAGE_DOWN": "page_down", "HOME": "home", "END": "end",
    "MINUS": "minus", "PERIOD": "period", "COMMA": "comma",
    "LEFT_SHIFT": "left_shift", "RIGHT_SHIFT": "right_shift",
    "LEFT_CONTROL": "left_ctrl", "RIGHT_CONTROL": "right_ctrl",
    "LEFT_ALT": "left_alt", "RIGHT_ALT": "right_alt",
    "LEFT_SUPER": "left_super", "RIGHT_SUPER": "right_super",
}


def _bytes(vector, item_size: int) -> bytes:
    """An ImVector's contents."""
    return ctypes.string_at(vector.data_address(), vector.size() * item_size)


def key_map(glfw) -> dict[int, imgui.Key]:
    """glfw key code -> ImGui key, for the keys widgets use (text editing, navigation)."""
    names = {**{c: c.lower() for c in string.ascii_uppercase},
             **{d: f"_{d}" for d in string.digits},
             **{f"F{n}": f"f{n}" for n in range(1, 13)}, **_NAMED_KEYS}
    return {getattr(glfw, f"KEY_{name}"): getattr(imgui.Key, key) for name, key in names.items()}


class ImguiLayer:
    """One ImGui context, its renderer and its input, for one window.

    Per frame: `new_frame()`, the widget calls, then `render()` after the scene."""

    cache_widgets = True  # False: every frame's triangles drawn straight onto the picture

    def __init__(self, gl, glfw=None, window=None):
        self.gl, self.ctx = gl, gl.ctx
        self.glfw, self.window = glfw, window
        self.context = imgui.create_context()
        imgui.set_current_context(self.context)  # ImGui makes only the first one current
        self.io = imgui.get_io()
        self.io.set_ini_filename(None)  # no imgui.ini left in the user's folder
        self.io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        platform = imgui.get_platform_io()
        platform.renderer_texture_max_width = platform.renderer_texture_max_height = \
            self.ctx.info["GL_MAX_TEXTURE_SIZE"]
        self.shaders = ShaderLibrary(self.ctx)  # its own, like the HUD's
        self.program = self.shaders.program("imgui")
        self.vbo = self.ctx.buffer(reserve=1 << 16, dynamic=True)
        self.ibo = self.ctx.buffer(reserve=1 << 14, dynamic=True)
        self.vao = self.ctx.vertex_array(
            self.program, [(self.vbo, VERTEX_FORMAT, "in_position", "in_uv", "in_color")],
            index_buffer=self.ibo, index_element_size=imgui.INDEX_SIZE)
        self.quad = self.shaders.program("hud")  # puts the cached widgets over the picture
        self.quad_vao = self.ctx.vertex_array(self.quad, [])
        self.cache: moderngl.Framebuffer | None = None  # the widgets of the last frame drawn
        self.cached_key, self.cached_rect, self.cached_frames = None, None, 0
        self.textures: dict[int, moderngl.Texture] = {}  # ImTextureID (GL name) -> texture
        self.owned: set[int] = set()  # the ones ImGui asked for (font atlas pages)
        self.last_time = None
        self.previous = {}
        self.waiting = deque()  # (kind, io.add_..., args): events not yet handed to ImGui
        self.given = self.handed = 0  # events given to the layer, and handed on to ImGui
        self.held = deque()  # (events given up to it, forward): keys awaiting ImGui's verdict
        self.in_imgui = deque()  # (event number, queued, kind): handed, maybe not yet taken
        self.clicks = 0  # mouse button events given and not yet taken by ImGui
        if window is not None:
            self.keys = key_map(glfw)
            self._install_callbacks()

    # -- frames ----------------------------------------------------------------------------

    def new_frame(self, now: float | None = None) -> None:
        imgui.set_current_context(self.context)
        self._hand_over()
        if self.window is not None:
            width, height = self.glfw.get_window_size(self.window)
            fb_width, fb_height = self.glfw.get_framebuffer_size(self.window)
            now = self.glfw.get_time() if now is None else now
        else:  # headless (tests): the viewport of the current framebuffer
            fb_width, fb_height = width, height = self.ctx.fbo.size
            now = 0.0 if now is None else now
        self.io.display_size = imgui.ImVec2(width, height)
        # Mid-resize the window and framebuffer sizes can be read from two different moments
        # (1 x 1 against 900 x 700): a scale of hundreds rasterises the font that much larger
        # and overflows the atlas. Keep the last sane scale then.
        if width > 0 and height > 0 and 0.25 <= fb_width / width <= 8 and \
                0.25 <= fb_height / height <= 8:
            self.io.display_framebuffer_scale = imgui.ImVec2(fb_width / width, fb_height / height)
        elapsed = 1.0 / 60.0 if self.last_time is None else now - self.last_time
        self.io.delta_time = max(elapsed, 1e-4)  # ImGui asserts on a zero step
        self.last_time = now
        imgui.new_frame()
        self._judge(self._taken())

    def texture_ref(self, texture: moderngl.Texture) -> imgui.ImTextureRef:
        """An ImGui handle for a texture of ours, for imgui.image()."""
        self.textures[texture.glo] = texture
        return imgui.ImTextureRef(texture.glo)

    def render(self, framebuffer: moderngl.Framebuffer | None = None) -> None:
        """End the frame and draw it over what `framebuffer` holds: by default the window's
        (or, headless, the one in use).

        A frame whose draw data (vertices, indices, commands, display) is the last frame's,
        drawn only from ImGui's own textures, is not rasterised again: the widgets were drawn
        once into a texture of their bounding box, premultiplied, and that is put over the
        picture with one quad (on llvmpipe the panel's triangles cost about four times the
        quad). Any change, a hover, a drag, a new value, an atlas update, draws afresh."""
        imgui.set_current_context(self.context)
        imgui.render()
        draw_data = imgui.get_draw_data()
        updated = self._update_textures()
        scale = self.io.display_framebuffer_scale
        fb_width = int(draw_data.display_size.x * scale.x)
        fb_height = int(draw_data.display_size.y * scale.y)
        if fb_width <= 0 or fb_height <= 0:
            return
        target = framebuffer or self.ctx.screen or self.ctx.fbo
        key = None if updated or not self.cache_widgets else \
            self._signature(draw_data, fb_width, fb_height)
        if key is None or key != self.cached_key:
            self.cached_key = None
            rect = None if key is None else self._bounds(draw_data, scale, fb_width, fb_height)
            if rect is None:  # an image of the caller's (its texels may change), or nothing
                self._rasterise(draw_data, target, (0, 0), fb_width, fb_height)
                return
            self._cache_target(rect[2:]).clear(0.0, 0.0, 0.0, 0.0)
            self._rasterise(draw_data, self.cache, rect[:2], fb_width, fb_height)
            self.cached_key, self.cached_rect = key, rect
        else:
            self.cached_frames += 1
        self._composite(target, fb_width, fb_height)

    def _rasterise(self, draw_data, framebuffer, corner, fb_width, fb_height) -> None:
        """ImGui's triangles into `framebuffer`, whose pixel (0, 0) is the display's
        framebuffer pixel `corner` (x from the left, y from the bottom)."""
        framebuffer.use()
        self.ctx.viewport = (-corner[0], -corner[1], fb_width, fb_height)
        self.ctx.enable(moderngl.BLEND)
        # straight alpha for colour, and the destination's alpha kept meaningful
        self.ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                               moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.gl.gl.glBindSampler(0, 0)  # the scene's sampler objects must not filter widgets
        origin, scale = draw_data.display_pos, self.io.display_framebuffer_scale
        self.program["u_display"].value = (origin.x, origin.y, draw_data.display_size.x,
                                           draw_data.display_size.y)
        self.program["u_texture"].value = 0
        for commands in draw_data.cmd_lists:
            self._upload(commands)
            for command in commands.cmd_buffer:
                self._draw(command, origin, scale, fb_height, corner)
        self.ctx.scissor = None
        self.ctx.disable(moderngl.BLEND)

    def _signature(self, draw_data, fb_width, fb_height):
        """What the frame's pixels follow from, or None where they may change without it (a
        command drawing a texture that is not ImGui's own)."""
        lists = []
        for commands in draw_data.cmd_lists:
            cells = []
            for command in commands.cmd_buffer:
                if command.tex_ref.get_tex_id() not in self.owned:
                    return None
                clip = command.clip_rect
                cells.append((clip.x, clip.y, clip.z, clip.w, command.tex_ref.get_tex_id(),
                              command.elem_count, command.idx_offset, command.vtx_offset))
            lists.append((_bytes(commands.vtx_buffer, imgui.VERTEX_SIZE),
                          _bytes(commands.idx_buffer, imgui.INDEX_SIZE), tuple(cells)))
        origin, size = draw_data.display_pos, draw_data.display_size
        return (fb_width, fb_height, origin.x, origin.y, size.x, size.y, tuple(lists))

    def _bounds(self, draw_data, scale, fb_width, fb_height):
        """The framebuffer pixels the vertices cover, (x, y from the bottom, width, height),
        or None where there are none."""
        corners = []
        for commands in draw_data.cmd_lists:
            if commands.vtx_buffer.size():
                vertices = np.frombuffer(_bytes(commands.vtx_buffer, imgui.VERTEX_SIZE),
                                         np.float32).reshape(-1, imgui.VERTEX_SIZE // 4)
                corners += [vertices[:, :2].min(axis=0), vertices[:, :2].max(axis=0)]
        if not corners:
            return None
        origin = np.array([draw_data.display_pos.x, draw_data.display_pos.y])
        pixels = (np.array(corners) - origin) * np.array([scale.x, scale.y])
        x0, y0 = np.maximum(np.floor(pixels.min(axis=0)).astype(int) - 1, 0)
        x1, y1 = np.minimum(np.ceil(pixels.max(axis=0)).astype(int) + 1, (fb_width, fb_height))
        if x1 <= x0 or y1 <= y0:
            return None
        return int(x0), int(fb_height - y1), int(x1 - x0), int(y1 - y0)

    def _cache_target(self, size) -> moderngl.Framebuffer:
        if self.cache is None or self.cache.size != tuple(size):
            self._release_cache()
            # stored BGRA and put on with six vertices: llvmpipe's fast path (app.ui.present)
            self.cache = self.ctx.framebuffer([screen_texture(self.gl, tuple(size))])
        return self.cache

    def _composite(self, target, fb_width, fb_height) -> None:
        """The cached widgets over `target`: premultiplied colour, alpha as ImGui's blend."""
        target.use()
        self.ctx.viewport = (0, 0, fb_width, fb_height)
        self.ctx.enable(moderngl.BLEND)
        self.ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.gl.gl.glBindSampler(0, 0)
        self.cache.color_attachments[0].use(location=0)
        self.quad["u_text"].value = 0
        self.quad["u_rect"].value = self.cached_rect
        self.quad["u_viewport"].value = (fb_width, fb_height)
        self.quad_vao.render(moderngl.TRIANGLES, vertices=6)
        self.ctx.disable(moderngl.BLEND)

    def _release_cache(self) -> None:
        if self.cache is not None:
            colour = self.cache.color_attachments[0]
            self.cache.release()
            release_screen_texture(self.gl, colour)
            self.cache, self.cached_key = None, None

    def _upload(self, commands) -> None:
        for buffer, data in ((self.vbo, _bytes(commands.vtx_buffer, imgui.VERTEX_SIZE)),
                             (self.ibo, _bytes(commands.idx_buffer, imgui.INDEX_SIZE))):
            if len(data) > buffer.size:
                buffer.orphan(max(len(data), 2 * buffer.size))
            buffer.write(data)

    def _draw(self, command, origin, scale, fb_height, corner=(0, 0)) -> None:
        # clip rectangles are in display pixels, y down; the scissor box is in framebuffer
        # pixels from the bottom-left corner, less `corner` (the cache's place)
        x0 = (command.clip_rect.x - origin.x) * scale.x
        y0 = (command.clip_rect.y - origin.y) * scale.y
        x1 = (command.clip_rect.z - origin.x) * scale.x
        y1 = (command.clip_rect.w - origin.y) * scale.y
        if x1 <= x0 or y1 <= y0 or command.elem_count == 0:
            return
        left, bottom = int(x0) - corner[0], int(fb_height - y1) - corner[1]
        width, height = int(x1 - x0) + min(left, 0), int(y1 - y0) + min(bottom, 0)
        if width <= 0 or height <= 0:
            return
        self.ctx.scissor = (max(left, 0), max(bottom, 0), width, height)
        texture = self.textures.get(command.tex_ref.get_tex_id())
        if texture is None:
            return  # an image whose texture was never handed over through texture_ref()
        texture.use(location=0)
        self.vao.render(moderngl.TRIANGLES, vertices=command.elem_count, first=command.idx_offset)

    # -- ImGui's own textures (the font atlas, ImGui 1.92's dynamic texture protocol) -----

    def _update_textures(self) -> bool:
        """ImGui's requests for its textures carried out; whether there were any."""
        done = False
        for data in imgui.get_platform_io().textures:
            if data.status == imgui.ImTextureStatus.want_create:
                self._create_texture(data)
            elif data.status == imgui.ImTextureStatus.want_updates:
                self._update_texture(data)
            elif data.status == imgui.ImTextureStatus.want_destroy and data.unused_frames > 0:
                self._destroy_texture(data)
            else:
                continue
            done = True
        return done

    def _create_texture(self, data) -> None:
        pixels = data.get_pixels_array()  # RGBA32, row 0 = v 0: uploaded as is
        texture = self.ctx.texture((data.width, data.height), 4, pixels.tobytes(), alignment=1)
        texture.filter = moderngl.LINEAR, moderngl.LINEAR  # ImGui's baked lines expect bilinear
        texture.repeat_x = texture.repeat_y = False
        self.textures[texture.glo] = texture
        self.owned.add(texture.glo)
        data.set_tex_id(texture.glo)
        data.status = imgui.ImTextureStatus.ok

    def _update_texture(self, data) -> None:
        texture = self.textures[data.get_tex_id()]
        pixels = data.get_pixels_array().reshape(data.height, data.width, 4)
        for rect in data.updates:
            block = pixels[rect.y:rect.y + rect.h, rect.x:rect.x + rect.w]
            texture.write(np.ascontiguousarray(block).tobytes(),
                          viewport=(rect.x, rect.y, rect.w, rect.h), alignment=1)
        data.status = imgui.ImTextureStatus.ok

    def _destroy_texture(self, data) -> None:
        glo = data.get_tex_id()
        self.owned.discard(glo)
        texture = self.textures.pop(glo, None)
        if texture is not None:
            texture.release()
        data.set_tex_id(0)
        data.status = imgui.ImTextureStatus.destroyed

    # -- input -----------------------------------------------------------------------------

    def _install_callbacks(self) -> None:
        glfw, window = self.glfw, self.window
        for name, setter, callback in (
                ("key", glfw.set_key_callback, self.on_key),
                ("char", glfw.set_char_callback, self.on_char),
                ("mouse_button", glfw.set_mouse_button_callback, self.on_mouse_button),
                ("cursor", glfw.set_cursor_pos_callback, self.on_cursor),
                ("cursor_enter", glfw.set_cursor_enter_callback, self.on_cursor_enter),
                ("scroll", glfw.set_scroll_callback, self.on_scroll),
                ("focus", glfw.set_window_focus_callback, self.on_focus)):
            self.previous[name] = (setter, setter(window, callback))

    def _forward(self, name: str, *args) -> None:
        callback = self.previous.get(name, (None, None))[1]
        if callback is not None:
            callback(*args)

    @property
    def wants_keyboard(self) -> bool:
        """A text field is being typed into, as ImGui's last frame left it: only then are the
        keys ImGui's. Not want_capture_keyboard, which holds while any widget is active (a
        slider whose release is still on its way), nor want_text_input, which follows a
        frame later."""
        g = self.context
        return g.active_id != 0 and g.input_text_state.id_ == g.active_id

    def _key(self, after_click: bool, forward) -> None:
        """Forward a key (or character) to the window unless ImGui takes it: now, unless a
        click before it is still to be taken (it may open a text field), else in the frame
        that takes the key (see new_frame). Keys alone never wait: a burst of them would go
        at ImGui's pace, a few a frame."""
        if self.held or after_click:
            self.held.append((self.given, forward))
        elif not self.wants_keyboard:
            forward()

    def _taken(self) -> int:
        """The number of the last event ImGui has taken from its queue: its frame takes them
        in order, from the front (an event that repeated the state before never queued)."""
        untaken = self.context.input_events_queue.size()
        taken = sum(queued for _, queued, _ in self.in_imgui) - untaken
        last = self.handed - len(self.in_imgui)
        while self.in_imgui and (taken > 0 or not self.in_imgui[0][1]):
            number, queued, kind = self.in_imgui.popleft()
            taken -= queued
            self.clicks -= kind == "button"
            last = number
        return last

    def _judge(self, taken: int) -> None:
        """The held keys up to event `taken`, by the state ImGui takes them in: a key that
        came with a click into a field waits for the frame that takes it, and is the field's;
        one typed after the field's Return is the window's again."""
        while self.held and self.held[0][0] <= taken:
            forward = self.held.popleft()[1]
            if not self.wants_keyboard:
                forward()

    def idle(self) -> None:
        """A frame without the layer (the panel hidden): every event goes on to ImGui's queue
        for when it is drawn again, and every waiting key is judged now."""
        while self.waiting:
            self._hand(self.waiting.popleft())
        self._judge(self.given)

    @property
    def wants_mouse(self) -> bool:
        return self.io.want_capture_mouse

    @property
    def input_pending(self) -> bool:
        """Events ImGui has not acted on yet: it spreads a frame's events (a press and its
        release) over several frames, so that slow frames lose no click."""
        return bool(self.waiting) or not self.context.input_events_queue.empty()

    def _give(self, kind: str, add, *args) -> None:
        self.waiting.append((kind, add, args))
        self.given += 1
        self.clicks += kind == "button"

    def _hand(self, event) -> None:
        kind, add, args = event
        before = self.context.input_events_queue.size()
        add(*args)
        self.handed += 1
        self.in_imgui.append((self.handed, self.context.input_events_queue.size() > before,
                              kind))

    def _hand_over(self) -> None:
        """Before ImGui's frame: the waiting events, up to a button change that follows a
        move. ImGui itself would take the two in one frame (its trickling splits a move
        after a button change, not a button change after a move), and a slider or a drag
        follows the pointer only while the button is down: where a frame is slow (softpipe
        draws the studio at 5 to 10 a second) a drag's last moves and its release come
        together, and the drag would end where the frame before left it. Nothing is handed
        over while ImGui still holds events of its own from such a split."""
        if not self.context.input_events_queue.empty():
            return
        moved = False
        while self.waiting:
            kind, add, args = self.waiting[0]
            if kind == "button" and moved:
                break
            self._hand(self.waiting.popleft())
            moved = moved or kind == "pos"

    def _update_modifiers(self) -> None:
        """Ctrl, Shift, Alt and Super as the keys are now: X11 gives a modifier key's own
        press without its flag (the state before the event), so ask glfw, for both keys."""
        glfw = self.glfw
        for modifier, keys in ((imgui.Key.mod_ctrl, ("LEFT_CONTROL", "RIGHT_CONTROL")),
                               (imgui.Key.mod_shift, ("LEFT_SHIFT", "RIGHT_SHIFT")),
                               (imgui.Key.mod_alt, ("LEFT_ALT", "RIGHT_ALT")),
                               (imgui.Key.mod_super, ("LEFT_SUPER", "RIGHT_SUPER"))):
            down = any(glfw.get_key(self.window, getattr(glfw, f"KEY_{k}")) == glfw.PRESS
                       for k in keys)
            self._give("key", self.io.add_key_event, modifier, down)

    def on_key(self, window, key, scancode, action, mods) -> None:
        glfw = self.glfw
        after_click = self.clicks > 0
        self._update_modifiers()
        if key in self.keys and action in (glfw.PRESS, glfw.RELEASE):
            self._give("key", self.io.add_key_event, self.keys[key], action == glfw.PRESS)
        self._key(after_click, lambda: self._forward("key", window, key, scancode, action,
                                                     mods))

    def on_char(self, window, codepoint) -> None:
        after_click = self.clicks > 0
        self._give("char", self.io.add_input_character, codepoint)
        self._key(after_click, lambda: self._forward("char", window, codepoint))

    def on_mouse_button(self, window, button, action, mods) -> None:
        self._update_modifiers()  # Ctrl+click makes a slider a text field
        if button < imgui.MouseButton_.count:
            self._give("button", self.io.add_mouse_button_event, button,
                       action == self.glfw.PRESS)
        if action != self.glfw.PRESS or not self.wants_mouse:
            self._forward("mouse_button", window, button, action, mods)

    def on_cursor(self, window, x, y) -> None:
        self._give("pos", self.io.add_mouse_pos_event, x, y)
        self._forward("cursor", window, x, y)

    def on_cursor_enter(self, window, entered) -> None:
        if not entered:  # gone: nothing under the pointer stays hovered
            self._give("pos", self.io.add_mouse_pos_event, -imgui.FLT_MAX, -imgui.FLT_MAX)
        self._forward("cursor_enter", window, entered)

    def on_scroll(self, window, dx, dy) -> None:
        self._give("wheel", self.io.add_mouse_wheel_event, dx, dy)
        if not self.wants_mouse:
            self._forward("scroll", window, dx, dy)

    def on_focus(self, window, focused) -> None:
        self._give("focus", self.io.add_focus_event, bool(focused))
        self._forward("focus", window, focused)

    # -- the end ---------------------------------------------------------------------------

    def release(self) -> None:
        """Give the window its own callbacks back, and free every GL object and the context."""
        for setter, callback in self.previous.values():
            setter(self.window, callback)
        self.previous.clear()
        self.waiting.clear()
        self.held.clear()
        self.in_imgui.clear()
        self.clicks = 0
        imgui.set_current_context(self.context)
        for data in imgui.get_platform_io().textures:
            if data.get_tex_id() in self.owned:
                self._destroy_texture(data)
        for glo in self.owned:
            self.textures[glo].release()
        self.owned.clear()
        self.textures.clear()  # the others (texture_ref) belong to their callers
        self.io.backend_flags &= ~imgui.BackendFlags_.renderer_has_textures
        self.gl.gl.glUseProgram(0)  # a current program is only flagged for deletion
        self._release_cache()
        self.quad_vao.release()
        self.vao.release()
        self.vbo.release()
        self.ibo.release()
        self.shaders.release()
        imgui.destroy_context(self.context)
