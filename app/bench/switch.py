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

That in-process run meets Mesa's shader cache as the machine has it. Beside it, the same
measurement runs twice more in child processes, each with a fresh private
MESA_SHADER_CACHE_DIR: once cold (a student's first run of texlab on a machine: every new
program's LLVM compile at its first draw), and once after the window's shader cache
warm-up (app.ui.warmup, for a window of the same size, run to its end first and timed) has
drawn every showcase state, which is what a switch in the window meets once the warm-up
has got that far.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from app.bench.frames import DEFAULT_SIZE, _framebuffer, _release, settle
from app.bench.timing import finished_ms

TARGET_FIRST_FRAME_MS = 50.0
STEADY_FRAMES = 3


def state_changes(renderer, options: dict) -> dict:
    size = tuple(options.get("size") or DEFAULT_SIZE)
    report = measure(renderer, size)
    try:
        report["fresh_cache"] = fresh_cache(size)
    except (OSError, RuntimeError, subprocess.CalledProcessError, ValueError) as error:
        report["fresh_cache"] = {"error": " ".join(str(error).split())[:200]}
    return report


def measure(renderer, size) -> dict:
    from app.techniques import TECHNIQUES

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


def fresh_cache(size) -> dict:
    """The measurement in a child with an empty private shader cache ("cold"), and in one
    whose cache the window's warm-up filled first ("warmed"), with the warm-up's length."""
    from app.ui import warmup

    env = {name: value for name, value in os.environ.items()
           if name not in ("MESA_SHADER_CACHE_DISABLE", "MESA_GLSL_CACHE_DISABLE")}
    env["TEXLAB_WARMUP"] = "verbose"
    found = {}
    with tempfile.TemporaryDirectory(prefix="texlab-cold-") as cold, \
            tempfile.TemporaryDirectory(prefix="texlab-warm-") as warm:
        found["cold"] = _child(size, dict(env, MESA_SHADER_CACHE_DIR=cold))
        start = time.perf_counter()
        child = warmup.start("texture-mapping", size, dict(env, MESA_SHADER_CACHE_DIR=warm))
        if child is None or child.wait() != 0:
            raise RuntimeError("the shader cache warm-up failed")
        found["warmup_s"] = time.perf_counter() - start  # at nice 19, nothing else to yield to
        found["warmed"] = _child(size, dict(env, MESA_SHADER_CACHE_DIR=warm))
    return found


def _child(size, env) -> dict:
    from app.bench.startup import ROOT

    env["PYTHONPATH"] = os.pathsep.join(filter(None, (str(ROOT), env.get("PYTHONPATH"))))
    done = subprocess.run([sys.executable, "-m", "app.bench.switch", "x".join(map(str, size))],
                          capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _upload(renderer, frame) -> None:
    from app.core.scene import ImageTexture
    from app.gpu.renderer import _all_draws

    for draw in _all_draws(frame):
        for unit in draw.material.units:
            if isinstance(unit.texture, ImageTexture):
                renderer.texture(unit.texture)


def _summary(report: dict) -> tuple[int, int, float, float]:
    """(within the target, states needing a new variant, median and worst first frame)."""
    changes = [s for figures in report["techniques"].values() for s in figures["states"]
               if s["new_variants"]]
    frames = [s["first_frame_ms"] for s in changes] or [0.0]
    return (sum(s["within_target"] for s in changes), len(changes), statistics.median(frames),
            max(frames))


def fresh_cache_rows(report: dict) -> list[str]:
    fresh = report.get("fresh_cache")
    if not fresh:
        return []
    size = "x".join(map(str, report["size"]))
    if "error" in fresh:
        return [f"| state change at {size}, fresh shader cache | not measured: "
                f"{fresh['error']} | |"]

    def said(figures):
        within, changes, median, worst = _summary(figures)
        return f"{within} of {changes} within {TARGET_FIRST_FRAME_MS:.0f} ms, median " \
               f"{median:.0f} ms, worst {worst:.0f} ms"

    found = [f"| state change at {size}, fresh shader cache (a first run on the machine) | "
             f"cold: {said(fresh['cold'])}; after the window's warm-up "
             f"({fresh['warmup_s']:.0f} s at nice 19): {said(fresh['warmed'])} | |"]
    for name in fresh["cold"]["techniques"]:
        cold, warmed = (fresh[k]["techniques"][name] for k in ("cold", "warmed"))
        if cold["changes"]:
            found.append(f"| state change, {name}, fresh shader cache | cold "
                         f"{cold['within_target']} of {cold['changes']} (median "
                         f"{cold['median_first_frame_ms']:.0f} ms, worst "
                         f"{cold['worst_first_frame_ms']:.0f}); warmed "
                         f"{warmed['within_target']} of {warmed['changes']} (median "
                         f"{warmed['median_first_frame_ms']:.0f} ms, worst "
                         f"{warmed['worst_first_frame_ms']:.0f}) | |")
    return found


def rows(report: dict) -> list[str]:
    found = fresh_cache_rows(report)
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


def main(argv: list[str]) -> int:
    """`python -m app.bench.switch WxH`: the in-process measurement alone, as one JSON line
    (fresh_cache's children: the shader cache is whatever MESA_SHADER_CACHE_DIR says)."""
    from app.gpu.context import create_headless
    from app.gpu.renderer import GpuRenderer

    size = tuple(int(n) for n in argv[0].split("x")) if argv else DEFAULT_SIZE
    gl = create_headless()
    try:
        print(json.dumps(measure(GpuRenderer(gl), size)))
    finally:
        gl.release()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
