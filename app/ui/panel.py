"""The window's panel: the technique's options as Dear ImGui widgets, generated from the
options themselves (a combo for listed values, a slider for a Range, a colour picker for a
colour, the light's direction dragged on a small sphere, drags for (u, v)), the camera's
orbit as values, and the code of the picture with a copy button.

It draws through app.ui.imgui_layer into the window's default framebuffer after the scene
was read, so screenshots never contain it. `draw` returns the options the user changed;
the window applies them as it applies keys.

With TEXLAB_PANEL_REPORT set, every change is printed (`panel: name=value`) and each
widget's rectangle once per layout (`panel widget: name x y w h`, window pixels), so that
scripts and the tests can drive the panel with real mouse events.
"""

from __future__ import annotations

import math
import os

from imgui_bundle import imgui

from app.techniques.base import Option, Range, State, Technique, Vector, format_value

WIDTH = 330  # the panel's width, in window pixels
SPHERE = 84  # the light direction's sphere, in pixels across
LANGUAGES = ("c", "python", "glsl")


class Panel:
    def __init__(self, copy, report: bool | None = None):
        self.copy = copy  # puts text on the system clipboard
        self.visible = True
        self.report = bool(os.environ.get("TEXLAB_PANEL_REPORT")) if report is None else report
        self.record = self.report  # keep every widget's rectangle (the report needs them)
        self.language = 0
        self.code_key, self.code_text = None, ""
        self.reported_layout = None
        self.widgets: dict[str, tuple[int, int, int, int]] = {}

    def draw(self, technique: Technique, state: State, features, size, orbit, code_of):
        """The panel's widgets for `state`; returns ({option: new value}, new orbit).
        `code_of(language)` gives the code of the picture (computed only when shown)."""
        changes = {}
        width = min(WIDTH, int(size[0] * 0.45))  # the scene keeps most of a small window
        imgui.set_next_window_pos(imgui.ImVec2(size[0] - width - 8, 8),
                                  imgui.Cond_.first_use_ever)
        imgui.set_next_window_size(imgui.ImVec2(width, max(60, min(size[1] - 16, 560))),
                                   imgui.Cond_.first_use_ever)
        expanded, _ = imgui.begin(f"{technique.title}###panel")
        self.widgets = {}
        position, extent = imgui.get_window_pos(), imgui.get_window_size()
        self.widgets["@panel"] = (round(position.x), round(position.y), round(extent.x),
                                  round(extent.y))
        # Tab is the window's split screen: ImGui must not move focus into a field with it
        # (a focused field takes every key after).
        imgui.push_item_flag(imgui.ItemFlags_.no_tab_stop, True)
        if expanded:
            imgui.push_item_width(-110)
            for option in technique.options:
                value = self._option(option, state[option.name], option.used_when(state),
                                     features)
                if value is not None and value != state[option.name]:
                    changes[option.name] = value
            orbit = self._camera(orbit)
            imgui.pop_item_width()
            self._code(technique, state, code_of, orbit)
        imgui.pop_item_flag()
        imgui.end()
        layout = (technique.name, tuple(self.widgets.items()))
        if self.report and layout != self.reported_layout:
            self.reported_layout = layout
            for name, (x, y, w, h) in self.widgets.items():
                print(f"panel widget: {name} {x} {y} {w} {h}", flush=True)
        if self.report:
            for name, value in changes.items():
                print(f"panel: {name}={value!r}", flush=True)
        return changes, orbit

    def covers(self, x: float, y: float) -> bool:
        """Whether window pixel (x, y) is on the panel as last drawn: a press there is the
        panel's, even when it comes in the frame the pointer arrived (ImGui judges hovering
        from the frame before)."""
        if not self.visible or "@panel" not in self.widgets:
            return False
        left, top, width, height = self.widgets["@panel"]
        return left <= x < left + width and top <= y < top + height

    def _remember(self, name: str) -> None:
        """The last widget's rectangle, for the report (and only then: it costs a frame
        some 0.1 ms across a technique's widgets)."""
        if not self.record:
            return
        low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.widgets[name] = (round(low.x), round(low.y), round(high.x - low.x),
                              round(high.y - low.y))

    # -- one widget per option -------------------------------------------------------------

    def _option(self, option: Option, value, used: bool, features):
        """The option's widget; the value it was set to, or None."""
        imgui.begin_disabled(not used)
        domain = option.domain
        if domain is None:
            chosen = self._combo(option, value, features)
        elif isinstance(domain, Range):
            chosen = self._range(option, domain, value)
        elif domain.kind == "colour":
            chosen = self._colour(option, value)
        elif domain.kind == "direction":
            chosen = self._direction(option, value)
        else:
            chosen = self._numbers(option, domain, value)
        imgui.end_disabled()
        if imgui.is_item_hovered(imgui.HoveredFlags_.allow_when_disabled):
            imgui.set_item_tooltip(f"[{option.key}] {option.doc}" if used
                                   else f"[{option.key}] unused here: {option.doc}")
        if chosen is not None and option.missing(chosen, features) is not None:
            return None  # past what this context can show (16x anisotropy without it)
        return chosen

    def _combo(self, option: Option, value, features):
        """A combo of the listed values; those this context cannot show are greyed out."""
        chosen = None
        opened = imgui.begin_combo(f"{option.name} [{option.key}]", format_value(value))
        if not opened:  # open, the last item is the popup's
            self._remember(option.name)
        else:
            for item in option.values:
                missing = option.missing(item, features)
                imgui.begin_disabled(missing is not None)
                if imgui.selectable(format_value(item), item == value)[0]:
                    chosen = item
                imgui.end_disabled()
                if not imgui.is_window_appearing():  # the popup's first frame is hidden, and
                    self._remember(f"{option.name}={format_value(item)}")  # placed for now
            imgui.end_combo()
        return chosen

    def _range(self, option: Option, domain: Range, value):
        chosen = None
        if domain.names:  # magnification's approach and fit: one button each
            for name in domain.names:
                if imgui.radio_button(f"{name}##{option.name}", value == name):
                    chosen = name
                self._remember(f"{option.name}:{name}")
                imgui.same_line()
            if imgui.radio_button(f"value##{option.name}", not isinstance(value, str)) \
                    and isinstance(value, str):
                chosen = domain.normal(domain.minimum)
            imgui.same_line()
        number = domain.minimum if isinstance(value, str) else value
        label = f"{option.name} [{option.key}]"
        flags = imgui.SliderFlags_.always_clamp
        if domain.integer:
            changed, new = imgui.slider_int(label, int(number), int(domain.minimum),
                                            int(domain.maximum), flags=flags |
                                            (imgui.SliderFlags_.logarithmic if domain.log else 0))
        else:
            if domain.log:
                flags |= imgui.SliderFlags_.logarithmic
            changed, new = imgui.slider_float(label, float(number), float(domain.minimum),
                                              float(domain.maximum), "%.3g", flags)
        self._remember(option.name)
        if changed:
            chosen = domain.normal(min(max(new, domain.minimum), domain.maximum))
        return chosen

    def _colour(self, option: Option, value):
        rgba = tuple(value) + (1.0,) * (4 - len(value))
        changed, colour = imgui.color_edit4(f"{option.name} [{option.key}]", imgui.ImVec4(*rgba))
        self._remember(option.name)
        if not changed:
            return None
        picked = (colour.x, colour.y, colour.z, colour.w)[:len(value)]
        return tuple(round(min(max(c, 0.0), 1.0) * 255) / 255 for c in picked)

    def _numbers(self, option: Option, domain: Vector, value):
        """Pairs of numbers, a drag each: a centre, or the quad's four (u, v) under a fold
        of their own (four drags cost a frame more than the rest of a panel)."""
        numbers = list(value)
        changed_any = False
        if len(numbers) > 2:
            opened = imgui.tree_node(f"{option.name} [{option.key}]: " +
                                     format_value(value))
            self._remember(option.name)
            if not opened:
                return None
        for start in range(0, len(numbers), 2):
            label = f"{option.name} {start // 2} [{option.key}]" if len(numbers) > 2 \
                else f"{option.name} [{option.key}]"
            changed, pair = imgui.drag_float2(label, numbers[start:start + 2], 0.01,
                                              domain.minimum, domain.maximum, "%.3f")
            self._remember(f"{option.name}:{start // 2}" if len(numbers) > 2 else option.name)
            if changed:
                numbers[start:start + 2] = [min(max(x, domain.minimum), domain.maximum)
                                            for x in pair]
                changed_any = True
        if len(numbers) > 2:
            imgui.tree_pop()
        return tuple(float(x) for x in numbers) if changed_any else None

    def _direction(self, option: Option, value):
        """(azimuth, elevation) in degrees, dragged on a hemisphere seen from above: the
        centre is straight up, the rim the horizon."""
        imgui.text(f"{option.name} [{option.key}]: azimuth {value[0]:.0f}, elevation "
                   f"{value[1]:.0f}")
        origin = imgui.get_cursor_screen_pos()
        imgui.invisible_button(f"##{option.name}", imgui.ImVec2(SPHERE, SPHERE))
        self._remember(option.name)
        radius = SPHERE / 2
        centre = imgui.ImVec2(origin.x + radius, origin.y + radius)
        draw = imgui.get_window_draw_list()
        draw.add_circle_filled(centre, radius, imgui.get_color_u32(imgui.Col_.frame_bg), 48)
        draw.add_circle(centre, radius, imgui.get_color_u32(imgui.Col_.border), 48)
        azimuth, elevation = math.radians(value[0] + 135.0), math.radians(value[1])
        reach = math.cos(elevation) * radius
        dot = imgui.ImVec2(centre.x + reach * math.cos(azimuth),
                           centre.y - reach * math.sin(azimuth))
        draw.add_circle_filled(dot, 5.0, imgui.get_color_u32(imgui.Col_.slider_grab_active))
        if not imgui.is_item_active():
            return None
        mouse = imgui.get_mouse_pos()
        dx, dy = (mouse.x - centre.x) / radius, -(mouse.y - centre.y) / radius
        distance = min(1.0, math.hypot(dx, dy))
        new_azimuth = (math.degrees(math.atan2(dy, dx)) - 135.0 + 180.0) % 360.0 - 180.0
        new_elevation = math.degrees(math.acos(distance))
        return (round(new_azimuth, 1), round(new_elevation, 1))

    # -- the camera, the code --------------------------------------------------------------

    def _camera(self, orbit):
        from dataclasses import replace

        opened = imgui.collapsing_header("camera")
        self._remember("camera")
        if not opened:
            return orbit
        changed_yaw, yaw = imgui.slider_float("orbit yaw", math.degrees(orbit.yaw), -180, 180,
                                              "%.0f deg")
        self._remember("camera:yaw")
        changed_pitch, pitch = imgui.slider_float("orbit pitch", math.degrees(orbit.pitch),
                                                  -83, 83, "%.0f deg")
        self._remember("camera:pitch")
        changed_zoom, zoom = imgui.slider_float("distance", orbit.zoom, 0.2, 5.0, "x %.2f",
                                                imgui.SliderFlags_.logarithmic)
        self._remember("camera:distance")
        if changed_yaw or changed_pitch or changed_zoom:
            return replace(orbit, yaw=math.radians(yaw), pitch=math.radians(pitch), zoom=zoom)
        return orbit

    def _code(self, technique: Technique, state: State, code_of, orbit) -> None:
        opened = imgui.collapsing_header("code of the picture")
        self._remember("code")
        if not opened:
            return
        changed, self.language = imgui.combo("language", self.language, list(LANGUAGES))
        self._remember("code:language")
        # Written again when the state, the camera or the language change (an animation's
        # time does not count: the code shows the frame it was written at).
        key = (technique.name, tuple(map(repr, state.values())), orbit, self.language)
        if key != self.code_key:
            self.code_key, self.code_text = key, code_of(LANGUAGES[self.language])
        if imgui.button("copy"):
            self.copy(self.code_text)
            if self.report:
                print(f"panel: copied {len(self.code_text)} characters", flush=True)
        self._remember("code:copy")
        imgui.input_text_multiline("##code", self.code_text, imgui.ImVec2(-1, 260),
                                   imgui.InputTextFlags_.read_only)
