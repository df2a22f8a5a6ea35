"""`texlab run`: the interactive window; without a display, the gallery rendered headlessly."""

from __future__ import annotations

import sys
from pathlib import Path

from app.cli.options import backend_option, technique_options
from app.cli.steps import (
    chosen_state,
    in_window,
    load_user_texture,
    open_renderer,
    technique_with_mesh,
)
from app.cli.types import size_type
from app.errors import EXIT_OK
from app.textures import fitted

NAME = "run"
HELP = ("open the interactive window (without a display: render the gallery headlessly "
        "instead)")
EXAMPLE = "texlab run --technique texture-mapping"


def arguments(run) -> None:
    technique_options(run, required=False)
    run.add_argument("--size", type=size_type, default=(1024, 640), help="window size WxH")
    run.add_argument("--paused", action="store_true", help="start with the animation paused")
    run.add_argument("--shots-dir", type=Path, default=Path("shots"),
                     help="where the screenshot key (P or F12) writes (default: shots/)")
    backend_option(run, "for the headless gallery when there is no display")


def run(args) -> int:
    from app import phases, techniques

    phases.mark("import")
    technique = techniques.get(args.technique) if args.technique else techniques.TECHNIQUES[0]
    technique = technique_with_mesh(technique, args.mesh, "run", args.scene)
    if args.mesh is not None:
        phases.mark("mesh")  # read, checked, made a Mesh (app.meshfile)
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    def open_window():
        from app.ui.window import run_window  # glfw and the renderer: only with a display

        return run_window(technique, state, args, user_texture)

    return in_window(open_window, lambda missing: headless_fallback(missing, args, user_texture))


def headless_fallback(reason: str, args, user_texture) -> int:
    from app.cli.gallery import GALLERY_SIZE
    from app.gallery import render_gallery
    from app.imaging.io import unique_path

    folder = Path("gallery")
    if folder.exists():
        folder = unique_path(Path("."), "gallery", "")
    print(f"texlab: {reason}; rendering the gallery headlessly to {folder}/ instead",
          file=sys.stderr)
    with open_renderer(args.backend) as renderer:
        render_gallery(renderer, folder, GALLERY_SIZE,
                       user_texture=fitted(user_texture, renderer.max_texture_size, args.texture))
    return EXIT_OK
