"""Bench item: the window's frame rate. The real window (glfw, 1280 x 720 unless --size) runs
every showcase state for a few frames in a child process, each frame the window loop's own
body (poll, draw with the HUD, swap), timed the way the HUD times it: the interval between
one frame and the next. Where no display is set, the item starts Xvfb for the run. Beside
each figure stand the figure the HUD showed (its last interval), and the renderer's draw
alone in the same window, finish-synchronised as the frames and floor items time it, so the
HUD and the bench can be read against each other: the difference is the window's copy to
the screen, the HUD and the swap.

    python -m app.bench.window WIDTH HEIGHT   (prints one JSON line)
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

FRAMES = 10  # per state, after WARM_UP frames
WARM_UP = 2
TARGET_FPS = 60.0
ROOT = Path(__file__).resolve().parents[2]


def window_rates(renderer=None, options=None) -> dict:
    width, height = (options or {}).get("size") or (1280, 720)
    with _display() as display:
        if display is None:
            return {"skipped": "no display and no Xvfb (apt-get install xvfb)"}
        env = dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT))
        done = subprocess.run([sys.executable, "-m", "app.bench.window", str(width),
                               str(height)], capture_output=True, text=True, env=env, cwd=ROOT,
                              timeout=600)
    if done.returncode != 0:
        return {"skipped": f"the window did not run: {done.stderr.strip()[-300:]}"}
    report = json.loads(done.stdout.strip().splitlines()[-1])
    report["targets"] = {"fps": TARGET_FPS}
    return report


class _display:
    """DISPLAY if set, else an Xvfb started for the run (None when neither is possible)."""

    def __enter__(self):
        self.server = None
        if os.environ.get("DISPLAY"):
            return os.environ["DISPLAY"]
        if not shutil.which("Xvfb"):
            return None
        number = next(n for n in range(150, 250) if not Path(f"/tmp/.X{n}-lock").exists())
        self.server = subprocess.Popen(["Xvfb", f":{number}", "-screen", "0", "1920x1080x24",
                                        "-nolisten", "tcp"], stdout=subprocess.DEVNULL,
                                       stderr=subprocess.DEVNULL)
        for _ in range(100):
            if Path(f"/tmp/.X11-unix/X{number}").exists():
                return f":{number}"
            time.sleep(0.05)
        return None

    def __exit__(self, *exc):
        if self.server is not None:
            self.server.terminate()
            self.server.wait(timeout=10)


def measure(size: tuple[int, int]) -> dict:
    """In the child: every showcase state in the real window, its frame intervals."""
    import glfw

    from app.techniques import TECHNIQUES
    from app.techniques.base import state_label
    from app.ui.window import App, _open

    if not glfw.init():
        raise SystemExit("glfw could not initialise")
    try:
        window = _open(glfw, size, "bench")
        glfw.swap_interval(0)  # the frame's own cost, not the display's refresh
        args = SimpleNamespace(texture=None, shots_dir="shots", time=0.0, paused=True)
        app = App(glfw, window, TECHNIQUES[0], TECHNIQUES[0].state(), args, None)
        techniques = {}
        try:
            for index, technique in enumerate(TECHNIQUES):
                app.session.switch(index)
                states = []
                for state in technique.showcase_states():
                    if technique.unavailable(state, app.renderer.features):
                        continue  # an OpenGL 3.3 context cannot draw the LOD heat map
                    app.session.states[technique.name] = dict(state)
                    interval = _frame_interval(glfw, window, app, size)
                    states.append({"state": state_label(state), "window_ms": interval,
                                   "hud_ms": app.frame_ms, "draw_ms": _draw_ms(app, size)})
                techniques[technique.name] = states
        finally:
            app.release()
        return {"size": list(size), "renderer": app.gl.ctx.info["GL_RENDERER"],
                "techniques": techniques}
    finally:
        glfw.terminate()


def _frame_interval(glfw, window, app, size) -> float:
    """The median interval between frames: the window loop's body, as the HUD times it."""
    stamps = []
    for frame in range(WARM_UP + FRAMES + 1):
        if frame == WARM_UP + FRAMES:
            app.hud_updated = 0.0  # the HUD takes this last interval as its figure
        glfw.poll_events()
        app.draw(size)
        glfw.swap_buffers(window)
        app.gl.ctx.finish()
        stamps.append(time.perf_counter())
    shown = stamps[WARM_UP:]
    intervals = [(b - a) * 1000.0 for a, b in zip(shown[:-1], shown[1:], strict=True)]
    return statistics.median(intervals)


def _draw_ms(app, size) -> float:
    """The renderer's part alone, finish-synchronised: what the frames and floor items time."""
    from app.techniques import Inputs

    frame = app.session.technique.frame(app.session.state, Inputs(size, app.session.time))
    target, ctx, samples = app.presenter.target(size), app.gl.ctx, []
    for _ in range(FRAMES):
        ctx.finish()
        start = time.perf_counter()
        app.renderer.draw(frame, target, size)
        ctx.finish()
        samples.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(samples)


def rows(report: dict) -> list[str]:
    if "skipped" in report:
        return [f"| window frame rate | skipped: {report['skipped']} | |"]
    size = "x".join(map(str, report["size"]))
    found = []
    for name, states in report["techniques"].items():
        slowest = max(states, key=lambda s: s["window_ms"])
        below = [s["state"] for s in states if 1000.0 / s["window_ms"] < TARGET_FPS]
        found.append(f"| window, {name} at {size} | slowest {1000.0 / slowest['window_ms']:.0f} "
                     f"fps ({slowest['state']}); under {TARGET_FPS:.0f} fps: "
                     f"{', '.join(below) or 'none'}; the renderer's draw alone "
                     f"{statistics.median(s['draw_ms'] for s in states):.1f} ms median | "
                     f"{statistics.median(s['window_ms'] for s in states):.1f} ms median |")
    return found


if __name__ == "__main__":
    print(json.dumps(measure((int(sys.argv[1]), int(sys.argv[2])))))
