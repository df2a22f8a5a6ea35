"""Bench item: a 1M-triangle glTF from process start to its first frame (target 3 s wall).

A rippled sheet of a million triangles with UVs is written first (not timed); then, RUNS
times, interleaved, two fresh processes each draw it with texture-mapping at 1280 x 720:

- `texlab shot --mesh sheet.glb`, its first frame read back from the GPU;
- `texlab run --mesh sheet.glb`, the real window (under Xvfb where no display is set, as the
  window item does), its first frame swapped to the screen.

Each is timed in wall seconds from just before the process is started to the moment its
stderr says the first frame is presented (TEXLAB_PHASES=1, app.phases.first_frame), which
also gives its phases (import, mesh: trimesh's read, the checks, normals and the Mesh with
its digest; context or window and session; shaders; first frame: the upload and the draw).
Beside it, the CPU seconds of the whole process (the machine is shared: wall time on a
loaded machine is mostly waiting) and its peak memory, and for the window the median
interval of the next frames (it redraws every frame: what orbiting the model feels like)."""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from app.phases import FRAME_SAMPLES

FIRST_FRAME_TARGET_S = 3.0
TRIANGLES = 1_000_000
RUNS = 3
SIZE = "1280x720"
ROOT = Path(__file__).resolve().parents[2]


def meshload(renderer=None, options=None) -> dict:
    from app.bench.window import _display
    from app.tools.models import wavy_sheet, write_glb

    found: dict[str, list[dict]] = {"shot": [], "window": []}
    with tempfile.TemporaryDirectory() as folder, _display() as display:
        path = write_glb(Path(folder) / "sheet.glb", *wavy_sheet(TRIANGLES))
        shot = [sys.executable, "-m", "app", "shot", "--technique", "texture-mapping",
                "--mesh", str(path), "--size", SIZE, "-o", str(Path(folder) / "shot.png"),
                "--force"]
        window = [sys.executable, "-m", "app", "run", "--technique", "texture-mapping",
                  "--mesh", str(path), "--size", SIZE, "--paused", "--shots-dir",
                  str(Path(folder) / "shots")]
        for _ in range(RUNS):
            found["shot"].append(first_frame(shot))
            if display is not None:
                found["window"].append(first_frame(window, {"DISPLAY": display}))
    report = {"triangles": _triangles(TRIANGLES), "size": SIZE, "runs": RUNS,
              "load_average": round(os.getloadavg()[0], 1),
              "targets": {"first_frame_s": FIRST_FRAME_TARGET_S}}
    for name, runs in found.items():
        if not runs:
            report[name] = {"skipped": "no display and no Xvfb (apt-get install xvfb)"}
            continue
        walls = [run["first_frame_s"] for run in runs]
        median_run = sorted(runs, key=lambda run: run["first_frame_s"])[len(runs) // 2]
        report[name] = {"first_frame_s": statistics.median(walls), "min_s": min(walls),
                        "max_s": max(walls), "cpu_s": statistics.median(r["cpu_s"] for r in runs),
                        "peak_rss_mb": median_run["peak_rss_mb"],
                        "phases_s": median_run["phases"],
                        "frame_ms": median_run["frame_ms"]}
    return report


def first_frame(command: list[str], env: dict | None = None) -> dict:
    """Start `command` (a texlab process with TEXLAB_PHASES=1), read its stderr until it says
    its first frame is presented: the wall seconds since the start, its phases; then let a
    shot finish and close a window. Its CPU seconds, user and system, to its end."""
    environment = dict(os.environ, TEXLAB_PHASES="1", PYTHONPATH=str(ROOT), **(env or {}))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True, env=environment, cwd=ROOT)
    said, lines = None, []
    for line in process.stderr:
        if line.startswith('{"texlab_first_frame"'):
            said, wall = json.loads(line), time.perf_counter() - start
            break
        lines.append(line)
    if said is None:
        process.wait()
        raise RuntimeError(f"{command[3]} showed no first frame: {''.join(lines)[-300:]}")
    frames_ms = None
    if command[3] == "run":
        for line in process.stderr:  # the frames after the first: the window's pace
            if line.startswith('{"texlab_frames_ms"'):
                frames_ms = json.loads(line)["texlab_frames_ms"]
                break
        process.terminate()
    process.communicate(timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"first_frame_s": round(wall, 3), "cpu_s": round(cpu, 3),
            "peak_rss_mb": round(said["peak_rss_mb"] or 0.0), "phases": said["phases"],
            "frame_ms": None if frames_ms is None else statistics.median(frames_ms)}


def _triangles(triangles: int) -> int:
    side = max(1, int((triangles / 2) ** 0.5))
    return 2 * side * side


def rows(result: dict) -> list[str]:
    found = []
    for name, what in (("shot", "texlab shot"), ("window", "texlab run (the window)")):
        figures = result[name]
        if "skipped" in figures:
            found.append(f"| 1M-triangle GLB to the first frame, {what} | skipped: "
                         f"{figures['skipped']} | |")
            continue
        phases = ", ".join(f"{phase} {seconds:.2f}"
                           for phase, seconds in figures["phases_s"].items())
        found.append(
            f"| 1M-triangle GLB ({result['triangles']:,} triangles) from process start to the "
            f"first frame, {what}, {result['size']} | target <= {FIRST_FRAME_TARGET_S:.0f} s "
            f"wall; phases (s): {phases} | {figures['min_s']:.2f} / "
            f"{figures['first_frame_s']:.2f} / {figures['max_s']:.2f} s wall (min / median / "
            f"max of {result['runs']}) at load average {result['load_average']}, "
            f"{figures['cpu_s']:.2f} s CPU"
            + ("" if figures["frame_ms"] is None else f" (with the {FRAME_SAMPLES} frames after)")
            + f", {figures['peak_rss_mb']:.0f} MB peak"
            + ("" if figures["frame_ms"] is None else
               f"; then {figures['frame_ms']:.0f} ms per frame (median of the next "
               f"{FRAME_SAMPLES})") + " |")
    return found
