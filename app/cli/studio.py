"""`texlab studio`: the normal-map studio (app.studio.command runs it)."""

from __future__ import annotations

from pathlib import Path

from app.cli.types import size_type

NAME = "studio"
HELP = ("the normal-map studio (the lecture's CrazyBump experiments): a photo, its normal, "
        "height and cavity maps and a lit preview that follow the panel's sliders live; Save "
        "writes the maps with the `texlab normalmap` command the panel shows (without a "
        "display: that command's default maps and preview, headlessly)")
EXAMPLE = "texlab studio assets/photos/brick-wall.png -o wall"


def arguments(studio) -> None:
    studio.add_argument("input", type=Path, nargs="?", help="the photo or height map "
                        "(default: the pebbles photo, assets/photos/gravel.png)")
    studio.add_argument("-o", "--output", type=Path, metavar="STEM", help="where Save writes: "
                        "STEM-normal.png, STEM-height.png, STEM-cavity.png (default: the "
                        "image's name, in the current folder); editable in the panel")
    studio.add_argument("--size", type=size_type, default=(1280, 800), help="window size WxH")
    studio.add_argument("--maps-on", choices=("auto", "numpy", "gpu"), default="auto",
                        help="where the live maps are made: auto (default) times both at "
                        "start and takes the faster; Save then runs the command with --gpu "
                        "where that is the GPU")
    studio.add_argument("--shots-dir", type=Path, default=Path("shots"), help="where P or F12 "
                        "(the preview) and Shift+P (the whole window) write (default: shots/)")


def run(args) -> int:
    from app.studio.command import run_studio

    return run_studio(args)
