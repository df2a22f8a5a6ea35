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
loaded machine is mostly waiting) and its peak memory. Then, once, the window's pace with
the model (`python -m app.bench.meshload FILE W H`, the real window in a child process): a
frame while nothing changes (the picture is shown again, not drawn again) and while an orbit
drag moves the camera (a sample of the triangles, app.ui.window.while_orbiting)."""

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

FIRST_FRAME_TARGET_S = 3.0
TRIANGLES = 1_000_000
RUNS = 3
PACE_FRAMES = 8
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
        pace = window_pace(path, display)
    report = {"triangles": _triangles(TRIANGLES), "size": SIZE, "runs": RUNS,
              "load_average": round(os.getloadavg()[0], 1),
              "pace": pace, "targets": {"first_frame_s": FIRST_FRAME_TARGET_S}}
    for name, runs in found.items():
        if not runs:
            report[name] = {"skipped": "no display and no Xvfb (apt-get install xvfb)"}
            continue
        walls = [run["first_frame_s"] for run in runs]
        median_run = sorted(runs, key=lambda run: run["first_frame_s"])[len(runs) // 2]
        report[name] = {"first_frame_s": statistics.median(walls), "min_s": min(walls),
                        "max_s": max(walls), "cpu_s": statistics.median(r["cpu_s"] for r in runs),
                        "peak_rss_mb": median_run["peak_rss_mb"],
                        "phases_s": median_run["phases"]}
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
    if command[3] == "run":
        process.terminate()
    process.communicate(timeout=120)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"first_frame_s": round(wall, 3), "cpu_s": round(cpu, 3),
            "peak_rss_mb": round(said["peak_rss_mb"] or 0.0), "phases": said["phases"]}


def window_pace(path: Path, display: str | None) -> dict:
    """The window's frame with the model, in a child process (the window loop's body, as the
    window item times it): while nothing changes, and while an orbit drag moves the camera
    every frame."""
    if display is None:
        return {"skipped": "no display and no Xvfb"}
    width, height = SIZE.split("x")
    done = subprocess.run([sys.executable, "-m", "app.bench.meshload", str(path), width,
                           height], capture_output=True, text=True, cwd=ROOT, timeout=600,
                          env=dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT),
                                   TEXLAB_WARMUP="0"))  # frames timed alone
    if done.returncode != 0:
        return {"skipped": f"the window did not run: {done.stderr.strip()[-300:]}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def measure_pace(path: Path, size: tuple[int, int]) -> dict:
    """In the child: texture-mapping with the model in the real window, PACE_FRAMES frames
    still and PACE_FRAMES orbiting, each timed from poll to a finished swap."""
    from types import SimpleNamespace

    import glfw

    from app import meshfile
    from app.techniques import get
    from app.ui.window import ORBIT_TRIANGLES, App, _open

    if not glfw.init():
        raise SystemExit("glfw could not initialise")
    try:
        window = _open(glfw, size, "bench")
        glfw.swap_interval(0)  # the frame's own cost, not the display's refresh
        technique = get("texture-mapping").with_model(meshfile.load(path))
        args = SimpleNamespace(texture=None, shots_dir="shots", time=0.0, paused=True)
        shell = App(glfw, window, technique, technique.state(), args, None)

        def frames(count, moving=False):
            times = []
            for step in range(count):
                if moving:
                    shell.session.pointer_moved(100 + 6 * step, 100 + 2 * step)
                start = time.perf_counter()
                glfw.poll_events()
                shell.draw(size)
                glfw.swap_buffers(window)
                shell.gl.ctx.finish()
                times.append((time.perf_counter() - start) * 1000.0)
            return statistics.median(times)

        try:
            frames(2)  # the first frame and its upload
            still = frames(PACE_FRAMES)
            shell.session.pointer_down(100, 100)
            frames(1, moving=True)  # the sample's upload
            orbit = frames(PACE_FRAMES, moving=True)
            shell.session.pointer_up(400, 200)
        finally:
            shell.release()
        return {"still_ms": still, "orbit_ms": orbit, "frames": PACE_FRAMES,
                "orbit_triangles": ORBIT_TRIANGLES}
    finally:
        glfw.terminate()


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
            f"{figures['cpu_s']:.2f} s CPU, {figures['peak_rss_mb']:.0f} MB peak |")
    pace = result.get("pace")
    if pace is not None and "skipped" not in pace:
        found.append(
            f"| the window with that model, {result['size']}: a frame while nothing changes "
            f"(shown again), and while orbiting (a sample of {pace['orbit_triangles']:,} "
            f"triangles) | | {pace['still_ms']:.0f} ms still, {pace['orbit_ms']:.0f} ms "
            f"orbiting (medians of {pace['frames']}) |")
    return found


if __name__ == "__main__":
    print(json.dumps(measure_pace(Path(sys.argv[1]), (int(sys.argv[2]), int(sys.argv[3])))))
