"""`texlab bench`: the performance figures of the project, measured in one run.

Every figure is the min / median / max of several repetitions (or the median over states),
and where a target is a ratio its baseline is measured in the same run, because this machine
is shared and noisy. The items, in the order `texlab bench` runs them:

frames     frame cost per technique: Python at 1 x 1, GPU at 1280 x 720 (app.bench.frames)
floor      texlab's frame against the minimal program for the same picture (app.bench.floor)
switch     the first frame after a state change, its compiles, per showcase state (app.bench.switch)
window     the real window's frame interval per showcase state, under Xvfb if need be
panel      the same with the window's panel open, and a slider drag's frames to the picture
startup    cold `texlab shot` against a minimal baseline script (app.bench.startup)
reference  the CPU reference per 256 x 256 frame, every state (app.bench.reference)
sampling   the reference's bilinear throughput against scipy and OpenCV
conformance  compare's cost per state, conformance model over spec model (target 1.5x)
mipchain   the CPU mip chains against Pillow and glGenerateMipmap (app.bench.images)
normalmap  `texlab normalmap`'s CPU and GPU paths
studio     the studio's slider to updated preview, on each path (app.bench.studio)
bake       the lightmap bake of the default room (app.bench.bake)
pathtrace  the bake's irradiance against Mitsuba 3's path tracer (app.bench.pathtrace)
gather     the indirect gather by Embree rays against GPU hemicubes (app.bench.gather)
meshload   a 1M-triangle GLB from process start to its first frame, shot and window
scenebake  `texlab bake --scene` on a 57k-triangle glTF (app.bench.scenebake)
memory     peak RSS of `texlab gallery` (app.bench.processes)
suite      the test suite's wall time
jobs       `compare --all --jobs 2` against `--jobs 1` (app.bench.jobs)
soak       2,000 headless switches: GL objects back to baseline, RSS growth (app.bench.soak)
probe      the pixel inspector: one probe warm, cold probe against cold shot, the reference
           view per update (app.bench.probe)
"""

from __future__ import annotations

import os

from app.bench import (
    bake,
    floor,
    frames,
    gather,
    images,
    jobs,
    meshload,
    panel,
    pathtrace,
    processes,
    reference,
    scenebake,
    soak,
    startup,
    studio,
    switch,
    window,
)
from app.bench import probe as probe_item
from app.progress import Progress

# name: (measure(renderer, options), rows(result) for the markdown table)
ITEMS = {
    "frames": (frames.frame_cost, frames.rows),
    "floor": (floor.floor_ratios, floor.rows),
    "switch": (switch.state_changes, switch.rows),
    "window": (window.window_rates, window.rows),
    "panel": (panel.panel_cost, panel.rows),
    "startup": (startup.startup, startup.rows),
    "reference": (None, reference.frame_rows),  # measured with its own progress, below
    "sampling": (reference.sampling, reference.sampling_rows),
    "conformance": (reference.conformance_cost, reference.conformance_rows),
    "mipchain": (lambda renderer, options: images.mipchain(renderer), images.mipchain_rows),
    "normalmap": (lambda renderer, options: images.normal_maps(renderer),
                  images.normal_map_rows),
    "studio": (studio.slider_to_preview, studio.rows),
    "bake": (bake.bake, bake.rows),
    "pathtrace": (pathtrace.pathtrace, pathtrace.rows),
    "gather": (gather.gather, gather.rows),
    "meshload": (meshload.meshload, meshload.rows),
    "scenebake": (scenebake.scenebake, scenebake.rows),
    "memory": (processes.gallery_memory, processes.memory_rows),
    "suite": (processes.test_suite, processes.suite_rows),
    "jobs": (jobs.compare_jobs, jobs.rows),
    "soak": (soak.soak, soak.rows),
    "probe": (probe_item.probe, probe_item.rows),
}


def run(only: str | None, renderer, options: dict | None = None) -> dict:
    options = options or {}
    chosen = [only] if only else list(ITEMS)
    report = {"machine": {"cores": os.cpu_count(), "renderer": renderer.gl.renderer}}
    progress = Progress("bench", len(chosen))
    for name in chosen:
        if name == "reference":
            report[name] = _reference(renderer, options)
        else:
            report[name] = ITEMS[name][0](renderer, options)
        progress.step(name)
    progress.done(f"{len(chosen)} items")
    return report


def _reference(renderer, options: dict) -> dict:
    progress = Progress("bench reference", reference.state_count())
    result = reference.reference_frames(renderer, options, progress.step)
    progress.done("every state")
    return result


def markdown(report: dict) -> str:
    """The table the README's performance section shows."""
    machine = report["machine"]
    rows = [f"{machine['cores']} cores, {machine['renderer']}", "",
            "| item | figure | min / median / max |", "|---|---|---|"]
    for name, (_, item_rows) in ITEMS.items():
        if name in report:
            rows += item_rows(report[name])
    return "\n".join(rows)
