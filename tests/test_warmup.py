"""The shader cache warm-up (app.ui.warmup): a low-priority child the window starts after its
first frame, drawing the showcase states offscreen so that their LLVM compiles land in Mesa's
on-disk shader cache before the user switches to them. `texlab shot` never starts it; with
the cache disabled it does nothing; the window's exit takes it along."""

import os
import subprocess
import sys
import time

import pytest

from app.ui import warmup

import test_window
from conftest import ROOT
from test_window import SIZE, Window

display = test_window.display  # the Xvfb fixture


def _entries(folder):
    return sum(len(files) for _, _, files in os.walk(folder))


def _private(tmp_path, **extra):
    return {**os.environ, "MESA_SHADER_CACHE_DIR": str(tmp_path / "cache"),
            "TEXLAB_WARMUP": "verbose", "PYTHONPATH": str(ROOT), **extra}


def test_the_window_s_technique_is_warmed_first():
    names = [technique.name for technique in warmup.order("seams")]
    assert names[0] == "seams" and len(names) == len(set(names)) and "texture-mapping" in names


@pytest.mark.parametrize("setting", [{"MESA_SHADER_CACHE_DISABLE": "true"},
                                     {"MESA_GLSL_CACHE_DISABLE": "1"}, {"TEXLAB_WARMUP": "0"}])
def test_nothing_is_started_without_a_cache_to_warm(tmp_path, setting):
    assert warmup.start("texture-mapping", SIZE, _private(tmp_path, **setting)) is None
    assert not warmup.cache_disabled({"MESA_SHADER_CACHE_DISABLE": "false"})


def test_the_child_writes_its_compiles_into_the_shader_cache(tmp_path, capfd):
    child = warmup.start("texture-mapping", (64, 48), _private(tmp_path), states=2)
    assert child is not None and child.wait(timeout=120) == 0
    assert _entries(tmp_path / "cache") > 0
    assert "shader cache warmed: 2 states" in capfd.readouterr().err


def test_the_child_does_nothing_with_the_cache_disabled(tmp_path):
    done = subprocess.run([sys.executable, "-m", "app.ui.warmup", "texture-mapping", "64x48", "2"],
                          env=_private(tmp_path, MESA_SHADER_CACHE_DISABLE="true"),
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0 and "warmed" not in done.stderr and "failed" not in done.stderr
    assert _entries(tmp_path / "cache") == 0


def test_shot_starts_no_warm_up(tmp_path):
    done = subprocess.run([sys.executable, "-m", "app", "shot", "--technique", "seams",
                           "--size", "32x32", "-o", str(tmp_path / "seams.png")],
                          env=_private(tmp_path), capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "warm-up" not in done.stderr


def _alive(pid) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            return stat.read().split(")")[-1].split()[0] != "Z"
    except FileNotFoundError:
        return False


def _open(display, tmp_path):
    return Window(display, tmp_path / "shots", env={
        "MESA_SHADER_CACHE_DIR": str(tmp_path / "cache"), "TEXLAB_WARMUP": "verbose",
        "TEXLAB_PHASES": "1"})


def _warmup_child(window) -> str:
    """The window's warm-up child's pid, once it has lowered its priority."""
    deadline = time.monotonic() + 20
    children = []
    while not children and time.monotonic() < deadline:
        children = [pid for pid in os.listdir("/proc")
                    if pid.isdigit() and _child_of(pid, window.process.pid)]
        time.sleep(0.1)
    assert children, "no warm-up child"
    (pid,) = children
    while os.getpriority(os.PRIO_PROCESS, int(pid)) != warmup.NICENESS and \
            time.monotonic() < deadline:  # its first line lowers it
        time.sleep(0.05)
    assert os.getpriority(os.PRIO_PROCESS, int(pid)) == warmup.NICENESS
    return pid


def _gone(pid, seconds=5.0) -> bool:
    deadline = time.monotonic() + seconds
    while _alive(pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    return not _alive(pid)


@test_window.pytestmark  # Xvfb and xdotool
def test_the_window_starts_it_after_its_first_frame_and_takes_it_along(display, tmp_path):
    window = _open(display, tmp_path)
    try:
        pid = _warmup_child(window)
        time.sleep(1.0)  # at work: the window goes on answering keys meanwhile
        window.key("w")
        subprocess.run(["xdotool", "key", "--window", window.id, "Escape"], env=window.env,
                       capture_output=True)
        assert window.process.wait(timeout=10) == 0
        stderr = window.process.stderr.read()
        assert not _alive(pid)  # stop() waited for it
        assert "Traceback" not in stderr
        first, started = stderr.find("texlab_first_frame"), stderr.find("warm-up started")
        assert 0 <= first < started
        assert f"(pid {pid})" in stderr
    finally:
        window.close()


@test_window.pytestmark
def test_a_window_killed_outright_takes_it_along_too(display, tmp_path):
    window = _open(display, tmp_path)
    try:
        pid = _warmup_child(window)
        window.process.kill()  # no release(): the child's parent-death signal
        window.process.wait(timeout=10)
        assert _gone(pid, seconds=1.0)  # at once, not when its warm-up is done
    finally:
        window.close()


def _child_of(pid: str, parent: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as stat:
            fields = stat.read().split(")")[-1].split()
        with open(f"/proc/{pid}/cmdline", "rb") as cmdline:
            command = cmdline.read()
    except OSError:
        return False
    return int(fields[1]) == parent and b"app.ui.warmup" in command


WALK = """
import sys
from app.gpu.context import create_headless
from app.gpu.renderer import GpuRenderer
from app.techniques import Inputs, get
from app.ui.present import screen_texture
gl = create_headless("egl")
size = (64, 48)
# the window's target (app.ui.present.Presenter.target), without the present program
target = gl.ctx.framebuffer([screen_texture(gl, size)], gl.ctx.depth_renderbuffer(size))
renderer, technique = GpuRenderer(gl), get(sys.argv[1])
for state in technique.showcase_states():
    renderer.draw(technique.frame(state, Inputs(size, 0.0)), target, size)
    gl.ctx.finish()
"""


def test_the_warm_up_compiles_what_the_window_s_target_needs(tmp_path):
    """llvmpipe's cache key holds the colour format: the warm-up draws into the format of the
    window's target (B8G8R8A8, app.ui.present), so drawing the same states into such a
    target afterwards compiles nothing new (after an RGBA8 warm-up it wrote 4 entries)."""
    env = _private(tmp_path)
    for _ in range(2):  # Mesa writes one more entry on a second run that meets the first's
        subprocess.run([sys.executable, "-m", "app.ui.warmup", "magnification", "64x48", "5"],
                       env=env, check=True, cwd=ROOT, capture_output=True)
    warmed = _entries(tmp_path / "cache")
    assert warmed > 0
    walked = subprocess.run([sys.executable, "-c", WALK, "magnification"], env=env,
                            capture_output=True, text=True, cwd=ROOT)
    assert walked.returncode == 0, walked.stderr
    assert _entries(tmp_path / "cache") == warmed
