"""Bench item: the window's panel (Dear ImGui through app.ui.imgui_layer).

- Python cost of a frame with the panel open, per technique: the scene at 1 x 1 (as the
  frames item) plus the panel's widgets laid out for a 640 x 400 window, rendered, and drawn
  into a 1 x 1 framebuffer (so that, as in the frames item, rasterising costs nothing and
  what is left is Python and the draw calls' own CPU time); the scene alone beside it;
- a slider drag: mouse events into ImGui over a technique's first slider, frame by frame,
  and the number of frames from the one whose panel changed the value to the first one whose
  picture shows it (1: the next frame).
"""

from __future__ import annotations

import statistics
import time

FRAMES = 30
PANEL_SIZE = (640, 400)
PANEL_TARGET_MS = 0.6


def panel_cost(renderer, options: dict) -> dict:
    from app.core.orbit import Orbit
    from app.techniques import TECHNIQUES
    from app.ui.imgui_layer import ImguiLayer
    from app.ui.panel import Panel

    ctx = renderer.ctx
    screen = ctx.framebuffer([ctx.renderbuffer(PANEL_SIZE, 4)])
    tiny = renderer.target((1, 1))
    screen.use()
    layer = ImguiLayer(renderer.gl)
    panel = Panel(copy=lambda text: None, report=False)
    techniques = {}
    try:
        for technique in TECHNIQUES:
            renderer.release_all()
            tiny = renderer.target((1, 1))
            with_panel, alone = [], []
            for state in technique.showcase_states():
                with_panel.append(_median_ms(renderer, layer, panel, technique, state, tiny,
                                             screen, Orbit(), True))
                alone.append(_median_ms(renderer, layer, panel, technique, state, tiny,
                                        screen, Orbit(), False))
            techniques[technique.name] = {
                "python_median_ms": statistics.median(with_panel),
                "python_worst_ms": max(with_panel),
                "without_panel_median_ms": statistics.median(alone),
                "states": len(with_panel)}
        drag = slider_drag(renderer, layer, panel, screen)
    finally:
        layer.release()
        screen.color_attachments[0].release()
        screen.release()
    return {"size": list(PANEL_SIZE), "techniques": techniques, "slider_drag": drag,
            "targets": {"python_median_ms": PANEL_TARGET_MS, "frames_to_draw": 1}}


def _median_ms(renderer, layer, panel, technique, state, tiny, screen, orbit, open_) -> float:
    from app.techniques import Inputs

    samples = []
    for n in range(FRAMES + 1):
        start = time.perf_counter()
        renderer.draw(technique.frame(state, Inputs((1, 1), n / 30.0)), tiny, (1, 1))
        if open_:
            screen.use()
            layer.new_frame(n / 30.0)  # ImGui's display: the bound 640 x 400 framebuffer
            panel.draw(technique, state, renderer.features, PANEL_SIZE, orbit, lambda _: "")
            layer.render(tiny)
        if n:  # the first frame builds the panel's font atlas
            samples.append((time.perf_counter() - start) * 1000.0)
    renderer.ctx.finish()
    return statistics.median(samples)


def slider_drag(renderer, layer, panel, screen) -> dict:
    """Drag texture-mapping's rotate slider; count the frames until the picture shows it."""
    import numpy as np

    from app.core.orbit import Orbit
    from app.techniques import Inputs, get

    technique = get("texture-mapping")
    state = technique.state()
    panel.record = True  # where the slider is
    size = (64, 40)
    pictures, changed_at, shown_at = [], None, None
    x, y, width, height = None, None, None, None
    for n in range(12):
        picture = renderer.render(technique.frame(state, Inputs(size)), size)
        pictures.append(picture)
        if changed_at is not None and shown_at is None and \
                not np.array_equal(picture, pictures[changed_at]):
            shown_at = n  # the first picture that differs from the one before the change
        screen.use()
        if x is not None:  # the pointer on the slider, pressed, then moving right
            layer.io.add_mouse_pos_event(x + width * (0.5 + 0.05 * n), y + height / 2)
            layer.io.add_mouse_button_event(0, n >= 3)
        layer.new_frame(n / 30.0)
        changes, _ = panel.draw(technique, state, renderer.features, PANEL_SIZE, Orbit(),
                                lambda _: "")
        layer.render(screen)
        x, y, width, height = panel.widgets["rotate"]
        if changes and changed_at is None:
            changed_at = n
        state = {**state, **changes}
    return {"changed_in_frame": changed_at, "drawn_in_frame": shown_at,
            "frames_to_draw": None if None in (changed_at, shown_at) else shown_at - changed_at}


def rows(result: dict) -> list[str]:
    found = []
    for name, figures in result["techniques"].items():
        found.append(f"| panel open, {name} ({figures['states']} states) | Python "
                     f"{figures['python_median_ms']:.3f} ms median (target <= "
                     f"{PANEL_TARGET_MS} ms; without the panel "
                     f"{figures['without_panel_median_ms']:.3f}) | worst state "
                     f"{figures['python_worst_ms']:.3f} ms |")
    drag = result["slider_drag"]
    found.append(f"| slider drag | drawn {drag['frames_to_draw']} frame(s) after the panel "
                 "changed the value (target 1) | |")
    return found
