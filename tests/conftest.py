"""Shared fixtures. Tests that need OpenGL skip, saying why, when no context can be made."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts"
# The windows the suite opens start no shader cache warm-up child (app.ui.warmup): 55 states
# drawn at the lowest priority per window would take the cores the other tests run on.
# tests/test_warmup.py turns it on where it tests it.
os.environ.setdefault("TEXLAB_WARMUP", "0")


def interval(frame, size: tuple[int, int], precision=None, read_back: dict | None = None,
             max_anisotropy: float = 16.0):
    """(lo, hi, unconstrained) of `frame` drawn at `size` under the conformance model: RGBA8
    images (row 0 on top) of the least and greatest value each pixel may take, and the pixels
    whose interval is wider than UNCONSTRAINED_LSB. `read_back`: the mipmap levels the GPU
    generated (texture key -> images), as app.compare reads them."""
    from app.core.conformance import SPEC_MINIMUM
    from app.cpu import renderer as cpu

    device = cpu.Device(max_anisotropy=max_anisotropy, read_back=read_back or {},
                        precision=precision or SPEC_MINIMUM)
    bounds = cpu.render(frame, size, device)
    return bounds.lo, bounds.hi, bounds.unconstrained


def pytest_xdist_auto_num_workers(config):
    """-n auto: the CPUs this process may run on (taskset and cgroups' cpusets included),
    logical ones, the same on every Python; PYTEST_XDIST_AUTO_NUM_WORKERS still decides."""
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS") or not hasattr(os, "sched_getaffinity"):
        return None
    return len(os.sched_getaffinity(0))


@pytest.fixture(scope="session")
def gl():
    from app.errors import NoContextError
    from app.gpu.context import create_headless

    try:
        context = create_headless()
    except NoContextError as error:
        pytest.skip(f"needs an OpenGL context: {error}")
    yield context
    context.release()


@pytest.fixture
def renderer(gl):
    from app.gpu.renderer import GpuRenderer

    renderer = GpuRenderer(gl)
    yield renderer
    renderer.release_all()


@pytest.fixture
def gl4(renderer):
    """A renderer whose context has OpenGL 4.0's textureQueryLod (the LOD heat map, the
    normal-map tool's GPU path); elsewhere (softpipe's 3.3) the test skips, saying so."""
    if not renderer.features.query_lod:
        pytest.skip(f"needs OpenGL 4.0 (textureQueryLod); the context is {renderer.gl.renderer}")
    return renderer
