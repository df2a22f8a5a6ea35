"""Shared fixtures. Tests that need OpenGL skip, saying why, when no context can be made."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARTIFACTS = ROOT / "test-artifacts"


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
