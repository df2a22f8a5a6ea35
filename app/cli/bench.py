"""`texlab bench`: the project's performance figures, as ratios to baselines measured in the
same run."""

from __future__ import annotations

import json

from app.cli.options import backend_option
from app.cli.steps import open_renderer
from app.cli.types import bench_item, size_type
from app.errors import EXIT_OK

NAME = "bench"
HELP = ("measure the project's performance figures (ratios to baselines measured in the same "
        "run)")
EXAMPLE = "texlab bench --json"


def arguments(bench) -> None:
    bench.add_argument("--json", action="store_true", help="print the figures as JSON")
    bench.add_argument("--markdown", action="store_true", help="print the README's table (the "
                       "default output)")
    bench.add_argument("--only", type=bench_item, metavar="NAME",
                       help="one item: frames, floor, startup, probe, soak... (a wrong name "
                       "lists them all; default: all, several minutes: the CPU reference draws "
                       "every state and the suite runs once)")
    bench.add_argument("--size", type=size_type, help="frame and start-up size WxH (default "
                       "1280x720; 3840x2160 on a real GPU)")
    backend_option(bench)


def run(args) -> int:
    from app import bench

    with open_renderer(args.backend) as renderer:
        report = bench.run(args.only, renderer, {"size": args.size})
    print(json.dumps(report, indent=2) if args.json else bench.markdown(report))
    return EXIT_OK
