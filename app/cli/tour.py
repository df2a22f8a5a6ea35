"""`texlab tour`: the lecture in its order, stop by stop in the window, or as a static deck."""

from __future__ import annotations

from pathlib import Path

from app.cli.options import output_options
from app.cli.output import Outputs
from app.cli.steps import in_window, open_renderer
from app.cli.types import integer, size_type
from app.errors import EXIT_OK, UsageError

NAME = "tour"
HELP = ("step through the lecture in its order: each stop a state, a camera and a caption "
        "(PageDown / PageUp in the window); a tour is a TOML file, so you can write your own "
        "(see tours/lecture.toml)")
EXAMPLE = "texlab tour --html deck   (or: texlab tour my-lecture.toml)"


def arguments(tour) -> None:
    tour.add_argument("file", type=Path, nargs="?", help="the tour (default: "
                      "tours/lecture.toml, the lecture's 35 stops)")
    tour.add_argument("--check", action="store_true", help="only check the tour file: one "
                      "line naming the file, the line and the stop of the first problem "
                      "(exit 2)")
    tour.add_argument("--html", type=Path, metavar="DIR", help="write the tour as a "
                      "self-contained static web page (pictures, captions, before/after "
                      "sliders, GIFs; arrow keys navigate) instead of opening the window")
    tour.add_argument("--start", type=integer(1), default=1, metavar="N", help="open at stop N")
    tour.add_argument("--size", type=size_type, default=None, help="window size WxH "
                      "(default 1024x640), or the deck's picture size (default 640x400)")
    tour.add_argument("--paused", action="store_true", help="start with the animation paused")
    tour.add_argument("--shots-dir", type=Path, default=Path("shots"),
                      help="where the screenshot key (P or F12) writes (default: shots/)")
    output_options(tour)


def run(args) -> int:
    from app import tour as tours

    tour = tours.load(args.file or tours.DEFAULT_TOUR)
    if args.check:
        print(f"{tour.path}: {len(tour.stops)} stops, every one valid")
        return EXIT_OK
    if args.html:
        from app.deck import PAGE, write_deck

        outputs = Outputs(args.force)
        outputs.file(outputs.folder(args.html) / PAGE)
        with open_renderer(args.backend) as renderer:
            page = write_deck(renderer, tour, args.html, args.size or (640, 400), args.force)
        print(page)
        return EXIT_OK
    if not 1 <= args.start <= len(tour.stops):
        raise UsageError(f"--start must be a stop from 1 to {len(tour.stops)}, got {args.start}")
    def open_window():
        from functools import partial

        from app.ui.tour import TourApp
        from app.ui.window import run_window

        first = tour.stops[args.start - 1]
        return run_window(first.technique, first.state, args, None, partial(TourApp, tour=tour))

    def without(missing):
        raise UsageError(f"tour: {missing}; `texlab tour --html DIR` writes the tour as a web "
                         "page instead")

    args.size, args.texture, args.time = args.size or (1024, 640), None, 0.0
    return in_window(open_window, without)
