"""The tour in the window: the App of `texlab run`, set to one stop after another.

PageDown or Right goes to the next stop, PageUp or Left to the one before, Home back to the
current stop as the tour set it. Every other key explores as in `texlab run`; the next
PageDown resumes the tour from where it was. While the inspector is open the arrows are its
own (they move the crosshair): PageDown, PageUp and Home still page, and the inspector traces
the same pixel of the next stop.
The top-left panel says "stop 7 of 35" above the usual HUD; the caption (the slide's title,
the point, the formula, what to look at) sits in the bottom-left corner. A stop this context
cannot draw (the LOD heat map needs OpenGL 4.0's textureQueryLod) says so in one HUD row
instead of its picture, P there says why it takes no screenshot, and the tour goes on past it.
"""

from __future__ import annotations

import sys
import textwrap
from dataclasses import dataclass

from app.techniques import TECHNIQUES
from app.ui import inspector
from app.ui.hud import Hud, Kind, Row
from app.ui.keys import Binding, Layer
from app.ui.session import SCREENSHOT, Session
from app.ui.window import App

CAPTION_COLUMNS = 100  # characters per caption line

KEYS = Layer("tour", (  # after the inspector's arrows (while it is open), before the window's
    Binding(("PageDown", "Right"), "next", lambda session, press: session.page(1),
            shown="PageDown"),
    Binding(("PageUp", "Left"), "back", lambda session, press: session.page(-1),
            shown="PageUp"),
    Binding(("Home",), "this stop again", lambda session, press: session.go(session.index)),
))


@dataclass(eq=False)
class TourSession(Session):
    """A Session that is also at a stop of a tour."""

    tour: object = None
    index: int = 0

    @property
    def stop(self):
        return self.tour.stops[self.index]

    def layers(self) -> list[Layer]:
        layers = super().layers()
        layers.insert(1 if self.inspector.on else 0, KEYS)
        return layers

    def go(self, index: int) -> None:
        """Show stop `index` (0-based) as the tour file sets it."""
        self.index = index
        stop = self.stop
        self.switch(TECHNIQUES.index(stop.technique))
        self.states[stop.technique.name] = dict(stop.state)
        self.orbit = stop.camera
        self.time = stop.time
        self.last_change = stop.split
        self.split = stop.split is not None
        self.message = None
        self.title = f"texlab: {stop.title}"
        print(f"stop {stop.number} of {len(self.tour.stops)}: {stop.title}", flush=True)

    def missing(self) -> str | None:
        """Why this context cannot draw the state shown (`technique option=value: reason`),
        or None."""
        reason = self.technique.unavailable(self.state, self.features)
        return None if reason is None else f"{self.technique.name} {reason}"

    def press(self, key: str, shift: bool = False) -> Binding | None:
        taken = super().press(key, shift)
        missing = self.missing()
        if missing is not None and self.take(SCREENSHOT):
            not_taken(missing)  # now: a key after it may move on before the next frame
        return taken

    def page(self, delta: int) -> None:
        """The next stop (1) or the one before (-1); the first and last stay as explored."""
        if 0 <= self.index + delta < len(self.tour.stops):
            self.go(self.index + delta)

    def where_row(self) -> Row:
        """`stop 7 of 35`, the tour's title and its keys (from KEYS)."""
        forth, back, again = KEYS.bindings
        keys = f"{forth.label} / {back.label}: {forth.does} / {back.does}, {again.label}: " \
            f"{again.does}"
        if self.inspector.on:
            arrows = inspector.KEYS.find("Left")
            keys = f"{keys} ({arrows.label} {arrows.does.split(' (')[0]} the inspector's " \
                "crosshair)"
        return Row(f"stop {self.stop.number} of {len(self.tour.stops)}",
                   (self.tour.title, keys), Kind.TITLE)


class TourApp(App):
    def __init__(self, glfw, window, technique, state, args, user_texture, tour=None):
        self.tour, self.first = tour, getattr(args, "start", 1)
        # the technique's defaults until the session goes to the first stop: a stop this
        # context cannot draw is said in the window, not refused as `texlab run` refuses it
        super().__init__(glfw, window, technique, technique.state(), args, user_texture)
        self.caption = Hud(self.gl)

    def start_session(self, technique, state, **settings) -> TourSession:
        session = TourSession.start(technique, state, tour=self.tour, **settings)
        session.go(max(0, min(len(self.tour.stops), self.first) - 1))
        return session

    def draw_scene(self, size) -> None:
        missing = self.session.missing()
        if missing is None:
            super().draw_scene(size)
            return
        self.gl.ctx.screen.use()
        self.gl.ctx.clear(0.09, 0.09, 0.11)
        if self.session.take(SCREENSHOT):  # one made otherwise than by its key (see press)
            not_taken(missing)

    def draw_hud(self, rows, size) -> None:
        missing = self.session.missing()
        lacks = [] if missing is None else [Row("not drawn here", (missing,), Kind.ERROR)]
        super().draw_hud([self.session.where_row(), *lacks, *rows], size)
        if not self.session.show_help:
            self.caption.draw(caption_rows(self.session.stop), size, bottom=True)

    def release(self) -> None:
        self.caption.release()
        super().release()


def not_taken(missing: str) -> None:
    print(f"texlab: screenshot not taken: {missing}", file=sys.stderr, flush=True)


def caption_rows(stop) -> list[Row]:
    """The stop's caption as HUD rows, wrapped."""
    rows = [Row(stop.title, kind=Kind.TITLE)]
    rows += [Row(text) for text in textwrap.wrap(stop.point, CAPTION_COLUMNS)]
    if stop.formula:
        rows += [Row(text, kind=Kind.NOTE) for text in textwrap.wrap(stop.formula,
                                                                    CAPTION_COLUMNS)]
    rows += [Row(text, kind=Kind.STATUS) for text in textwrap.wrap(f"look: {stop.look}",
                                                                  CAPTION_COLUMNS)]
    return rows
