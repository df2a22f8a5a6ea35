"""The window as a session: what `texlab run` shows and what its keys and mouse change,
without glfw or a GL context.

A Session holds the technique, every technique's state, the split, the pause and the time,
the camera's orbit, the help and panel toggles, the inspector's place and the message the HUD
shows last. Keys reach it by name (`press("w", shift=True)`) through the key tables below,
and the help's rows are written from the same tables. `view(size)` gives the Frame (or the
two halves of a split) that the renderers draw. The glfw window (app.ui.window) is a shell
around it: glfw's events in, the session's frames and HUD rows out, and the requests the
session cannot carry out itself (a screenshot, a shader reload, quitting) done there.

Key layers, first match wins: the inspector's keys while it is open (app.ui.inspector.KEYS),
a tour's keys in `texlab tour` (app.ui.tour.KEYS), the window's keys (WINDOW_KEYS), the
technique numbers, then the technique's option letters.
"""

from __future__ import annotations

import statistics
from collections import deque
from dataclasses import dataclass, field

from app.core.features import Features
from app.core.orbit import Orbit
from app.core.scene import Frame
from app.reproduce import screenshot_text
from app.split import labelled_halves
from app.techniques import TECHNIQUES, Inputs, Technique
from app.techniques.base import State, format_value
from app.ui.hud import Kind, Row
from app.ui.inspector import CLICK_SLOP, Inspector
from app.ui.inspector import KEYS as INSPECTOR_KEYS
from app.ui.keys import Binding, Layer, Press, dispatch

# The HUD's frame time: the median of the loop's last FRAME_COUNT intervals (one slow frame,
# a HUD re-rendered or a variant compiled, does not make the figure), shown afresh every
# HUD_REFRESH_S of frames so that it can be read.
FRAME_COUNT = 30
HUD_REFRESH_S = 0.25


@dataclass(eq=False)
class FrameClock:
    """The window loop's frame intervals, as the loop measures them (the time from one
    frame's start to the next one's): the last `count`, their median, and the figure the HUD
    shows, which is that median taken every `refresh_s`."""

    count: int = FRAME_COUNT
    refresh_s: float = HUD_REFRESH_S
    shown_ms: float = 0.0  # what the HUD says
    since_shown: float = float("inf")  # seconds of frames since the figure was taken

    def __post_init__(self):
        self.intervals = deque(maxlen=self.count)  # the last `count`: older ones drop out

    def add(self, seconds: float) -> None:
        """One frame's interval, in seconds."""
        self.intervals.append(seconds)
        self.since_shown += seconds
        if self.since_shown >= self.refresh_s:
            self.shown_ms, self.since_shown = self.median_ms, 0.0

    @property
    def median_ms(self) -> float:
        """The median of the intervals kept, in milliseconds (0 before the first)."""
        return statistics.median(self.intervals) * 1000.0 if self.intervals else 0.0


# What the shell does for the session: requests, taken by `take`.
SCREENSHOT, RELOAD, QUIT = "screenshot", "reload shaders", "quit"


def _request(name):
    return lambda session, press: session.pending.add(name)


def _toggle(attribute):
    def act(session, press):
        setattr(session, attribute, not getattr(session, attribute))
    return act


_ARROWS, _ALL = INSPECTOR_KEYS.bindings[:2]
WINDOW_KEYS = Layer("window", (
    Binding(("p", "F12"), "screenshot (the picture without this text) into the shots folder",
            _request(SCREENSHOT), shown="P or F12"),
    Binding(("r",), "reload shaders (a broken one keeps the last good program)",
            _request(RELOAD), shown="R"),
    Binding(("Space",), "pause the animation", _toggle("paused")),
    Binding(("F1",), "hide or show the panel (sliders, colours, the code of the picture)",
            _toggle("panel_visible")),
    Binding(("Tab",), "split screen: the last changed option, before (left) and now (right)",
            lambda session, press: session.toggle_split()),
    Binding((), "orbit / zoom the camera", shown="drag / wheel"),
    Binding(("F2",), f"inspect a pixel: its trace ({_ARROWS.label} move, a click on a step "
                     f"folds it, {_ALL.label}: all)",
            lambda session, press: session.inspector.toggle(session.size), shown="click / F2"),
    Binding(("F3",), "reference view: GPU | CPU reference | difference of this state",
            lambda session, press: session.inspector.toggle_reference()),
    Binding(("h",), "hide this help", _toggle("show_help"), shown="H"),
    Binding(("Escape",), "quit", _request(QUIT), shown="Esc", beside=True),
))


def technique_keys() -> Layer:
    """`1` ... `8`: the techniques in the registry's order."""
    return Layer("techniques", tuple(
        Binding((str(number),), other.title,
                lambda session, press, index=number - 1: session.switch(index))
        for number, other in enumerate(TECHNIQUES[:9], start=1)))


def option_keys(technique: Technique) -> Layer:
    """An option's letter steps it to its next value, with Shift to the previous one."""
    return Layer("options", tuple(
        Binding((option.key,), f"next / previous {option.name}: {option.doc}",
                lambda session, press, key=option.key: session.step_option(
                    key, -1 if press.shift else 1),
                shown=f"{option.key} / Shift+{option.key}")
        for option in technique.options))


@dataclass(frozen=True)
class View:
    """What one frame of the window draws: the frame of the state, and with the split on,
    the left half's frame and state (the last changed option at its value before)."""

    frame: Frame
    state: State
    left: Frame | None = None
    left_state: State | None = None

    def halves(self, technique: Technique, size):
        """renderer.draw_split's arguments but the target: each half labelled."""
        return labelled_halves(technique, self.left_state, self.state, self.left, self.frame,
                               size)


@dataclass(eq=False)
class Session:
    """What the window shows and what its input has changed; one per window."""

    technique: Technique
    states: dict[str, dict]
    features: Features = field(default_factory=Features)
    time: float = 0.0
    paused: bool = False
    user_texture: object = None  # the --texture picture, fitted to the context
    texture_path: object = None  # its file, for the screenshot's shot command
    size: tuple[int, int] = (1, 1)  # the window's framebuffer, as last drawn or resized
    model: object = None  # --mesh FILE: drawn by every technique that takes it
    baked_scene: object = None  # --scene FILE: the lightmaps technique's scene
    inspector: Inspector = field(default_factory=Inspector)
    orbit: Orbit = field(default_factory=Orbit)
    split: bool = False
    last_change: tuple[str, object] | None = None  # (option, value before) of the last change
    show_help: bool = False
    panel_visible: bool = True
    message: Row | None = None  # the HUD's last row
    title: str = ""  # the window's: the technique's (a tour's stop names its own)
    pending: set[str] = field(default_factory=set)  # SCREENSHOT, RELOAD, QUIT for the shell
    pressed_at: tuple[float, float] | None = None  # where a click may have started
    drag_from: tuple[float, float] | None = None  # the last point of an orbit drag
    dragged_corner: tuple | None = None  # (corner, view) while a (u, v) handle is dragged
    clock: FrameClock = field(default_factory=FrameClock)  # the HUD's frame time

    @classmethod
    def start(cls, technique: Technique, state: State, **settings) -> Session:
        """Every technique at its defaults but the one shown, at `state`."""
        states = {t.name: t.state() for t in TECHNIQUES}
        states[technique.name] = dict(state)
        return cls(technique, states, **settings)

    def __post_init__(self):
        self.title = self.title or f"texlab: {self.technique.title}"

    @property
    def state(self) -> dict:
        return self.states[self.technique.name]

    # -- keys ------------------------------------------------------------------------------

    def layers(self) -> list[Layer]:
        """The active key tables, first match wins."""
        first = [INSPECTOR_KEYS] if self.inspector.on else []
        return [*first, WINDOW_KEYS, technique_keys(), option_keys(self.technique)]

    def press(self, key: str, shift: bool = False) -> Binding | None:
        """A key press by name: the binding that took it, or None where none did."""
        return dispatch(self.layers(), self, Press(key, shift))

    def take(self, request: str) -> bool:
        """Whether `request` was made since it was last taken (and forget it)."""
        if request in self.pending:
            self.pending.discard(request)
            return True
        return False

    def step_option(self, key: str, delta: int) -> None:
        for option in self.technique.options:
            if option.key == key:
                self.last_change = (option.name, self.state[option.name])
                # values this context cannot show (16x anisotropy without it) are skipped
                self.state[option.name] = option.step(self.state[option.name], delta,
                                                      self.features)
                return

    def set_option(self, name: str, value) -> None:
        """A value from the panel: a change as a key's is, the split's "before"."""
        self.last_change = (name, self.state[name])
        self.state[name] = value

    def switch(self, index: int) -> None:
        if index >= len(TECHNIQUES) or TECHNIQUES[index].name == self.technique.name:
            return
        self.technique = TECHNIQUES[index]
        if self.model is not None and self.technique.draws_mesh_files:
            self.technique = self.technique.with_model(self.model)
        if self.baked_scene is not None and self.technique.name == "lightmaps":
            self.technique = self.technique.with_scene(self.baked_scene)
        self.states.setdefault(self.technique.name, self.technique.state())  # added later
        self.orbit = Orbit()
        self.last_change = None
        self.message = None  # a screenshot's path belongs to the technique it was taken of
        self.title = f"texlab: {self.technique.title}"

    def toggle_split(self) -> None:
        self.split = not self.split
        if self.split and self.last_change is None:
            self.say("Tab: change an option first; the split shows it before (left) and "
                     "after (right)")

    def split_state(self) -> State | None:
        """With Tab on: the state with the last changed option at its value before."""
        if not self.split or self.last_change is None:
            return None
        name, value = self.last_change
        return {**self.state, name: value}

    def say(self, text: str, kind: Kind = Kind.MESSAGE) -> None:
        self.message = Row(text, kind=kind)

    # -- time and pictures -----------------------------------------------------------------

    def tick(self, seconds: float) -> None:
        """A frame `seconds` after the last one: the animation's clock (unless paused) and
        the HUD's frame time."""
        self.clock.add(seconds)
        if not self.paused:
            self.time += seconds

    @property
    def frame_ms(self) -> float:
        """The frame time the HUD shows: the median of the loop's last intervals."""
        return self.clock.shown_ms

    def frame(self, size, state: State | None = None) -> Frame:
        """The frame of `state` (default the current one) at `size`, turned by the orbit."""
        inputs = Inputs(tuple(size), self.time, self.user_texture)
        return self.orbit.apply(self.technique.frame(self.state if state is None else state,
                                                     inputs))

    def view(self, size) -> View:
        before = self.split_state()
        if before is None:
            return View(self.frame(size), self.state)
        return View(self.frame(size), self.state, self.frame(size, before), before)

    def screenshot_text(self, size) -> dict[str, str]:
        """The PNG text chunks of a screenshot: the state and the shot command."""
        before = self.split_state()
        split = None if before is None else (self.last_change[0], before[self.last_change[0]])
        return screenshot_text(self.technique, self.state, self.time, self.orbit, size,
                               self.texture_path, split)

    # -- the mouse -------------------------------------------------------------------------

    def pointer_down(self, x: float, y: float) -> None:
        """A left press at window point (x, y): a drag of a (u, v) corner where one is under
        it, else an orbit drag, or a click if the release comes at the same place."""
        self.drag_from = (x, y)
        self.dragged_corner = self.corner_handle(x, y)
        self.pressed_at = (x, y) if self.dragged_corner is None else None

    def pointer_up(self, x: float, y: float, pixels_per_point: float = 1.0) -> None:
        """A left release: a press and release in one place inspects that pixel."""
        was_corner = self.dragged_corner is not None
        self.drag_from = self.dragged_corner = None
        if was_corner or self.pressed_at is None:
            return
        if abs(x - self.pressed_at[0]) + abs(y - self.pressed_at[1]) < CLICK_SLOP:
            self.inspector.click(int(x * pixels_per_point), int(y * pixels_per_point),
                                 self.size)

    def pointer_moved(self, x: float, y: float) -> bool:
        """The pointer at (x, y): a dragged corner or the orbit follows (the next frame draws
        it). Whether it moved a (u, v) corner."""
        if self.dragged_corner is not None:
            from app.techniques import texture_mapping

            corner, view = self.dragged_corner
            if self.last_change is None or self.last_change[0] != "uv":
                self.last_change = ("uv", self.state["uv"])
            self.state["uv"] = texture_mapping.with_corner_at(self.state, self.size, corner,
                                                              x, y, view)
            return True
        if self.drag_from is not None:
            self.orbit = self.orbit.dragged(x - self.drag_from[0], y - self.drag_from[1])
            self.drag_from = (x, y)
        return False

    def scroll(self, steps: float) -> None:
        self.orbit = self.orbit.scrolled(steps)

    def corner_handle(self, x, y):
        """In texture-mapping's texture-space view, the (u, v) handle under the pointer:
        (corner, the view as it is now), or None."""
        from app.techniques import texture_mapping

        if self.technique.name != texture_mapping.TECHNIQUE.name or \
                self.state["view"] != "texture-space" or not self.orbit.is_identity:
            return None
        corner = texture_mapping.corner_near(self.state, self.size, x, y)
        return None if corner is None else (corner, texture_mapping.uv_canvas(self.state,
                                                                             self.size))

    # -- the help --------------------------------------------------------------------------

    def help_rows(self) -> list[Row]:
        return help_rows(self.technique, self.features)


def help_rows(technique: Technique, features: Features | None = None) -> list[Row]:
    """The help overlay, from the key tables: the techniques' numbers, the option letters
    (and the values this context cannot show), then the window's keys."""
    rows = [Row(f"{technique.title}: {technique.summary}", kind=Kind.TITLE)]
    rows += _key_rows(technique_keys())
    for option, binding in zip(technique.options, option_keys(technique).bindings,
                               strict=True):
        rows += _key_rows(Layer("option", (binding,)))
        missing = {option.missing(value, features) for value in option.values} - {None} \
            if features else set()
        for reason in sorted(missing):
            values = [format_value(v) for v in option.values
                      if option.missing(v, features) == reason]
            keys = "the key skips them" if option.domain is None else "the key stops short"
            rows.append(Row("", (f"unavailable here ({keys}): {', '.join(values)}: {reason}",),
                            Kind.STATUS))
    rows += _key_rows(WINDOW_KEYS)
    return rows


def _key_rows(layer: Layer) -> list[Row]:
    return [Row(keys, (does,), Kind.OPTION) for keys, does in layer.help_rows()]
