"""`texlab mutants`: real bug classes injected into the GPU side, each to be caught."""

from __future__ import annotations

from app.cli.options import backend_option
from app.cli.steps import open_renderer
from app.cli.types import size_type

NAME = "mutants"
HELP = ("inject real bug classes into the GPU side (shaders, sampler set-up) and check the "
        "comparison catches each one")
EXAMPLE = "texlab mutants --only 'v flipped' --only 'LOD bias sign'"


def arguments(mutants) -> None:
    mutants.add_argument("--only", action="append", metavar="NAME", help="one mutant "
                         "(repeatable; --list names them)")
    mutants.add_argument("--list", action="store_true", help="name every mutant and its bug")
    mutants.add_argument("--quick", action="store_true", help="each mutant's first state only "
                         "(the reduced set the test suite runs)")
    mutants.add_argument("--size", type=size_type, default=(96, 96), help="image size WxH")
    mutants.add_argument("--model", help="the reference's precision model (default: the "
                         "comparison's default)")
    mutants.add_argument("--json", action="store_true", help="print the results as JSON, "
                         "not the kill-rate table")
    backend_option(mutants)


def run(args) -> int:
    from app import mutants

    with open_renderer(args.backend) as renderer:
        return mutants.command(renderer, args)
