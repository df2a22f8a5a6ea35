"""`texlab seamless`: make an image tile without seams, and measure the seam."""

from __future__ import annotations

from pathlib import Path

from app.cli.output import Outputs
from app.cli.steps import claim_pngs
from app.cli.types import number
from app.errors import EXIT_OK, UsageError

NAME = "seamless"
HELP = ("make an image tile without seams: periodic (the periodic-plus-smooth decomposition: "
        "removes the smooth shading that makes the wrapped borders jump, keeps every detail) "
        "or crossfade (blends in the copy offset by half)")
EXAMPLE = "texlab seamless wall.jpg -o wall-tiling.png --check"


def arguments(seamless) -> None:
    from app.tools.seamless import METHODS

    seamless.add_argument("input", type=Path, help="the image (16-bit grey PNGs keep all "
                          "16 bits)")
    seamless.add_argument("-o", "--output", type=Path, help="the tiling image, a .png "
                          "(optional with --check)")
    seamless.add_argument("--method", choices=METHODS, default="periodic",
                          help="periodic (default) or crossfade")
    seamless.add_argument("--overlap", type=number(0, 1, above_low=True), default=1.0,
                          metavar="F", help="crossfade: "
                          "the share of the half-width the blend ramps over, 0 to 1 (default 1)")
    seamless.add_argument("--check", action="store_true", help="print the seam: the mean "
                          "jump across the wrapped border against the mean jump between "
                          "neighbours inside, before (and after)")
    seamless.add_argument("--force", action="store_true", help="overwrite an existing output")


def run(args) -> int:
    from app.imaging.io import load_image_keeping_depth, write_png
    from app.tools.seamless import make_seamless, seam_report

    if args.output is None and not args.check:
        raise UsageError("seamless: give -o OUT.png, or --check to measure the seam only")
    outputs = Outputs(args.force, inputs=[args.input])
    if args.output is not None:
        claim_pngs(outputs, {"tiling": args.output})
    image = load_image_keeping_depth(args.input)
    if args.check:
        print(f"{args.input}: {seam_report(image).line()}")
    if args.output is None:
        return EXIT_OK
    tiling = make_seamless(image, args.method, args.overlap)
    outputs.write(write_png, args.output, tiling)
    if args.check:
        print(f"{args.output}: {seam_report(tiling).line()}")
    else:
        print(args.output)
    return EXIT_OK
