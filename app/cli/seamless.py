"""`texlab seamless`: make an image tile without seams, and measure the seam."""

from __future__ import annotations

from pathlib import Path

from app.cli.steps import refuse_unwritable
from app.errors import EXIT_OK, UsageError

NAME = "seamless"
HELP = ("make an image tile without seams: periodic (the periodic-plus-smooth decomposition: "
        "removes the smooth shading that makes the wrapped borders jump, keeps every detail) "
        "or crossfade (blends in the copy offset by half)")
EXAMPLE = "texlab seamless wall.jpg -o wall-tiling.png --check"


def arguments(seamless) -> None:
    seamless.add_argument("input", type=Path, help="the image (16-bit grey PNGs keep all "
                          "16 bits)")
    seamless.add_argument("-o", "--output", type=Path, help="the tiling image, a .png "
                          "(optional with --check)")
    seamless.add_argument("--method", choices=("periodic", "crossfade"), default="periodic",
                          help="periodic (default) or crossfade")
    seamless.add_argument("--overlap", type=float, default=1.0, metavar="F", help="crossfade: "
                          "the share of the half-width the blend ramps over, 0 to 1 (default 1)")
    seamless.add_argument("--check", action="store_true", help="print the seam: the mean "
                          "jump across the wrapped border against the mean jump between "
                          "neighbours inside, before (and after)")
    seamless.add_argument("--force", action="store_true", help="overwrite an existing output")


def run(args) -> int:
    from app.imaging.io import load_image_keeping_depth, write_png
    from app.imaging.seamless import make_seamless, seam_report

    if args.output is None and not args.check:
        raise UsageError("seamless: give -o OUT.png, or --check to measure the seam only")
    if not 0.0 < args.overlap <= 1.0:
        raise UsageError(f"--overlap: a share from 0 (excluded) to 1, not {args.overlap}")
    if args.output is not None:
        refuse_unwritable({"tiling": args.output}, args.input, args.force)
    image = load_image_keeping_depth(args.input)
    if args.check:
        print(f"{args.input}: {seam_report(image).line()}")
    if args.output is None:
        return EXIT_OK
    tiling = make_seamless(image, args.method, args.overlap)
    write_png(args.output, tiling, args.force)
    if args.check:
        print(f"{args.output}: {seam_report(tiling).line()}")
    else:
        print(args.output)
    return EXIT_OK
