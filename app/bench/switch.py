"""Bench item: the first frame after a state change. For every showcase state, coming from
the state before it in the showcase (the first from the last) with the renderer's caches
emptied as a technique switch empties them (so none of the state's own programs is
compiled yet: a cold variant cache for it), the state's first frame is timed,
glFinish-synchronised: its new programs' compile and link, llvmpipe's JIT of them at their
first draw (from Mesa's on-disk shader cache after the first run on a machine;
MESA_SHADER_CACHE_DISABLE=true times the cold LLVM compile) and the drawing itself. The
textures the state meets first are uploaded (and their levels built, where the CPU builds
them) just before, timed apart: they are no variant's cost. Beside it: its steady frame,
how many new specialised variants the state needs and how many programs its first frame
compiled (one per new variant, or one per outline where a frame needs more than
MAX_NEW_VARIANTS_PER_FRAME: GpuRenderer.variant).
The target is on the states that need a new variant; a state whose own steady frame is
over the target cannot meet it, and is named.
"""

from __future__ import annotations

import statistics

from app.bench.frames import DEFAULT_SIZE, _framebuffer, _release, settle
from app.bench.timing import finished_ms

TARGET_FIRST_FRAME_MS = 50.0
STEADY_FRAMES = 3


def state_changes(renderer, options: dict) -> dict:
    from app.techniques import TECHNIQUES

    size = tuple(options.get("size") or DEFAULT_SIZE)
    target = _framebuffer(renderer.ctx, size)
    techniques = {}
    try:
        for technique in TECHNIQUES:
            techniques[technique.name] = _technique(renderer, technique, target, size)
    finally:
        renderer.release_all()
        _release(target)
    return {"size": list(size), "techniques": techniques,
            "targets": {"first_frame_ms": TARGET_FIRST_FRAME_MS}}


def _technique(renderer, technique, target, size) -> dict:
    from app.gpu.renderer import _all_draws, variant_of
    from app.techniques import Inputs
    from app.techniques.base import state_label

    states = [s for s in technique.showcase_states()
              if not technique.unavailable(s, renderer.features)]
    rows = []
    for index, state in enumerate(states):
        renderer.release_all()
        before = technique.frame(states[index - 1], Inputs(size, 0.0))
        settle(renderer, before, target, size)
        frame = technique.frame(state, Inputs(size, 0.0))
        new = {variant_of(d.material) for d in _all_draws(frame)} - set(renderer.shaders.programs)
        uploads_ms = finished_ms(renderer.ctx, lambda frame=frame: _upload(renderer, frame))
        compiled = len(renderer.shaders.compile_ms)
        first_ms = finished_ms(renderer.ctx, lambda frame=frame: renderer.draw(frame, target, size))
        compiles = renderer.shaders.compile_ms[compiled:]
        steady_ms = statistics.median(
            finished_ms(renderer.ctx, lambda frame=frame: renderer.draw(frame, target, size))
            for _ in range(STEADY_FRAMES))
        compile_ms = sum(ms for _, ms in compiles)
        rows.append({"state": state_label(state), "first_frame_ms": first_ms,
                     "steady_ms": steady_ms, "uploads_ms": uploads_ms, "new_variants": len(new),
                     "programs_compiled": len(compiles), "compile_ms": compile_ms,
                     "rest_ms": max(0.0, first_ms - steady_ms - compile_ms),
                     "shared": len(compiles) < len(new),
                     "within_target": first_ms <= TARGET_FIRST_FRAME_MS,
                     "slow_frame": steady_ms > TARGET_FIRST_FRAME_MS})
    changes = [r for r in rows if r["new_variants"]]
    worst = max(changes, key=lambda r: r["first_frame_ms"], default=None)
    return {"states": rows, "changes": len(changes),
            "within_target": sum(r["within_target"] for r in changes),
            "worst_first_frame_ms": worst["first_frame_ms"] if worst else 0.0,
            "worst_state": worst["state"] if worst else None,
            "median_first_frame_ms": statistics.median(r["first_frame_ms"] for r in changes)
            if changes else 0.0}


def _upload(renderer, frame) -> None:
    from app.core.scene import ImageTexture
    from app.gpu.renderer import _all_draws

    for draw in _all_draws(frame):
        for unit in draw.material.units:
            if isinstance(unit.texture, ImageTexture):
                renderer.texture(unit.texture)


def rows(report: dict) -> list[str]:
    found = []
    size = "x".join(map(str, report["size"]))
    for name, figures in report["techniques"].items():
        if not figures["changes"]:
            found.append(f"| state change, {name} at {size} | no showcase state needs a new "
                         f"variant (they share their programs) | |")
        else:
            changes = [s for s in figures["states"] if s["new_variants"]]
            extra = statistics.median(s["first_frame_ms"] - s["steady_ms"] for s in changes)
            found.append(f"| state change, {name} at {size} | first frame of a state needing "
                         f"new variants: {figures['within_target']} of {figures['changes']} "
                         f"within {TARGET_FIRST_FRAME_MS:.0f} ms, median "
                         f"{figures['median_first_frame_ms']:.0f} ms ({extra:.0f} ms over its "
                         f"steady frame), worst {figures['worst_first_frame_ms']:.0f} ms "
                         f"({figures['worst_state']}) | |")
        for state in figures["states"]:
            if state["shared"]:
                compiles = (f"{state['new_variants']} new variants, "
                            f"{state['programs_compiled']} programs compiled (shared)")
            else:
                compiles = (f"{state['new_variants']} new variants, "
                            f"{state['programs_compiled']} compiled")
            notes = [compiles, f"compile and link {state['compile_ms']:.1f} ms"]
            if state["uploads_ms"] >= 1.0:
                notes.append(f"textures uploaded before it {state['uploads_ms']:.0f} ms")
            if state["slow_frame"]:
                notes.append(f"its own frame is over {TARGET_FIRST_FRAME_MS:.0f} ms")
            found.append(f"| state change, {name}: {state['state']} | "
                         f"{state['first_frame_ms']:.1f} ms; {', '.join(notes)} | "
                         f"steady {state['steady_ms']:.1f} ms |")
    return found
