"""`texlab mutants`: real bug classes injected into the GPU side, each to be caught."""

from __future__ import annotations

import json
import sys

from app.cli.options import backend_option
from app.cli.steps import open_renderer
from app.cli.types import size_type
from app.errors import EXIT_BUG, EXIT_OK, UsageError
from app.progress import Progress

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
    """Every mutant (or --only's), the unmutated run first; exit 1 when the unmutated
    renderer fails a state or a mutant survives."""
    from app import mutants
    from app.compare import MODELS

    model = args.model or mutants.DEFAULT_MODEL
    if model not in MODELS:
        raise UsageError(f"mutants: --model {model!r}: choose {', '.join(MODELS)}")
    problems = mutants.check_mutants()
    if problems:
        raise RuntimeError("the mutant table is out of step with the code: " + "; ".join(problems))
    chosen = [m for m in mutants.MUTANTS if not args.only or m.name in args.only]
    unknown = set(args.only or ()) - {m.name for m in mutants.MUTANTS}
    if unknown:
        raise UsageError(f"mutants: --only {sorted(unknown)[0]!r}: no such mutant (see "
                         "texlab mutants --list)")
    if args.list:
        print("\n".join(f"{m.name}: {m.bug} [{m.where}]" for m in mutants.MUTANTS))
        return EXIT_OK
    made = []

    def progress(total: int) -> Progress:
        made.append(Progress("mutants", total))
        return made[0]

    with open_renderer(args.backend) as renderer:
        renderer_name = renderer.gl.renderer
        failures, outcomes = mutants.run(renderer.gl, chosen, args.size, model, args.quick,
                                         progress)
    survivors = [o for o in outcomes if not o.killed]
    made[0].done(f"{len(outcomes) - len(survivors)} of {len(outcomes)} mutants killed")
    if args.json:
        print(json.dumps({"renderer": renderer_name, "model": model,
                          "size": list(args.size), "unmutated_failures": failures,
                          "mutants": [o.summary() for o in outcomes]}, indent=2))
    else:
        print(mutants.markdown(outcomes, model, renderer_name))
    for label in failures:
        print(f"texlab: the unmutated renderer fails {label}", file=sys.stderr)
    for outcome in survivors:
        print(f"texlab: mutant survived: {outcome.mutant.name}", file=sys.stderr)
    return EXIT_BUG if failures or survivors else EXIT_OK
