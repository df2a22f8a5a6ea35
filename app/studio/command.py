"""`texlab studio [IMAGE]`: read the image, open the window, or, without a display, do what
`texlab run` does there: say so in one line and make the pictures headlessly instead (here
the default maps and a preview, by the very `texlab normalmap` command the panel shows)."""

from __future__ import annotations

import sys
from pathlib import Path

from app.errors import EXIT_OK
from app.imaging.io import ASSETS, load_image_keeping_depth, unique_path
from app.studio.settings import Settings, outputs_for

DEFAULT_IMAGE = ASSETS / "photos" / "gravel.png"  # the slide's pebbles


def run_studio(args) -> int:
    from app.cli.steps import in_window

    image_path = args.input or _shown(DEFAULT_IMAGE)
    image = load_image_keeping_depth(image_path)  # a broken image: one line, exit 2, first
    stem = args.output or Path(image_path.stem)

    def open_window():
        from app.ui.studio import run_window

        return run_window(image_path, image, stem, args)

    return in_window(open_window, lambda missing: headless_fallback(missing, image_path, stem))


def _shown(path: Path) -> Path:
    """A path as short as the user would type it: relative to the current folder if inside."""
    try:
        return path.relative_to(Path.cwd())
    except ValueError:
        return path


def headless_fallback(reason: str, image_path: Path, stem: Path) -> int:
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


def save(image_path: Path, settings: Settings, stem: Path, force: bool = False,
         gpu: bool = False) -> list[Path]:
    """The studio's Save: `texlab normalmap` itself, with the options the panel shows (and
    --gpu where the studio's maps come from the GPU path)."""
    outputs = outputs_for(stem)
    run_normalmap(settings.argv(image_path, outputs, gpu, force))
    return list(outputs.values())


def run_normalmap(argv: list[str]) -> int:
    from app.cli import build_parser, normalmap

    return normalmap.run(build_parser().parse_args(argv)) or EXIT_OK
