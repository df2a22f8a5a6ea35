"""`texlab fingerprint`: what this driver does where the specification leaves it free."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import backend_option
from app.cli.steps import open_renderer

NAME = "fingerprint"
HELP = ("measure what this driver does where the specification leaves it free (rho, "
        "derivatives, weight bits, level rounding, fill rule, sub-pixel bits, mipmap "
        "generation, anisotropy) with small probe renders, and print its card")
EXAMPLE = "GALLIUM_DRIVER=softpipe texlab fingerprint --json -o docs/drivers"


def arguments(fingerprint) -> None:
    fingerprint.add_argument("--json", action="store_true", help="print the card as JSON")
    fingerprint.add_argument("-o", "--output", type=Path, metavar="PATH", help="write the card "
                             "(JSON) to PATH, or to PATH/<driver>.json where PATH is a folder")
    fingerprint.add_argument("--force", action="store_true", help="overwrite an existing card")
    backend_option(fingerprint)


def run(args) -> int:
    from app import fingerprint

    with open_renderer(args.backend) as renderer:
        return fingerprint.command(renderer.gl, args)
