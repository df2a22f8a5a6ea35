"""`texlab probe`: explain one pixel (app.probe tells the reference's steps)."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import output_options, technique_options
from app.cli.types import pixel_type, size_type

NAME = "probe"
HELP = ("explain one pixel: the CPU reference's own steps for it, in pipeline order with the "
        "numbers and the specification section of each (triangle, interpolation, derivatives "
        "and lambda, texels and weights, texture environment or lighting), then the GPU's "
        "value there and the verdict")
EXAMPLE = "texlab probe --technique minification --set filter=LINEAR_MIPMAP_LINEAR --pixel 480,400"


def arguments(probe) -> None:
    technique_options(probe, required=True)
    probe.add_argument("--size", type=size_type, default=(960, 600), help="picture size WxH "
                       "(default 960x600, as texlab shot)")
    probe.add_argument("--pixel", type=pixel_type, required=True, metavar="X,Y",
                       help="the pixel, in picture coordinates: x from the left, y from the "
                       "TOP (origin top-left, as image viewers and texlab shot's PNG have it)")
    probe.add_argument("--model", choices=("conformance", "spec", "llvmpipe"),
                       default="conformance", help="how the GPU's value is judged, as texlab "
                       "compare does: inside the pixel's conformance interval (default), or "
                       "within the tolerance of one reference (spec or llvmpipe arithmetic)")
    probe.add_argument("--json", action="store_true", help="the trace as JSON "
                       "(docs/probe.schema.json)")
    probe.add_argument("--picture", type=Path, metavar="OUT.png", help="also write the "
                       "picture with the window's inspector over it: crosshair, the trace's "
                       "steps, the footprint inset")
    output_options(probe)


def run(args) -> int:
    from app.probe import run_command

    return run_command(args)
