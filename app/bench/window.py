"""Bench item: the window's frame rate. The real window (glfw, 1280 x 720 unless --size) runs
every showcase state in a child process: each frame is the window loop's own body
(`App.frame`: poll, draw with the HUD and the panel, swap), timed the way the HUD times it,
the interval between one frame and the next, once the state's programs are all compiled
(the first frames after a change are the variant compiles', timed by the floor item). Where
no display is set, the item starts Xvfb for the run.

Per state it gives the median interval and its verdict against 60 frames per second: pass,
fail, or an exception where the floor itself (the floor item's minimal program for the same
frame, drawn in the same window) is slower than 1/60 s, with that floor figure. Beside it
stand the figure the HUD shows (the median of the loop's last intervals, Session.frame_ms),
which must agree with the bench's, and the renderer's draw alone, finish-synchronised as the
frames and floor items time it: the difference is the window's copy to the screen, the HUD,
the panel and the swap.

    python -m app.bench.window WIDTH HEIGHT [FRAMES]   (prints one JSON line)
"""

from __future__ import annotations

import json
import os
import select
import shutil
import statistics
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

FRAMES = 30  # per state, after WARM_UP frames: as many as the HUD's median takes
WARM_UP = 3
TARGET_FPS = 60.0
TARGET_MS = 1000.0 / TARGET_FPS
# The HUD's figure agrees with the bench's within this share (or HUD_SLACK_MS): the two
# medians are of the same frames, stamped at the frame's start and at its end.
HUD_AGREEMENT = 0.1
HUD_SLACK_MS = 0.5
ROOT = Path(__file__).resolve().parents[2]


def window_rates(renderer=None, options=None) -> dict:
    width, height = (options or {}).get("size") or (1280, 720)
    with _display() as display:
        if display is None:
            return {"skipped": "no display and no Xvfb (apt-get install xvfb)"}
        # No shader-cache warm-up child (app.ui.warmup): its draws would share the two cores
        # with the frames being timed.
        env = dict(os.environ, DISPLAY=display, PYTHONPATH=str(ROOT), TEXLAB_WARMUP="0")
        done = subprocess.run([sys.executable, "-m", "app.bench.window", str(width),
                               str(height), str(FRAMES)], capture_output=True, text=True,
                              env=env, cwd=ROOT, timeout=900)
    if done.returncode != 0:
        return {"skipped": f"the window did not run: {done.stderr.strip()[-300:]}"}
    report = json.loads(done.stdout.strip().splitlines()[-1])
    report["targets"] = {"fps": TARGET_FPS, "hud_agreement": HUD_AGREEMENT}
    return report


@contextmanager
def xvfb(screen: str = "1920x1080x24"):
    """A virtual X server for the `with` block: its display (":N"), or None where Xvfb is
    missing or does not start. -displayfd: Xvfb takes the first free display number itself
    and writes it down the pipe once it accepts connections (a number chosen by looking for
    lock files raced parallel test workers, and other suites on the machine, to one server)."""
    if not shutil.which("Xvfb"):
        yield None
        return
    read_end, write_end = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", screen,
                               "-nolisten", "tcp"], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, pass_fds=(write_end,))
    os.close(write_end)
    with os.fdopen(read_end) as pipe:
        number = pipe.readline().strip() if select.select([pipe], [], [], 20)[0] else ""
    try:
        yield f":{number}" if number.isdigit() else None
    finally:
        server.terminate()
        server.wait(timeout=10)


@contextmanager
def _display():
    """DISPLAY if set, else an Xvfb started for the run (None when neither is possible)."""
    if os.environ.get("DISPLAY"):
        yield os.environ["DISPLAY"]
        return
    with xvfb() as display:
        yield display


def measure(size: tuple[int, int], frames: int = FRAMES) -> dict:
    """In the child: every showcase state in the real window, its frame intervals."""
    import glfw

    from app.techniques import TECHNIQUES
    from app.techniques.base import state_label
    from app.ui.session import FrameClock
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
                    settled = _settle(app)
                    app.session.clock = FrameClock(count=frames)  # this state's frames only
                    interval = _frame_interval(app, frames)
                    hud = app.session.clock.median_ms  # what the HUD shows at its refresh
                    draw, floor = _draw_ms(app, size, frames)
                    states.append(verdict({"state": state_label(state), "window_ms": interval,
                                           "hud_ms": hud, "draw_ms": draw, "floor_ms": floor,
                                           "settle_frames": settled}))
                techniques[technique.name] = states
        finally:
            app.release()
        return {"size": list(size), "renderer": app.gl.ctx.info["GL_RENDERER"],
                "techniques": techniques}
    finally:
        glfw.terminate()


def verdict(state: dict) -> dict:
    """The state's figures with its verdict against TARGET_FPS: "pass", "exception" (the floor
    itself is slower than the target), or "fail"; and whether the HUD agrees with the bench."""
    if state["window_ms"] <= TARGET_MS:
        state["verdict"] = "pass"
    elif state["floor_ms"] > TARGET_MS:
        state["verdict"] = "exception"
    else:
        state["verdict"] = "fail"
    state["hud_agrees"] = abs(state["hud_ms"] - state["window_ms"]) <= max(
        HUD_AGREEMENT * state["window_ms"], HUD_SLACK_MS)
    return state


def _settle(app, most: int = 64) -> int:
    """Frames drawn until the state compiles no new program (a frame of many states gets
    its specialised programs a few per frame); how many it took."""
    for frame in range(1, most + 1):
        compiled = len(app.renderer.shaders.compile_ms)
        app.frame()
        if len(app.renderer.shaders.compile_ms) == compiled:
            return frame
    return most


def _frame_interval(app, frames: int) -> float:
    """The median interval between frames: the window loop's body, as the HUD times it."""
    stamps = []
    for _ in range(WARM_UP + frames + 1):
        app.frame()
        stamps.append(time.perf_counter())
    shown = stamps[WARM_UP:]
    intervals = [(b - a) * 1000.0 for a, b in zip(shown[:-1], shown[1:], strict=True)]
    return statistics.median(intervals)


def _draw_ms(app, size, frames: int) -> tuple[float, float]:
    """The renderer's part alone and the floor's (the floor item's minimal program for the
    same frame), interleaved and finish-synchronised as the frames and floor items time
    them."""
    from app.bench.floor import Floor
    from app.bench.timing import finished_ms
    from app.techniques import Inputs

    frame = app.session.technique.frame(app.session.state, Inputs(size, app.session.time))
    target, ctx = app.presenter.target(size), app.gl.ctx
    floor = Floor(app.renderer)
    try:
        view = floor.prepare(frame)
        floor.draw(view, target, size)  # its programs compiled before it is timed
        draws, floors = [], []
        for _ in range(max(3, frames // 3)):
            draws.append(finished_ms(ctx, lambda: app.renderer.draw(frame, target, size)))
            floors.append(finished_ms(ctx, lambda: floor.draw(view, target, size)))
    finally:
        floor.release()
    return statistics.median(draws), statistics.median(floors)


def rows(report: dict) -> list[str]:
    if "skipped" in report:
        return [f"| window frame rate | skipped: {report['skipped']} | |"]
    size = "x".join(map(str, report["size"]))
    found = []
    for name, states in report["techniques"].items():
        failed = [s for s in states if s["verdict"] == "fail"]
        excepted = [s for s in states if s["verdict"] == "exception"]
        agree = sum(s["hud_agrees"] for s in states)
        slowest = max(states, key=lambda s: s["window_ms"])
        fails = ", ".join(f"{s['state']} {s['window_ms']:.1f} ms (draw {s['draw_ms']:.1f}, "
                          f"floor {s['floor_ms']:.1f})" for s in failed) or "none"
        exceptions = ", ".join(f"{s['state']} {s['window_ms']:.1f} ms (floor "
                               f"{s['floor_ms']:.1f})" for s in excepted) or "none"
        passed = len(states) - len(failed) - len(excepted)
        found.append(f"| window, {name} at {size} | {passed} of {len(states)} states at "
                     f"{TARGET_FPS:.0f} fps or more; FAIL: {fails}; "
                     f"exceptions, the floor itself under {TARGET_FPS:.0f} fps: {exceptions}; "
                     f"slowest {1000.0 / slowest['window_ms']:.0f} fps; the HUD agrees in "
                     f"{agree} of {len(states)}; draw alone "
                     f"{statistics.median(s['draw_ms'] for s in states):.1f} ms median | "
                     f"{statistics.median(s['window_ms'] for s in states):.1f} ms median |")
    return found


if __name__ == "__main__":
    print(json.dumps(measure((int(sys.argv[1]), int(sys.argv[2])),
                             int(sys.argv[3]) if len(sys.argv) > 3 else FRAMES)))
