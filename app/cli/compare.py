"""`texlab compare`: GPU against the CPU reference for every state asked for."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from app.cli.options import backend_option, mesh_option
from app.cli.output import Outputs
from app.cli.steps import load_user_texture, open_renderer, technique_with_mesh
from app.cli.types import integer, setting_type, size_type
from app.errors import EXIT_BUG, EXIT_OK, UsageError
from app.textures import fitted

NAME = "compare"
HELP = ("render states with the GPU and the CPU reference and measure the difference against "
        "the declared tolerances")
EXAMPLE = "texlab compare --technique texture-mapping --json"


def arguments(compare) -> None:
    from app.compare import MODELS

    which = compare.add_mutually_exclusive_group()
    which.add_argument("--technique", help="one technique (default: --all)")
    which.add_argument("--all", action="store_true", help="every technique")
    compare.add_argument("--set", dest="settings", action="append", type=setting_type,
                         default=[], metavar="OPT=VAL", help="only the states with this value "
                         "(repeatable)")
    compare.add_argument("--size", type=size_type, default=(128, 128), help="image size WxH")
    compare.add_argument("--texture", type=Path, help="your image for the 'image' textures")
    mesh_option(compare)
    compare.add_argument("--model", choices=tuple(MODELS),
                         default="conformance",
                         help="how pixels are checked: inside the interval any conformant "
                         "implementation may produce (conformance, default), the same narrowed "
                         "by this driver's card in docs/drivers (profile), or within declared "
                         "tolerances of one reference in float64 (spec) or in llvmpipe's "
                         "measured arithmetic (llvmpipe)")
    compare.add_argument("--json", action="store_true", help="print the results as JSON")
    compare.add_argument("--html", type=Path, metavar="DIR", help="write a report page with "
                         "GPU | CPU | diff per case")
    compare.add_argument("--force", action="store_true", help="overwrite an existing report")
    compare.add_argument("--jobs", type=integer(1, 256), default=None, metavar="N", help="worker "
                         "processes, each with its own GL context (default: the cores, at "
                         "most one per 8 cases); the results do not depend on N")
    backend_option(compare)


def run(args) -> int:
    from app import techniques
    from app.compare import driver_precision, failure_line, summary_line, write_report
    from app.compare_jobs import run_plan
    from app.progress import Progress

    chosen = [techniques.get(args.technique)] if args.technique else list(techniques.TECHNIQUES)
    if args.mesh is not None:
        chosen = [technique_with_mesh(t, args.mesh, "compare") for t in chosen
                  if t.draws_mesh_files or args.technique]
    if args.scene is not None:
        chosen = [technique_with_mesh(t, None, "compare", args.scene) for t in chosen
                  if t.name == "lightmaps" or args.technique]
    user_texture = load_user_texture(args.texture)
    if args.html:  # the report's page; app.compare.write_report writes it and its pictures
        outputs = Outputs(args.force)
        outputs.file(outputs.folder(args.html) / "index.html")
    plan = []
    for technique in chosen:
        names = {option.name for option in technique.options}
        if not args.technique and any(name not in names for name, _ in args.settings):
            continue  # --all --set OPT=VAL: only the techniques that have OPT
        plan += [(technique, state) for state in technique.states_with(dict(args.settings))]
    if not plan:
        raise UsageError("compare: no state has all the --set values asked for")
    with open_renderer(args.backend) as renderer:
        renderer_name, backend = renderer.gl.renderer, renderer.gl.backend
        if args.model == "profile":
            try:
                driver_precision(renderer_name)
            except ValueError as error:
                raise UsageError(f"compare --model profile: {error}") from None
        user_texture = fitted(user_texture, renderer.max_texture_size, args.texture)
        plan = _drawable(plan, renderer.features, "compare")
        if not plan:
            raise UsageError("compare: this context can draw none of the states asked for")
        progress = Progress("compare", len(plan))
        cases = run_plan(renderer, plan, args, user_texture,
                         lambda case: progress.step(f"{case.technique} {case.label}"))
    failed = [case for case in cases if not case.metrics.passed]
    progress.done(f"{len(cases) - len(failed)} of {len(cases)} within tolerance")
    if args.html:
        page = write_report(args.html, cases, renderer_name)
        print(f"report: {page}", file=sys.stderr)
    if args.json:
        print(json.dumps({"renderer": renderer_name, "backend": backend, "model": args.model,
                          "size": list(args.size), "cases": [c.summary() for c in cases],
                          "passed": not failed}, indent=2))
    else:
        for case in failed:
            print(failure_line(case))
        print(summary_line(cases, renderer_name))
    return EXIT_OK if not failed else EXIT_BUG


def _drawable(plan, features, command: str) -> list:
    """The (technique, state) pairs this context can draw; the others skipped, said once
    per reason."""
    from app.errors import warn

    kept, skipped = [], {}
    for technique, state in plan:
        reason = technique.unavailable(state, features)
        if reason:
            skipped.setdefault(f"{technique.name} {reason}", []).append(state)
        else:
            kept.append((technique, state))
    for reason, states in skipped.items():
        warn(f"{command}: {len(states)} states skipped, {reason}")
    return kept
