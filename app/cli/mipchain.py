"""`texlab mipchain`: every mipmap level of an image as a PNG, down to 1 x 1."""

from __future__ import annotations

from pathlib import Path

from app.cli.output import Outputs
from app.errors import EXIT_OK

NAME = "mipchain"
HELP = ("write every mipmap level of an image as a PNG, down to 1 x 1, averaging 2 x 2 texels "
        "(odd sizes: each new texel averages the exact area it covers, e.g. 2.5 texels when 5 "
        "become 2)")
EXAMPLE = "texlab mipchain photo.png -o levels --srgb --sheet"


def arguments(mipchain) -> None:
    from app.imaging.mipmap import FILTERS

    mipchain.add_argument("input", type=Path, help="the image")
    mipchain.add_argument("-o", "--output", type=Path, required=True, help="folder to write")
    averaging = mipchain.add_mutually_exclusive_group()
    averaging.add_argument("--srgb", action="store_true", help="average in linear light "
                           "(decode sRGB, average, encode): gamma-correct")
    averaging.add_argument("--linear", action="store_true", help="average the stored values "
                           "as they are (the default)")
    mipchain.add_argument("--filter", choices=FILTERS, default="box", help="the 2 x 2 box "
                          "filter (the one there is)")
    mipchain.add_argument("--sheet", action="store_true", help="also a contact sheet: level 0 "
                          "with the smaller levels stacked beside it")
    mipchain.add_argument("--force", action="store_true", help="overwrite existing files")


def run(args) -> int:
    from app.imaging.io import load_image, write_png
    from app.imaging.mipmap import box_chain
    from app.progress import Progress
    from app.tools.mipchain import contact_sheet

    outputs = Outputs(args.force)
    outputs.folder(args.output)
    image = load_image(args.input)
    levels = [image, *box_chain(image, srgb=args.srgb)]
    names = [f"level-{k:02d}-{level.shape[1]}x{level.shape[0]}.png"
             for k, level in enumerate(levels)]
    targets = [args.output / name for name in names]
    if args.sheet:
        targets.append(args.output / "contact-sheet.png")
    outputs.files(targets)
    progress = Progress("mipchain", len(targets))
    for path, level in zip(targets, levels, strict=False):
        outputs.write(write_png, path, level)
        progress.step(path.name)
    if args.sheet:
        outputs.write(write_png, targets[-1], contact_sheet(levels))
        progress.step(targets[-1].name)
    progress.done(f"{len(levels)} levels in {args.output}")
    return EXIT_OK
