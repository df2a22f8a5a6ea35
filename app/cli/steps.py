"""Steps several commands take: a headless renderer, the user's texture, mesh or scene, the
state asked for, the window where there is a display, the outputs' checks."""

from __future__ import annotations

import os
import sys
from contextlib import contextmanager
from pathlib import Path

from app.errors import UsageError


@contextmanager
def open_renderer(backend: str | None):
    """A headless GPU renderer for the length of a `with` block; its context is released."""
    from app.gpu.context import create_headless
    from app.gpu.renderer import GpuRenderer

    gl = create_headless(backend)
    renderer = GpuRenderer(gl)
    try:
        yield renderer
    finally:
        renderer.release_all()
        gl.release()


def load_user_texture(path: Path | None):
    if path is None:
        return None
    from app.core.scene import ImageTexture
    from app.imaging.io import load_image

    return ImageTexture(load_image(path), label=path.name)


def technique_with_mesh(technique, path, command, scene=None):
    from app.techniques import technique_with_mesh as configured

    if scene is not None:
        from app.techniques import lightmap_scene

        if technique.name != "lightmaps":
            raise UsageError(f"--scene: {technique.name} draws its own objects (a baked scene "
                             "goes to lightmaps; a model to --mesh)")
        technique = technique.with_scene(lightmap_scene.load(scene))
    return configured(technique, path, command)


def chosen_state(technique, settings, user_texture) -> dict:
    """The state asked for; --texture FILE alone selects the option value that shows it."""
    from app.errors import warn

    overrides = dict(settings)
    if user_texture is None:
        return technique.state(overrides)
    if technique.image_option is None:
        raise UsageError(f"--texture: technique {technique.name} does not use --texture")
    for name, value in technique.image_option.items():
        overrides.setdefault(name, value)
    state = technique.state(overrides)
    name, value = next(iter(technique.image_option.items()))
    if technique.canonical(state)[name] != technique.option(name).parse(value):
        needed = ", ".join(f"{k}={v}" for k, v in technique.image_option.items())
        warn(f"--texture: this state of {technique.name} does not show your image (that "
             f"needs {needed})")
    return state


def in_window(open_window, without):
    """open_window() where there is a display to show it; else without(reason), the reason
    being that there is none, or that glfw could not open a window on it."""
    missing = no_display_reason()
    if missing is None:
        from app.ui.window import WindowUnavailable

        try:
            return open_window()
        except WindowUnavailable as error:
            missing = str(error)
    return without(missing)


def no_display_reason() -> str | None:
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                 or os.environ.get("WAYLAND_DISPLAY")):
        return "no display (DISPLAY and WAYLAND_DISPLAY are not set)"
    return None


def claim_pngs(outputs, targets: dict) -> None:
    """The image tools' outputs, before any work: PNGs, distinct, not the input, new (or
    --force)."""
    for name, path in targets.items():
        if path.suffix.lower() != ".png":
            raise UsageError(f"{path}: the {name} image is written as PNG; name it .png")
        outputs.file(path, name)
