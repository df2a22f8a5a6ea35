"""The inspector's trace as a Dear ImGui window (app.ui.imgui_layer, as the F1 panel): the
pixel's reference and GPU values and verdict, the footprint inset (a header of its own, open
at first), then one collapsing header per step of the trace (app.probe), in pipeline order:
a click folds it open to its section of the specification and its lines, the numbers as
`texlab probe` prints them (the same `Step` strings: this module formats no number). Enter
(the inspector's key) opens or folds them all.

The window appears on the side of the window away from the crosshair (left of the F1 panel
where that is on the right), and can be moved and resized like any ImGui window; a click on
it is the panel's, not a pixel to inspect (App.on_mouse_button asks `covers`). It has no text
field, so every key but those typed into the F1 panel's fields still reaches the window.

With TEXLAB_PANEL_REPORT set, each header's rectangle is printed once per layout (`panel
widget: trace:N x y w h`, as the F1 panel's) and what the panel shows whenever it changes
(`trace panel: {json}`: the pixel, the first line, whether the footprint is open, and per
step its header, whether it is open, and the section and lines it shows open), the strings
handed to ImGui, for the tests.
"""

from __future__ import annotations

import json
import os

import moderngl
import numpy as np
from imgui_bundle import imgui

from app.ui.inspector import INSET, KEYS, Inspector, summary

WIDTH = 440  # at most, in window pixels
MARGIN = 8


class TracePanel:
    def __init__(self, layer, report: bool | None = None):
        self.layer = layer
        self.report = bool(os.environ.get("TEXLAB_PANEL_REPORT")) if report is None else report
        self.widgets: dict[str, tuple[int, int, int, int]] = {}
        self.reported_layout = self.reported = None
        self.inset_for, self.inset = None, None  # (what it was drawn for, its texture)
        self.shown = None  # what the last frame showed (the report's dump)

    def draw(self, inspector: Inspector, size, beside=None) -> None:
        """The panel of `inspector.trace`; `beside`, the F1 panel's rectangle (x, y, w, h)
        when it is shown, which the panel appears left of."""
        trace = inspector.trace
        width = min(WIDTH, int(size[0] * 0.45))
        left = _place(inspector.pixel[0], width, size[0], beside)
        imgui.set_next_window_pos(imgui.ImVec2(left, MARGIN), imgui.Cond_.appearing)
        imgui.set_next_window_size(imgui.ImVec2(width, max(60, size[1] - 2 * MARGIN)),
                                   imgui.Cond_.appearing)
        expanded, _ = imgui.begin("pixel trace###trace")
        position, extent = imgui.get_window_pos(), imgui.get_window_size()
        self.widgets = {"@trace": (round(position.x), round(position.y), round(extent.x),
                                   round(extent.y))}
        shown = {"pixel": list(trace.pixel), "summary": summary(trace), "steps": []}
        imgui.push_item_flag(imgui.ItemFlags_.no_tab_stop, True)  # Tab is the split's
        if expanded:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_unformatted(shown["summary"])
            imgui.text_disabled(f"{KEYS.hint()}; a click on a step folds it")
            shown["footprint"] = self._inset(inspector)
            opened = set()
            repeats: dict[str, int] = {}
            for number, step in enumerate(trace.steps):
                # A step's fold is remembered by its kind (its section, the nth such), not its
                # number: the lambda step stays open as the crosshair moves on.
                repeats[step.spec] = repeats.get(step.spec, 0) + 1
                if inspector.open_request is not None:
                    imgui.set_next_item_open(inspector.open_request)
                header = f"{number + 1}. {step.title}"
                is_open = imgui.collapsing_header(f"{header}###{step.spec}#{repeats[step.spec]}")
                self._remember(f"trace:{number}")
                imgui.set_item_tooltip(header)  # a narrow panel cuts long headers short
                entry = {"header": header, "open": bool(is_open)}
                if is_open:
                    opened.add(number)
                    imgui.indent()
                    entry["spec"] = f"[{step.spec}]"
                    imgui.text_disabled(entry["spec"])
                    for line in step.lines:
                        imgui.text_unformatted(line)
                    entry["lines"] = list(step.lines)
                    imgui.unindent()
                shown["steps"].append(entry)
            imgui.pop_text_wrap_pos()
            inspector.open_steps, inspector.open_request = opened, None
        imgui.pop_item_flag()
        imgui.end()
        self.shown = shown
        if self.report:
            self._report(shown)

    def covers(self, x: float, y: float) -> bool:
        """Whether window pixel (x, y) is on the panel as last drawn."""
        if "@trace" not in self.widgets:
            return False
        left, top, width, height = self.widgets["@trace"]
        return left <= x < left + width and top <= y < top + height

    def hide(self) -> None:
        self.widgets = {}

    def _remember(self, name: str) -> None:
        low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.widgets[name] = (round(low.x), round(low.y), round(high.x - low.x),
                              round(high.y - low.y))

    def _inset(self, inspector: Inspector) -> bool | None:
        """The footprint in texel space (app.ui.inspector.footprint_picture), made again when
        the trace changes, under a header of its own: whether that is open, or None where no
        texels were read."""
        if self.inset_for != inspector.traced:
            self.inset_for = inspector.traced
            self._release_inset()
            picture = inspector.inset()
            if picture is not None:
                texels = np.ascontiguousarray(np.asarray(picture.convert("RGBA")))
                self.inset = self.layer.ctx.texture((INSET, INSET), 4, texels.tobytes())
                self.inset.filter = moderngl.NEAREST, moderngl.NEAREST
        if self.inset is None:
            return None
        imgui.set_next_item_open(True, imgui.Cond_.once)
        opened = imgui.collapsing_header("footprint in texel space###footprint")
        self._remember("trace:footprint")
        if opened:
            imgui.image(self.layer.texture_ref(self.inset), imgui.ImVec2(INSET, INSET))
            imgui.set_item_tooltip("the parallelogram of the derivatives d(u, v)/dx and "
                                   "d(u, v)/dy around (u, v); a dot per texel read, its size "
                                   "its weight (a second level's in blue); the anisotropic "
                                   "probes as crosses")
        return bool(opened)

    def _report(self, shown) -> None:
        layout = tuple(self.widgets.items())
        if layout != self.reported_layout:
            self.reported_layout = layout
            for name, (x, y, w, h) in self.widgets.items():
                print(f"panel widget: {name} {x} {y} {w} {h}", flush=True)
        if shown != self.reported:
            self.reported = shown
            print("trace panel: " + json.dumps(shown), flush=True)

    def _release_inset(self) -> None:
        if self.inset is not None:
            self.layer.textures.pop(self.inset.glo, None)
            self.inset.release()
            self.inset = None

    def release(self) -> None:
        self._release_inset()


def _place(x: int, width: int, window: int, beside=None) -> int:
    """The panel's left edge: clear of the crosshair's column `x` (16 pixels either side) and
    of the F1 panel (`beside`) where there is room, on the side away from the crosshair;
    else clear of the crosshair, over the F1 panel; else at the left."""
    def clear(left):
        return not left - 16 <= x < left + width + 16

    right = beside[0] if beside is not None else window
    sides = [left for left in (MARGIN, right - width - MARGIN) if left >= MARGIN and clear(left)]
    if sides:
        return sides[-1] if x < window // 2 else sides[0]
    for left in (x + 24, x - 24 - width):
        if MARGIN <= left <= window - width - MARGIN:
            return left
    return MARGIN
