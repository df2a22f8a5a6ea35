"""Bench items of the pixel inspector: one probe warm in process, a cold `texlab probe`
against a cold `texlab shot` of the same state (interleaved, in fresh processes), and the
window's reference view at 320 x 200 per update, every technique's default state and each
of its showcase states, as the window makes it: its helper process drawing the reference's
right part (started, and waited for, before the first update), the textures' levels kept,
and the size its Budget gives the technique (below 320 x 200 only where updates at it took
over the target; the row says so)."""

from __future__ import annotations

import sys
import tempfile
from functools import partial
from pathlib import Path

from app.bench.startup import _timed
from app.bench.timing import milliseconds, summary, timings
from app.compare import arithmetic_of, hardware_mipmapped
from app.cpu import renderer as cpu
from app.cpu.sampling import TextureStore
from app.probe import probe_frame
from app.techniques import TECHNIQUES, Inputs, get
from app.ui.reference_helper import ReferenceHelper
from app.ui.reference_view import (
    MODEL,
    REFERENCE_VIEW_SIZE,
    UPDATE_TARGET_MS,
    Budget,
    reference_view,
)

WARM_TARGET_MS = 50.0
COLD_TARGET_RATIO = 1.3
VIEW_TARGET_MS = UPDATE_TARGET_MS
COLD_RUNS = 3
HELPER_START_S = 30.0  # the reference helper's imports, on a loaded machine
# A minified, trilinear pixel: the longest story but for anisotropy.
TECHNIQUE, SETTINGS = "minification", ("filter=LINEAR_MIPMAP_LINEAR",)


def probe(renderer, options=None) -> dict:
    size = (options or {}).get("size") or (960, 600)
    pixel = (size[0] // 2, size[1] * 2 // 3)
    technique = get(TECHNIQUE)
    state = technique.state(dict(s.split("=") for s in SETTINGS))
    frame = technique.frame(state, Inputs(size, 0.0, None))
    gpu = renderer.render(frame, size)
    device = cpu.Device(arithmetic_of(MODEL), renderer.max_anisotropy,
                        {t.key: renderer.texture_levels(t) for t in hardware_mipmapped(frame)})
    textures = TextureStore()  # as the window keeps them between probes of one state
    warm = timings(lambda: probe_frame(frame, size, pixel, device, technique.name, state,
                                       MODEL, 0.0, gpu, textures))
    cold = _cold(size, pixel)
    views, sizes, showcase = {}, {}, {}
    helper = ReferenceHelper()  # the window's second process, started when F3 is first on
    helper.ready(timeout=HELPER_START_S)
    try:
        for t in TECHNIQUES:  # a store and a budget each, as the window keeps them
            textures, budget = TextureStore(), Budget()
            view = partial(_view, renderer, t, textures=textures, budget=budget, helper=helper)
            views[t.name] = timings(partial(view, t.state()), repeats=3)["median_ms"]
            sizes[t.name] = list(budget.drawn[t.name])  # the timed updates' last
            showcase[t.name] = max(_showcase_ms(partial(view, state))
                                   for state in t.showcase_states())
    finally:
        helper.close()
    return {"size": list(size), "pixel": list(pixel), "warm": warm, **cold,
            "reference_view_ms": views, "reference_view_sizes": sizes,
            "reference_view_showcase_ms": showcase,
            "reference_view_size": list(REFERENCE_VIEW_SIZE),
            "targets": {"warm_median_ms": WARM_TARGET_MS, "cold_ratio": COLD_TARGET_RATIO,
                        "reference_view_ms": VIEW_TARGET_MS}}


def _cold(size, pixel) -> dict:
    common = ["--technique", TECHNIQUE, *(a for s in SETTINGS for a in ("--set", s)),
              "--size", f"{size[0]}x{size[1]}"]
    probe_ms, shot_ms = [], []
    with tempfile.TemporaryDirectory() as folder:
        for run in range(COLD_RUNS):
            probe_ms.append(_timed([sys.executable, "-m", "app", "probe", *common,
                                    "--pixel", f"{pixel[0]},{pixel[1]}"])[0])
            shot_ms.append(_timed([sys.executable, "-m", "app", "shot", *common, "-o",
                                   str(Path(folder) / f"{run}.png")])[0])
    cold_probe, cold_shot = summary(probe_ms), summary(shot_ms)
    return {"cold_probe": cold_probe, "cold_shot": cold_shot,
            "cold_ratio": cold_probe["median_ms"] / cold_shot["median_ms"]}


def _view(renderer, technique, state, textures, budget, helper):
    """One update of the reference view, the textures' levels kept as the window keeps them,
    at the size the window's budget gives and with its helper process."""
    return reference_view(renderer, technique, state,
                          lambda at: technique.frame(state, Inputs(at, 0.0, None)),
                          REFERENCE_VIEW_SIZE, textures, budget, helper)


def _showcase_ms(view) -> float:
    """A showcase state's update after one to warm it (its textures read back), once."""
    return timings(view, repeats=1)["median_ms"]


def rows(figures: dict) -> list[str]:
    size = "x".join(map(str, figures["size"]))
    views = figures["reference_view_ms"]
    worst = max(views, key=views.get)
    view_size = "x".join(map(str, figures["reference_view_size"]))
    sizes = {name: "x".join(map(str, at)) for name, at in figures["reference_view_sizes"].items()}
    reduced = [f"{name} at {at}" for name, at in sizes.items() if at != view_size]
    showcase = figures["reference_view_showcase_ms"]
    worst_showcase = max(showcase, key=showcase.get)
    return [f"| probe: one pixel traced, warm, in process ({TECHNIQUE} trilinear, {size}) | "
            f"median {figures['warm']['median_ms']:.1f} ms (target <= {WARM_TARGET_MS:.0f} ms) "
            f"| {milliseconds(figures['warm'])} |",
            f"| probe: cold texlab probe / cold texlab shot, same state, {size} | "
            f"{figures['cold_ratio']:.2f}x (target <= {COLD_TARGET_RATIO}x) | probe "
            f"{milliseconds(figures['cold_probe'])}, shot {milliseconds(figures['cold_shot'])} |",
            f"| reference view at {view_size}, per update (every technique's default) | "
            f"worst {views[worst]:.0f} ms, {worst} (target <= {VIEW_TARGET_MS:.0f} ms); "
            + (f"reduced: {', '.join(reduced)}" if reduced else "none reduced") + " | "
            + ", ".join(f"{name} {ms:.0f}" for name, ms in views.items()) + " ms |",
            f"| reference view, per update (each technique's showcase states, the worst) | "
            f"worst {showcase[worst_showcase]:.0f} ms, {worst_showcase} "
            f"(target <= {VIEW_TARGET_MS:.0f} ms) | "
            + ", ".join(f"{name} {ms:.0f}" for name, ms in showcase.items()) + " ms |"]
