"""The interactive window (glfw, OpenGL 3.3 core): the same GPU renderer as the headless
commands, a HUD, and keys derived from the techniques' options.

What the window shows and what its keys do is a Session (app.ui.session), which needs
neither glfw nor a GL context; this module is the shell that feeds it glfw's events and draws
what it says.

Each frame is drawn into an offscreen framebuffer of the window's size and copied to the
window (app.ui.present), and the HUD goes on top. A screenshot reads that framebuffer, so it
is the very picture `texlab shot` renders for the same state, without the HUD.
"""

from __future__ import annotations

import sys
import time
from contextlib import contextmanager
from pathlib import Path

from app import phases
from app.errors import EXIT_OK, ShaderError, TexlabError, UsageError
from app.gpu.renderer import GpuRenderer, read_rgba
from app.imaging.io import unique_path, write_picture
from app.textures import fitted
from app.ui import warmup
from app.ui.hud import Hud, Kind, hud_rows
from app.ui.inspector import Inspector
from app.ui.present import Presenter
from app.ui.session import QUIT, RELOAD, SCREENSHOT, Session

ORBIT_TRIANGLES = 100_000  # a mesh bigger than this draws a sample of them while orbiting
PANEL_MIN_SIDE = 100  # pixels: a window dragged smaller than this shows no panel


class WindowUnavailable(Exception):
    """glfw could not open a window with an OpenGL 3.3 core context here."""


def run_window(technique, state, args, user_texture, make_app=None) -> int:
    """The window until it closes; `make_app` (default App) builds what runs in it."""
    with glfw_window(args.size, technique.title) as (glfw, window):
        phases.mark("window")  # glfw, the window and its OpenGL context
        app = (make_app or App)(glfw, window, technique, state, args, user_texture)
        phases.mark("session")  # the renderer, HUD, inspector, panel and session
        try:
            app.loop()
        finally:
            app.release()
    return EXIT_OK


@contextmanager
def glfw_window(size, title):
    """(glfw, a window with a current OpenGL 3.3 core context) for the `with` block; glfw is
    terminated after it. WindowUnavailable where there is none to be had."""
    import glfw

    glfw.ERROR_REPORTING = "raise"
    try:
        if not glfw.init():
            raise WindowUnavailable("glfw could not initialise (no usable display)")
    except glfw.GLFWError as error:
        raise WindowUnavailable(f"glfw could not initialise ({error})") from None
    try:
        yield glfw, _open(glfw, size, title)
    finally:
        glfw.terminate()


def _open(glfw, size, title):
    glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
    glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
    glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
    glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
    glfw.window_hint(glfw.SAMPLES, 0)
    # No depth or stencil buffer: the scene is drawn offscreen with its own, and a window
    # without them is what llvmpipe's fast path copies the picture into (app.ui.present).
    glfw.window_hint(glfw.DEPTH_BITS, 0)
    glfw.window_hint(glfw.STENCIL_BITS, 0)
    try:
        window = glfw.create_window(size[0], size[1], f"texlab: {title}", None, None)
    except glfw.GLFWError as error:
        raise WindowUnavailable(f"no OpenGL 3.3 core window ({error})") from None
    if not window:
        raise WindowUnavailable("no OpenGL 3.3 core window")
    glfw.make_context_current(window)
    glfw.swap_interval(1)
    return window


def _big(frame) -> bool:
    return any(len(draw.mesh.indices) > ORBIT_TRIANGLES for draw in frame.draws)


def while_orbiting(frame):
    """The frame drawn while an orbit drag is under way: a mesh of more than ORBIT_TRIANGLES
    (a model from a file) as an even sample of them (geometry.sampled), so that the model
    follows the pointer at several frames a second on llvmpipe; the release draws it all."""
    from dataclasses import replace

    from app.core.geometry import sampled

    draws = tuple(replace(draw, mesh=sampled(draw.mesh, ORBIT_TRIANGLES))
                  if len(draw.mesh.indices) > ORBIT_TRIANGLES else draw for draw in frame.draws)
    return frame if draws == frame.draws else replace(frame, draws=draws)


# glfw's key codes by the names the key tables use (letters and digits are ranges)
NAMED_KEYS = {"ESCAPE": "Escape", "TAB": "Tab", "SPACE": "Space", "ENTER": "Enter",
              "KP_ENTER": "Enter", "LEFT": "Left", "RIGHT": "Right", "UP": "Up",
              "DOWN": "Down", "PAGE_UP": "PageUp", "PAGE_DOWN": "PageDown", "HOME": "Home",
              "END": "End", **{f"F{n}": f"F{n}" for n in range(1, 13)}}


def key_name(glfw, key: int) -> str | None:
    """glfw's key code as the key tables name it ("w", "3", "PageDown"), or None."""
    if glfw.KEY_A <= key <= glfw.KEY_Z:
        return chr(ord("a") + key - glfw.KEY_A)
    if glfw.KEY_0 <= key <= glfw.KEY_9:
        return chr(ord("0") + key - glfw.KEY_0)
    return next((name for code, name in NAMED_KEYS.items()
                 if getattr(glfw, f"KEY_{code}") == key), None)


class App:
    """The shell around a Session: glfw's events in as key names and pointer moves, the
    session's frames drawn by the GPU renderer, its HUD rows over them, and the requests it
    makes (screenshot, shader reload, quit) carried out."""

    def __init__(self, glfw, window, technique, state, args, user_texture):
        from app.gpu.context import window_context

        self.glfw, self.window = glfw, window
        self.gl = window_context()
        self.renderer = GpuRenderer(self.gl)
        self.hud = Hud(self.gl)
        self.presenter = Presenter(self.gl)
        reason = technique.unavailable(state, self.renderer.features)
        if reason:
            raise UsageError(f"{technique.name}: {reason}")
        self.session = self.start_session(
            technique, state, features=self.renderer.features, time=args.time,
            paused=args.paused,
            user_texture=fitted(user_texture, self.renderer.max_texture_size, args.texture),
            texture_path=args.texture, model=technique.model,
            baked_scene=getattr(technique, "baked_scene", None),
            inspector=Inspector(self.gl),  # F2 / click: a pixel's trace; F3: the reference
            size=tuple(glfw.get_framebuffer_size(window)))
        self.shown = (self.session.technique, None)  # the GL objects' technique, the title
        self.shots_dir = Path(args.shots_dir)
        self.last_frame = time.perf_counter()  # the start of the last frame drawn
        self.ready_said = False
        self.presented = False  # the first frame swapped to the screen
        self.warmup = None  # the shader cache warm-up child (app.ui.warmup), after that frame
        # (frame, size) in the offscreen target where the frame holds a big model (more than
        # ORBIT_TRIANGLES): while nothing changes it is shown again, not drawn again, so a
        # key or a drag waits for at most one copy, not one million-triangle draw
        self.drawn = None
        self.broken = None  # the shader error that stops the scene from drawing, if any
        glfw.set_key_callback(window, self.on_key)
        glfw.set_mouse_button_callback(window, self.on_mouse_button)
        glfw.set_cursor_pos_callback(window, self.on_cursor)
        glfw.set_scroll_callback(window, self.on_scroll)
        self.pointer = None  # the last cursor event's position
        self.layer, self.panel = open_panel(self.gl, glfw, window)
        self.trace_panel = None  # the inspector's trace as an ImGui window, with the layer
        if self.layer is not None:
            from app.ui.trace_panel import TracePanel

            self.trace_panel = TracePanel(self.layer)

    def start_session(self, technique, state, **settings) -> Session:
        return Session.start(technique, state, **settings)

    # -- the loop --------------------------------------------------------------------------

    def loop(self) -> None:
        while not self.glfw.window_should_close(self.window):
            self.frame()

    def frame(self) -> None:
        """The loop's body: events, one frame drawn (the bench item `window` times this)."""
        glfw = self.glfw
        glfw.poll_events()
        size = glfw.get_framebuffer_size(self.window)
        if size[0] <= 0 or size[1] <= 0:  # minimised: nothing to draw into
            glfw.wait_events_timeout(0.1)
            return
        try:
            self.draw(tuple(size))
        except ShaderError as error:
            if not self.ready_said:
                raise  # broken at start-up: exit 2 with file:line
            self.broken = str(error)  # e.g. after switching: shown until R fixes it
            self.session.say(f"shader error: {error}", Kind.ERROR)
        glfw.swap_buffers(self.window)
        if not self.presented:
            self.gl.ctx.finish()
            self.presented = True
            phases.first_frame()  # the upload, shaders, the draw and the swap
            self.warmup = warmup.start(self.session.technique.name, size)

    def draw(self, size) -> None:
        session = self.session
        now = time.perf_counter()
        elapsed, self.last_frame = now - self.last_frame, now
        session.tick(elapsed)  # the animation, and the HUD's frame time (its median)
        session.size = size
        self.follow_session()
        if self.broken is None:
            self.draw_scene(size)
        else:
            self.gl.ctx.screen.use()
            self.gl.ctx.clear(0.12, 0.02, 0.02)
        rows = session.help_rows() if session.show_help else hud_rows(
            session.technique, session.state, session.frame_ms, self.gl.ctx.info["GL_RENDERER"],
            session.paused, session.message, session.split_state(),
            self.renderer.max_anisotropy)
        self.draw_hud(rows, size)
        room = min(size) >= PANEL_MIN_SIDE
        panel = self.panel is not None and session.panel_visible and room
        trace = self.trace_panel is not None and session.inspector.on and room and \
            session.inspector.trace is not None and self.broken is None
        if self.trace_panel is not None and not trace:
            self.trace_panel.hide()
        session.inspector.imgui = trace  # else the overlay draws the trace as text
        session.inspector.draw(size)
        if panel or trace:
            self.draw_panel(size, panel, trace)
        elif self.layer is not None:
            self.layer.idle()  # keys that waited for ImGui's verdict go on without it
        if not self.ready_said:
            self.ready_said = True
            print(f"window ready: {size[0]}x{size[1]}", flush=True)

    def follow_session(self) -> None:
        """A technique switched to: the last one's GL objects go (each technique's live while
        it is shown), and the title follows."""
        technique, title = self.session.technique, self.session.title
        if technique is not self.shown[0]:
            self.renderer.release_all()
            self.drawn = None
        if title != self.shown[1]:
            self.glfw.set_window_title(self.window, title)
        self.shown = (technique, title)
        if self.panel is not None:
            self.panel.visible = self.session.panel_visible

    def draw_hud(self, rows, size) -> None:
        self.hud.draw(rows, size)

    def draw_scene(self, size) -> None:
        session = self.session
        view = session.view(size)
        target = self.presenter.target(size)
        shooting = SCREENSHOT in session.pending  # a screenshot is the whole picture
        if view.left is None:
            orbiting = session.drag_from is not None and session.dragged_corner is None
            frame = while_orbiting(view.frame) if orbiting and not shooting else view.frame
            if self.drawn != (frame, size):  # a big model's still picture is drawn once
                self.renderer.draw(frame, target, size)
            self.drawn = (frame, size) if frame is not view.frame or _big(frame) else None
        else:
            self.drawn = None
            self.renderer.draw_split(*view.halves(session.technique, size), target, size)
        if session.take(SCREENSHOT):
            self.save_screenshot(read_rgba(target, size), size)
        self.presenter.show()
        session.inspector.update(
            self.renderer, session.technique, session.state, view.frame, session.frame, target,
            size, (session.orbit, view.left_state, session.time),
            split=None if view.left is None else (view.left, view.left_state))

    def draw_panel(self, size, panel=True, trace=False) -> None:
        """The panel (F1) and the inspector's trace panel, either or both, over everything,
        after the scene was read (screenshots never hold them). What the panel changes is
        drawn from the next frame on, as a key's change is."""
        from app.codegen.command import code_for

        session = self.session

        def code_of(language):
            try:
                return code_for(session.technique, session.state, size, language,
                                session.user_texture, session.orbit, session.time)[0]
            except TexlabError as error:
                return f"/* {error} */"

        self.layer.new_frame()
        changes = {}
        if panel:
            changes, session.orbit = self.panel.draw(session.technique, session.state,
                                                     self.renderer.features, size,
                                                     session.orbit, code_of)
        if trace:
            self.trace_panel.draw(session.inspector, size,
                                  self.panel.widgets.get("@panel") if panel else None)
        self.layer.render()
        for name, value in changes.items():
            session.set_option(name, value)

    def save_screenshot(self, image, size) -> None:
        session = self.session
        try:
            self.shots_dir.mkdir(parents=True, exist_ok=True)
            path = write_picture(unique_path(self.shots_dir, session.technique.name, ".png"),
                                 image, text=session.screenshot_text(size))
        except (OSError, TexlabError) as error:
            session.say(f"screenshot failed: {error}", Kind.ERROR)
            print(f"texlab: screenshot failed: {error}", file=sys.stderr, flush=True)
            return
        session.say(f"screenshot: {path}")
        print(f"screenshot: {path}", flush=True)

    # -- input -----------------------------------------------------------------------------

    def on_key(self, window, key, scancode, action, mods) -> None:
        glfw = self.glfw
        name = key_name(glfw, key)
        if action != glfw.PRESS or name is None:
            return
        self.session.size = tuple(glfw.get_framebuffer_size(window))
        self.session.press(name, shift=bool(mods & glfw.MOD_SHIFT))
        if self.session.take(QUIT):
            glfw.set_window_should_close(window, True)
        if self.session.take(RELOAD):
            self.reload_shaders()

    def reload_shaders(self) -> None:
        session = self.session
        self.drawn = None  # the same frame, other programs: drawn again
        if self.broken is not None:  # nothing good to keep: compile afresh on the next frame
            self.broken = None
            self.renderer.release_all()
            session.say("shaders reloaded")
            return
        errors = self.renderer.reload_shaders()
        if errors:
            session.say(f"shader error (last good program kept): {errors[0]}", Kind.ERROR)
        else:
            session.say("shaders reloaded")
        print(session.message.text, flush=True)

    def on_mouse_button(self, window, button, action, mods) -> None:
        if button != self.glfw.MOUSE_BUTTON_LEFT:
            return
        session = self.session
        session.size = tuple(self.glfw.get_framebuffer_size(window))
        if action != self.glfw.PRESS:
            x, y = self.glfw.get_cursor_pos(window)
            session.pointer_up(x, y, session.size[0] / max(1, self.glfw.get_window_size(
                window)[0]))  # HiDPI: pixels per point
            return
        # Where the press happened: the last cursor event's position (asking glfw now gives
        # where the pointer is by the time the event is handled).
        where = self.pointer or self.glfw.get_cursor_pos(window)
        if self.panel is not None and self.panel.covers(*where) or \
                self.trace_panel is not None and self.trace_panel.covers(*where):
            session.pressed_at = None  # the panel's click, not the picture's
            return
        session.pointer_down(*where)

    def on_cursor(self, window, x, y) -> None:
        self.pointer = (x, y)
        self.session.size = tuple(self.glfw.get_framebuffer_size(window))
        if self.session.pointer_moved(x, y) and self.panel is not None and self.panel.report:
            print(f"panel: uv={self.session.state['uv']!r}", flush=True)

    def on_scroll(self, window, dx, dy) -> None:
        self.session.scroll(dy)

    def release(self) -> None:
        warmup.stop(self.warmup)
        self.session.inspector.close()
        if self.trace_panel is not None:
            self.trace_panel.release()
        if self.layer is not None:
            self.layer.release()
        self.renderer.release_all()
        self.hud.release()
        self.session.inspector.overlay.release()
        self.presenter.release()


def open_panel(gl, glfw, window):
    """The ImGui layer and the panel, or (None, None) where imgui-bundle is missing: the keys
    and the HUD still work, and stderr says why there is no panel."""
    try:
        from app.ui.imgui_layer import ImguiLayer
        from app.ui.panel import Panel
    except ImportError as error:
        print(f"texlab: no panel ({error}); pip install imgui-bundle", file=sys.stderr,
              flush=True)
        return None, None
    return ImguiLayer(gl, glfw, window), Panel(lambda text: glfw.set_clipboard_string(window,
                                                                                     text))
