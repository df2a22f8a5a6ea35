"""Bench item: the cost of a frame, for each technique's showcase states.

- Python: frames drawn into a 1 x 1 viewport, where rasterising costs nothing, so what is
  left is building the Frame, state changes and draw calls (under llvmpipe a draw call's
  own CPU time is part of it, as it would be with any driver);
- GPU: the frame at the bench size (1280 x 720 unless --size), synchronised with glFinish
  before and after, and by a GL timer query (GL_TIME_ELAPSED) beside it. llvmpipe answers
  timer queries with the time to record the commands, not to run them (about 0 ms), so
  the table shows the synchronised time;
- and whether the renderer's live GL objects after the timed frames are those it had after
  the warm-up frame: steady frames allocate none.
"""

from __future__ import annotations

import statistics
import time

PYTHON_FRAMES = 30
GPU_FRAMES = 5
PYTHON_TARGET_MS = 0.3
DEFAULT_SIZE = (1280, 720)


def frame_cost(renderer, options: dict) -> dict:
    from app.techniques import TECHNIQUES

    size = tuple(options.get("size") or DEFAULT_SIZE)
    tiny, full = _framebuffer(renderer.ctx, (1, 1)), _framebuffer(renderer.ctx, size)
    techniques = {}
    try:
        for technique in TECHNIQUES:
            renderer.release_all()  # as the window switches: only this technique's objects
            techniques[technique.name] = _technique(renderer, technique, tiny, full, size)
    finally:
        for framebuffer in (tiny, full):
            _release(framebuffer)
    return {"size": list(size), "renderer": renderer.gl.renderer, "techniques": techniques,
            "targets": {"python_median_ms": PYTHON_TARGET_MS}}


def _technique(renderer, technique, tiny, full, size) -> dict:
    from app.techniques import Inputs

    states = []
    for state in technique.showcase_states():
        if technique.unavailable(state, renderer.features):
            continue  # an OpenGL 3.3 context cannot draw the LOD heat map
        def frame_at(t, frame_size, state=state):
            return technique.frame(state, Inputs(frame_size, t))

        settle(renderer, frame_at(0.0, (1, 1)), tiny, (1, 1))  # warm-up: uploads, programs
        before = renderer.live_objects()
        python_ms = _python_ms(renderer, lambda t, f=frame_at: f(t, (1, 1)), tiny)
        steady = renderer.live_objects() == before
        gpu_ms, query_ms = _gpu_ms(renderer, lambda t, f=frame_at: f(t, size), full, size)
        states.append((python_ms, gpu_ms, steady, state, query_ms))
    worst = max(states, key=lambda s: s[0])
    return {"python_median_ms": statistics.median(s[0] for s in states),
            "python_worst_ms": worst[0], "python_worst_state": worst[3],
            "gpu_median_ms": statistics.median(s[1] for s in states),
            "timer_query_median_ms": statistics.median(s[4] for s in states),
            "steady_objects": all(s[2] for s in states), "states": len(states)}


def settle(renderer, frame, target, size, most: int = 64) -> None:
    """Draw `frame` until it compiles no new program (its first frame compiles them all:
    GpuRenderer.variant; the loop guards against a renderer that spreads them)."""
    for _ in range(most):
        compiled = len(renderer.shaders.compile_ms)
        renderer.draw(frame, target, size)
        if len(renderer.shaders.compile_ms) == compiled:
            return


def _python_ms(renderer, frame_at, target) -> float:
    """Median wall time of building and submitting a frame at 1 x 1."""
    samples = []
    for n in range(PYTHON_FRAMES):
        start = time.perf_counter()
        renderer.draw(frame_at(n / 30.0), target, (1, 1))
        samples.append((time.perf_counter() - start) * 1000.0)
    renderer.ctx.finish()
    return statistics.median(samples)


def _gpu_ms(renderer, frame_at, target, size) -> tuple[float, float]:
    """Median time of a frame at `size`: glFinish-synchronised wall time, and the timer
    query's GL_TIME_ELAPSED."""
    synchronised, queried = [], []
    query = renderer.ctx.query(time=True)
    for n in range(GPU_FRAMES):
        frame = frame_at(n / 30.0)
        renderer.ctx.finish()
        start = time.perf_counter()
        with query:
            renderer.draw(frame, target, size)
        renderer.ctx.finish()
        synchronised.append((time.perf_counter() - start) * 1000.0)
        queried.append(query.elapsed / 1e6)
    return statistics.median(synchronised), statistics.median(queried)


def _framebuffer(ctx, size):
    return ctx.framebuffer([ctx.renderbuffer(size, 4)], ctx.depth_renderbuffer(size))


def _release(framebuffer) -> None:
    for attachment in (*framebuffer.color_attachments, framebuffer.depth_attachment):
        attachment.release()
    framebuffer.release()


def rows(frames: dict) -> list[str]:
    size = "x".join(map(str, frames["size"]))
    found = []
    for name, figures in frames["techniques"].items():
        steady = "" if figures["steady_objects"] else "; allocates GL objects per frame"
        found.append(f"| frame, {name} ({figures['states']} states) | Python "
                     f"{figures['python_median_ms']:.3f} ms median (target <= "
                     f"{PYTHON_TARGET_MS} ms), worst state {figures['python_worst_ms']:.3f}"
                     f"{steady} | GPU {figures['gpu_median_ms']:.2f} ms at {size} (finish) |")
    return found
