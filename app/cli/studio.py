"""`texlab studio [IMAGE]`: read the image, open the window, or, without a display, do what
`texlab run` does there: say so in one line and make the pictures headlessly instead (here
the default maps and a preview, by the very `texlab normalmap` command the panel shows)."""

from __future__ import annotations

import sys
from pathlib import Path

from app.cli.steps import in_window
from app.cli.types import size_type
from app.errors import EXIT_OK

NAME = "studio"
HELP = ("the normal-map studio (the lecture's CrazyBump experiments): a photo, its normal, "
        "height and cavity maps and a lit preview that follow the panel's sliders live; Save "
        "writes the maps with the `texlab normalmap` command the panel shows (without a "
        "display: that command's default maps and preview, headlessly)")
EXAMPLE = "texlab studio assets/photos/brick-wall.png -o wall"


def arguments(studio) -> None:
    from app.studio.engine import PATHS

    studio.add_argument("input", type=Path, nargs="?", help="the photo or height map "
                        "(default: the pebbles photo, assets/photos/gravel.png)")
    studio.add_argument("-o", "--output", type=Path, metavar="STEM", help="where Save writes: "
                        "STEM-normal.png, STEM-height.png, STEM-cavity.png (default: the "
                        "image's name, in the current folder); editable in the panel")
    studio.add_argument("--size", type=size_type, default=(1280, 800), help="window size WxH")
    studio.add_argument("--maps-on", choices=("auto", *(path.lower() for path in PATHS)),
                        default="auto",
                        help="where the live maps are made: auto (default) times both at "
                        "start and takes the faster; Save then runs the command with --gpu "
                        "where that is the GPU")
    studio.add_argument("--shots-dir", type=Path, default=Path("shots"), help="where P or F12 "
                        "(the preview) and Shift+P (the whole window) write (default: shots/)")


def run(args) -> int:
    from app.imaging.io import load_image_keeping_depth
    from app.studio.settings import DEFAULT_IMAGE

    image_path = args.input or _shown(DEFAULT_IMAGE)
    image = load_image_keeping_depth(image_path)  # a broken image: one line, exit 2, first
    stem = args.output or Path(image_path.stem)

    def open_window():
        from app.ui.studio import run_window

        return run_window(image_path, image, stem, args, save)

    return in_window(open_window, lambda missing: headless_fallback(missing, image_path, stem))


def _shown(path: Path) -> Path:
    """A path as short as the user would type it: relative to the current folder if inside."""
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path


def headless_fallback(reason: str, image_path: Path, stem: Path) -> int:
    from app.imaging.io import unique_path
    from app.studio.settings import Settings, outputs_for

    folder = Path("studio")
    if folder.exists():
        folder = unique_path(Path("."), "studio", "")
    outputs = outputs_for(folder / stem.name)
    argv = Settings().argv(image_path, outputs) + [
        "--preview", str(folder / f"{stem.name}-preview.png")]
    print(f"texlab: {reason}; writing the studio's default maps and preview to {folder}/ "
          f"instead (texlab {' '.join(argv)})", file=sys.stderr)
    folder.mkdir()
    return run_normalmap(argv)


def save(image_path: Path, settings, stem: Path, force: bool = False,
         gpu: bool = False) -> list[Path]:
    """The studio's Save: `texlab normalmap` itself, with the options the panel shows (the
    app.studio.settings.Settings given, and --gpu where the studio's maps come from the GPU
    path)."""
    from app.studio.settings import outputs_for

    outputs = outputs_for(stem)
    run_normalmap(settings.argv(image_path, outputs, gpu, force))
    return list(outputs.values())


def run_normalmap(argv: list[str]) -> int:
    """`texlab normalmap ...` (argv after `texlab`), parsed by that command's own arguments:
    the line the studio shows is the line it runs."""
    import argparse

    from app.cli import normalmap

    parser = argparse.ArgumentParser(prog=f"texlab {normalmap.NAME}")
    normalmap.arguments(parser)
    return normalmap.run(parser.parse_args(argv[1:])) or EXIT_OK
