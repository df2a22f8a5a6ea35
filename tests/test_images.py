"""Images in and out: conversions to RGBA8 and safe, atomic writes."""

import io

import numpy as np
import pytest
from PIL import Image

from app.errors import UsageError
from app.imaging import io as image_io


def _save(tmp_path, name, image, **options):
    path = tmp_path / name
    image.save(path, **options)
    return path


def test_sixteen_bit_grey_keeps_its_top_bits(tmp_path):
    grey = np.array([[0, 257 * 128, 65535]], dtype=np.uint16)
    path = _save(tmp_path, "grey16.png", Image.fromarray(grey))
    rgba = image_io.load_image(path)
    assert rgba[0, :, 0].tolist() == [0, 128, 255] and (rgba[..., 3] == 255).all()


def test_palette_transparency_becomes_alpha(tmp_path):
    image = Image.new("P", (2, 1))
    image.putpalette([255, 0, 0, 0, 255, 0] + [0] * 762)
    image.putpixel((0, 0), 0)
    image.putpixel((1, 0), 1)
    path = _save(tmp_path, "palette.png", image, transparency=1)
    rgba = image_io.load_image(path)
    assert rgba[0, 0].tolist() == [255, 0, 0, 255] and rgba[0, 1, 3] == 0


def test_grey_alpha_keeps_alpha(tmp_path):
    image = Image.fromarray(np.array([[[100, 50]]], dtype=np.uint8), "LA")
    rgba = image_io.load_image(_save(tmp_path, "la.png", image))
    assert rgba[0, 0].tolist() == [100, 100, 100, 50]


def test_exif_orientation_is_honoured(tmp_path):
    image = Image.new("RGB", (4, 2), (0, 0, 0))
    image.putpixel((0, 0), (255, 255, 255))
    exif = Image.Exif()
    exif[0x0112] = 6  # the camera was turned: display rotated 90 degrees clockwise
    path = _save(tmp_path, "turned.jpg", image, exif=exif, quality=100)
    rgba = image_io.load_image(path)
    assert rgba.shape[:2] == (4, 2)  # portrait after rotation
    assert rgba[0, 1, 0] > 200  # the white corner moved to the top-right


def test_decompression_bombs_are_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(image_io, "MAX_PIXELS", 100)
    path = _save(tmp_path, "big.png", Image.new("RGB", (20, 20)))
    with pytest.raises(UsageError, match="refused"):
        image_io.load_image(path)


def test_write_refuses_to_overwrite_and_leaves_no_temporary(tmp_path):
    target = tmp_path / "out.png"
    image_io.write_png(target, np.zeros((2, 2, 4), dtype=np.uint8))
    with pytest.raises(UsageError, match="already exists"):
        image_io.write_png(target, np.ones((2, 2, 4), dtype=np.uint8))
    assert np.asarray(Image.open(target)).max() == 0
    image_io.write_png(target, np.ones((2, 2, 4), dtype=np.uint8), force=True)
    assert np.asarray(Image.open(target)).max() == 1
    assert [p.name for p in tmp_path.iterdir()] == ["out.png"]


def test_a_failed_write_leaves_nothing_behind(tmp_path, monkeypatch):
    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(image_io.os, "link", full_disk)
    with pytest.raises(UsageError, match="No space left on device"):
        image_io.write_bytes(tmp_path / "x.bin", b"data")
    assert list(tmp_path.iterdir()) == []


def test_unique_path_never_reuses_a_name(tmp_path):
    first = image_io.unique_path(tmp_path, "shot", ".png")
    first.write_bytes(b"")
    second = image_io.unique_path(tmp_path, "shot", ".png")
    assert first.name == "shot-0001.png" and second.name == "shot-0002.png"


def test_png_round_trip_is_exact():
    image = np.random.default_rng(1).integers(0, 256, (5, 7, 4)).astype(np.uint8)
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(image_io.png_bytes(image)))), image)
