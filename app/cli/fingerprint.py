"""`texlab fingerprint`: what this driver does where the specification leaves it free."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from app.cli.options import backend_option
from app.cli.output import Outputs
from app.cli.steps import open_renderer
from app.errors import EXIT_OK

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
    """Measure, print the card (or its JSON), write it with -o."""
    from app import fingerprint
    from app.imaging.io import write_json

    outputs = Outputs(args.force)
    with open_renderer(args.backend) as renderer:
        path = args.output
        if path is not None and path.is_dir():
            path = path / f"{fingerprint.driver_name(renderer.gl)}.json"
        if path is not None:
            outputs.file(path)
        found_card = fingerprint.fingerprint(renderer.gl)
    if path is not None:
        outputs.write(write_json, path, found_card)
        print(f"card: {path}", file=sys.stderr)
    print(json.dumps(found_card, indent=2) if args.json else fingerprint.readable(found_card))
    return EXIT_OK
