"""`texlab gallery`: every technique in its showcase states, and a contact sheet."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import output_options
from app.cli.output import Outputs
from app.cli.steps import load_user_texture, open_renderer
from app.cli.types import setting_type, size_type
from app.errors import EXIT_OK
from app.textures import fitted

GALLERY_SIZE = (640, 400)  # the gallery's pictures: readable, their labels at 1:1

NAME = "gallery"
HELP = "render every technique in its showcase states, and a contact sheet"
EXAMPLE = "texlab gallery -o gallery --size 960x600"


def arguments(gallery) -> None:
    gallery.add_argument("-o", "--output", type=Path, default=Path("gallery"),
                         help="folder to write into (default: gallery/)")
    gallery.add_argument("--size", type=size_type, default=GALLERY_SIZE, help="picture size "
                         f"WxH (default {GALLERY_SIZE[0]}x{GALLERY_SIZE[1]})")
    gallery.add_argument("--texture", type=Path, help="your image for the 'image' textures")
    gallery.add_argument("--set", dest="settings", action="append", type=setting_type,
                         default=[], metavar="OPT=VAL", help="an option's value in every "
                         "showcase state of the techniques that have it, e.g. bias=0.37")
    output_options(gallery)


def run(args) -> int:
    from app.gallery import file_names, render_gallery

    outputs = Outputs(args.force)
    folder = outputs.folder(args.output)
    outputs.files((folder / name for name in file_names(settings=args.settings)),
                  hint=", or -o DIR")
    user_texture = load_user_texture(args.texture)
    with open_renderer(args.backend) as renderer:
        render_gallery(renderer, args.output, args.size, args.force,
                       user_texture=fitted(user_texture, renderer.max_texture_size, args.texture),
                       settings=args.settings)
    return EXIT_OK
