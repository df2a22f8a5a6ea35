"""Mesa's shader cache warmed in the background, for the states the window switches to next.

On llvmpipe a program's first draw JITs its fragment shader with LLVM: 40-130 ms for one
program on an idle machine, far over the 50 ms a state change may take, unless the compiled
code is in Mesa's on-disk shader cache (~/.cache/mesa_shader_cache), as it is from the
second run on a machine on. The window therefore starts, after its first frame, a child
process at the lowest CPU priority (os.nice) that draws each showcase state once, the
window's technique first and then the others, through the same GpuRenderer, offscreen, in a
headless EGL context of the same driver. llvmpipe's cache key of a shader variant is the
shader (its NIR) and the variant's state (the colour and depth formats, the samplers',
blending's and depth test's settings), not the framebuffer's size nor the kind of context,
so what the child compiles is what the window's next state change finds in the cache. The
child draws into a framebuffer like the window's own (app.ui.present.screen_target: an 8-bit
RGBA texture stored B8G8R8A8 and a 24-bit depth renderbuffer), since
the formats are in the key, and of the window's size:
not for the key's sake, but because a frame's content depends on it (the blend-modes
table's labels and bump-mapping's legend are drawn only where there is room, with programs
and textures of their own, so a 16 x 16 warm-up leaves them cold).

It never stands in the window's way: it starts after the first frame, is killed when the
window closes, and its failure changes nothing (TEXLAB_WARMUP=verbose says one line on
stderr of how it went). MESA_SHADER_CACHE_DISABLE (or the older MESA_GLSL_CACHE_DISABLE)
set true: there is no cache to warm and nothing is started; TEXLAB_WARMUP=0 turns it off.
`texlab shot` never starts it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

VARIABLE = "TEXLAB_WARMUP"  # 0: no warm-up; verbose: the child says how it went on stderr
NICENESS = 19


def cache_disabled(environ=None) -> bool:
    """Whether Mesa's on-disk shader cache is switched off (Mesa's own boolean words)."""
    environ = os.environ if environ is None else environ
    return any(environ.get(name, "").strip().lower() in ("1", "true", "y", "yes")
               for name in ("MESA_SHADER_CACHE_DISABLE", "MESA_GLSL_CACHE_DISABLE"))


def start(technique_name: str, size, environ=None, states: int | None = None
          ) -> subprocess.Popen | None:
    """The warm-up child for a window of `size` showing `technique_name` (at most `states`
    states drawn, default all), or None where it has nothing to do (the cache disabled,
    TEXLAB_WARMUP=0) or could not start."""
    environ = dict(os.environ if environ is None else environ)
    if cache_disabled(environ) or environ.get(VARIABLE, "").strip() == "0":
        return None
    verbose = environ.get(VARIABLE, "").strip() == "verbose"
    root = str(Path(__file__).resolve().parents[2])  # app/ importable wherever texlab runs
    environ["PYTHONPATH"] = os.pathsep.join(filter(None, (root, environ.get("PYTHONPATH"))))
    command = [sys.executable, "-m", "app.ui.warmup", technique_name, "x".join(map(str, size))]
    try:
        child = subprocess.Popen(
            command + ([] if states is None else [str(states)]),
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=None if verbose else subprocess.DEVNULL, env=environ, close_fds=True,
            start_new_session=True)  # Ctrl-C in the terminal is the window's alone
    except OSError as error:
        if verbose:
            print(f"texlab: no shader cache warm-up ({error})", file=sys.stderr, flush=True)
        return None
    if verbose:
        print(f"texlab: shader cache warm-up started (pid {child.pid})", file=sys.stderr,
              flush=True)
    return child


def stop(child: subprocess.Popen | None) -> None:
    """The child gone, at once: what it cached so far stays (Mesa writes each entry to a
    temporary file and renames it), what it had not reached is compiled on demand."""
    if child is None:
        return
    if child.poll() is None:
        child.kill()
    try:
        child.wait(timeout=5)
    except subprocess.TimeoutExpired:
        pass


def order(technique_name: str) -> list:
    """The techniques in the order their states are warmed: the window's own first (its keys
    reach those states next), then the others in the registry's order."""
    from app.techniques import TECHNIQUES

    return sorted(TECHNIQUES, key=lambda technique: technique.name != technique_name)


def warm(technique_name: str, renderer, size, states: int | None = None) -> int:
    """Each showcase state of each technique (in `order`) drawn once with `renderer`, each
    technique's GL objects released after it as a technique switch releases them; how many
    states were drawn (at most `states` where given)."""
    from app.techniques import Inputs
    from app.ui.present import release_screen_target, screen_target

    ctx = renderer.ctx
    target = screen_target(renderer.gl, size)  # the window's target's formats: in the key
    drawn = 0
    try:
        for technique in order(technique_name):
            for state in technique.showcase_states():
                if technique.unavailable(state, renderer.features):
                    continue
                if states is not None and drawn >= states:
                    return drawn
                renderer.draw(technique.frame(state, Inputs(size, 0.0)), target, size)
                ctx.finish()  # the JIT happens at the draw: done before the next state
                drawn += 1
            renderer.release_all()
    finally:
        renderer.release_all()
        release_screen_target(renderer.gl, target)
    return drawn


def _die_with_parent() -> None:
    """Linux: the child killed when the window dies, even by SIGKILL (PR_SET_PDEATHSIG)."""
    import ctypes
    import signal

    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
    except (OSError, AttributeError):  # not Linux: the window's stop() alone
        pass


def main(argv: list[str]) -> int:
    """`python -m app.ui.warmup TECHNIQUE WxH [STATES]`: the warm-up, at the lowest
    priority."""
    os.nice(NICENESS)  # the window's frames first: this runs only on an otherwise idle core
    _die_with_parent()
    if cache_disabled():
        return 0  # no cache to warm
    verbose = os.environ.get(VARIABLE, "").strip() == "verbose"
    start_time = time.perf_counter()
    try:
        from app.gpu.context import create_headless
        from app.gpu.renderer import GpuRenderer

        gl = create_headless("egl")
        try:
            size = tuple(int(n) for n in argv[1].split("x"))
            drawn = warm(argv[0], GpuRenderer(gl), size,
                         states=int(argv[2]) if len(argv) > 2 else None)
        finally:
            gl.release()
    except Exception as error:  # a warm-up that fails costs the window nothing
        if verbose:
            print(f"texlab: shader cache warm-up failed: {' '.join(str(error).split())[:200]}",
                  file=sys.stderr, flush=True)
        return 1
    if verbose:
        print(f"texlab: shader cache warmed: {drawn} states in "
              f"{time.perf_counter() - start_time:.1f} s", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
