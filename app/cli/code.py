"""`texlab code`: the code of the picture (app.codegen writes it), printed or into a folder."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

from app.cli.options import technique_options
from app.cli.output import Outputs
from app.cli.steps import chosen_state, load_user_texture
from app.cli.types import size_type
from app.errors import EXIT_OK

NAME = "code"
HELP = ("the code of the picture: the lecture's legacy OpenGL in C (a complete OSMesa "
        "program), moderngl Python for the texture and sampler state, or the GLSL lines that "
        "filter and blend")
EXAMPLE = ("texlab code --technique texture-mapping --set wrap=CLAMP_TO_BORDER --lang c "
           "-o picture/")

SUFFIXES = {"c": ".c", "python": ".py", "glsl": ".glsl"}  # the file each language is written to


def arguments(code) -> None:
    from app.codegen import LANGUAGES

    technique_options(code, required=True)
    code.add_argument("--lang", choices=LANGUAGES, default="c",
                      help="c (default), python or glsl")
    code.add_argument("--size", type=size_type, default=(640, 400), help="picture size WxH")
    code.add_argument("-o", "--output", type=Path, help="folder to write the code into (for "
                      "C with the texture files it reads); without it, print the code")
    code.add_argument("--force", action="store_true", help="overwrite existing files")


def run(args) -> int:
    from app import techniques
    from app.codegen import c
    from app.codegen.command import code_for
    from app.imaging.io import write_bytes

    technique = techniques.get(args.technique)
    user_texture = load_user_texture(args.texture)
    state = chosen_state(technique, args.settings, user_texture)
    outputs = Outputs(args.force)
    if args.output is not None:
        folder = outputs.folder(args.output)
    text, frame = code_for(technique, state, args.size, args.lang, user_texture)
    if args.output is None:
        sys.stdout.write(text)
        if args.lang == "c":
            print(f"texlab: the program reads {len(c.texture_files(frame))} texture file(s): "
                  f"{shlex.join(['texlab', 'code', '-o', 'DIR'])} writes them beside it",
                  file=sys.stderr)
        return EXIT_OK
    name = technique.name.replace("-", "_") + SUFFIXES[args.lang]
    files = {name: text.encode()}
    if args.lang == "c":
        files.update({file: texels.tobytes() for file, texels in c.texture_files(frame).items()})
    outputs.files(folder / file for file in files)
    for file, data in files.items():
        outputs.write(write_bytes, folder / file, data)
    print(folder / name)
    return EXIT_OK
