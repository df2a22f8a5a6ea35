"""The gallery's pictures, pixel for pixel, against digests recorded before a refactor.

Architecture work (issue 11) must leave every picture unchanged. This is a regression guard
for that promise, not proof that a picture is right: the GPU-vs-CPU grid proves that. The
digests were recorded by `texlab gallery` (640 x 400) on the driver named in the fixture,
so the test runs only there. When a change is *meant* to alter a picture, record again and
say why in the commit:  .venv/bin/python tests/test_gallery_digests.py
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

FIXTURE = Path(__file__).parent / "data" / "gallery_digests.json"


def pixel_digest(path: Path) -> str:
    """SHA-256 of the decoded RGBA pixels and the size: independent of the PNG encoder."""
    with Image.open(path) as image:
        pixels = np.asarray(image.convert("RGBA"))
    return hashlib.sha256(repr(pixels.shape).encode() + pixels.tobytes()).hexdigest()


def gallery_digests(folder: Path) -> dict[str, str]:
    digests = {p.name: pixel_digest(p) for p in sorted(folder.glob("*.png"))}
    digests["gallery.json"] = hashlib.sha256((folder / "gallery.json").read_bytes()).hexdigest()
    return digests


def render(folder: Path) -> None:
    """Write the default gallery into folder."""
    from app.cli import main

    assert main(["gallery", "-o", str(folder)]) == 0


def test_the_gallery_is_pixel_identical_to_the_recorded_one(gl, tmp_path):
    recorded = json.loads(FIXTURE.read_text())
    if gl.renderer != recorded["renderer"]:
        pytest.skip(f"digests were recorded on {recorded['renderer']}; this is {gl.renderer}")
    render(tmp_path)
    digests = gallery_digests(tmp_path)
    changed = sorted(n for n in recorded["digests"] if digests.get(n) != recorded["digests"][n])
    added = sorted(set(digests) - set(recorded["digests"]))
    assert not changed and not added, f"changed: {changed}; new: {added}"


if __name__ == "__main__":
    import tempfile

    from app.gpu.context import create_headless

    context = create_headless()
    renderer_string = context.renderer
    context.release()
    with tempfile.TemporaryDirectory() as folder:
        render(Path(folder))
        recorded = {"renderer": renderer_string, "digests": gallery_digests(Path(folder))}
        FIXTURE.write_text(json.dumps(recorded, indent=1) + "\n")
    print(f"recorded {FIXTURE} on {renderer_string}", file=sys.stderr)
