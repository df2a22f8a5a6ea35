"""`make assets`: write assets/textures/*.png again from the generators that made them."""

from __future__ import annotations

import sys

from app.imaging.io import ASSETS, write_png
from app.imaging.procedural import GENERATED


def main() -> int:
    folder = ASSETS / "textures"
    folder.mkdir(parents=True, exist_ok=True)
    for name, generate in GENERATED.items():
        path = write_png(folder / f"{name}.png", generate(), force=True)
        print(path, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
