"""`texlab code`: the code of the picture (app.codegen writes it)."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import technique_options
from app.cli.steps import chosen_state, load_user_texture
from app.cli.types import size_type

NAME = "code"
HELP = ("the code of the picture: the lecture's legacy OpenGL in C (a complete OSMesa "
        "program), moderngl Python for the texture and sampler state, or the GLSL lines that "
        "filter and blend")
EXAMPLE = ("texlab code --technique texture-mapping --set wrap=CLAMP_TO_BORDER --lang c "
           "-o picture/")


def arguments(code) -> None:
    technique_options(code, required=True)
    code.add_argument("--lang", choices=("c", "python", "glsl"), default="c",
                      help="c (default), python or glsl")
    code.add_argument("--size", type=size_type, default=(640, 400), help="picture size WxH")
    code.add_argument("-o", "--output", type=Path, help="folder to write the code into (for "
                      "C with the texture files it reads); without it, print the code")
    code.add_argument("--force", action="store_true", help="overwrite existing files")


def run(args) -> int:
    from app.codegen.command import run_code

    return run_code(args, chosen_state, load_user_texture)
