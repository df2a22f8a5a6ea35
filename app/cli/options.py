"""The options several commands share, declared once: the state of a technique (--technique,
--set, --texture, --mesh, --scene, --time), the outputs' --force and the --backend."""

from __future__ import annotations

from pathlib import Path

from app.cli.types import number, setting_type

EPILOG = """exit codes: 0 success; 1 internal error (a bug) or, for compare, a case outside its
tolerance; 2 bad input or usage; 3 no OpenGL context (install Mesa's EGL or OSMesa).
environment: TEXLAB_BACKEND=auto|egl|osmesa|x11 picks the headless OpenGL backend."""


def technique_options(sub, required: bool) -> None:
    sub.add_argument("--technique", required=required, default=None,
                     help="technique name or number (texlab list shows them)")
    sub.add_argument("--set", dest="settings", action="append", type=setting_type, default=[],
                     metavar="OPT=VAL", help="an option's value, e.g. filter=NEAREST (repeatable)")
    sub.add_argument("--texture", type=Path, help="your image (selects texture=image)")
    mesh_option(sub)
    sub.add_argument("--time", type=number(0), default=0.0, help="animation time in seconds")


def mesh_option(sub) -> None:
    sub.add_argument("--mesh", type=Path, help="your model (OBJ with MTL, glTF, GLB or PLY) in "
                     "place of the technique's object, with its own texture and UVs")
    sub.add_argument("--scene", type=Path, help="lightmaps: a scene baked by texlab bake "
                     "--scene FILE (its FILE-lightmap/ folder) in place of the room")


def output_options(sub) -> None:
    sub.add_argument("--force", action="store_true", help="overwrite existing files")
    backend_option(sub)


def backend_option(sub, purpose: str = "") -> None:
    from app.gpu.context import BACKEND_CHOICES

    sub.add_argument("--backend", choices=BACKEND_CHOICES, help="headless OpenGL backend "
                     f"{purpose} (default: $TEXLAB_BACKEND or auto: EGL, then OSMesa, then X11)")
