"""The input matrix of README.md ("Images texlab reads"): every kind of file a user may hand
texlab either loads with its documented conversion or fails with exit 2 and one line that
names the file and the reason, in every command that reads an image."""

import io
import os
import shutil
import subprocess
import sys
from functools import lru_cache

import numpy as np
import pytest
from PIL import Image

from app.cli import main
from app.gpu.renderer import GpuRenderer
from app.imaging import io as image_io
from app.imaging.mipmap import level_sizes

from conftest import ROOT

CHECKER = ROOT / "assets" / "textures" / "checker.png"


def _truncated_png(path):
    data = CHECKER.read_bytes()
    path.write_bytes(data[: len(data) // 2])


def _bad_crc_png(path):
    data = bytearray(CHECKER.read_bytes())
    data[len(data) // 2] ^= 0xFF  # inside the compressed image data
    path.write_bytes(bytes(data))


@lru_cache(maxsize=1)
def _bomb_bytes() -> bytes:
    # 9000 x 9000 (81 Mpixels, over texlab's 64) of one colour: 80 kB of PNG
    buffer = io.BytesIO()
    Image.new("L", (9000, 9000)).save(buffer, format="PNG")
    return buffer.getvalue()


BROKEN = {
    "empty.png": (lambda p: p.write_bytes(b""), "empty file (0 bytes)"),
    "text.png": (lambda p: p.write_text("not a picture\n"), "not an image file texlab can read"),
    "truncated.png": (_truncated_png, "broken or truncated image"),
    "corrupt.png": (_bad_crc_png, "broken or truncated image"),
    "folder.png": (lambda p: p.mkdir(), "is a directory, not an image"),
    "missing.png": (lambda p: None, "no such file"),
    "bomb.png": (lambda p: p.write_bytes(_bomb_bytes()),
                 "refused, 9000x9000 is over 67108864 pixels"),
}

# every command that reads an image, with IN where the image goes and OUT its output
READERS = {
    "shot": ["shot", "--technique", "texture-mapping", "--texture", "IN", "-o", "OUT.png"],
    "gallery": ["gallery", "--texture", "IN", "-o", "OUT"],
    "compare": ["compare", "--technique", "texture-mapping", "--texture", "IN"],
    "run": ["run", "--texture", "IN"],
    "mipchain": ["mipchain", "IN", "-o", "OUT"],
    "normalmap": ["normalmap", "IN", "-o", "OUT.png"],
    "seamless": ["seamless", "IN", "-o", "OUT.png"],
    "seamless --check": ["seamless", "--check", "IN"],
    "studio": ["studio", "IN", "-o", "OUT"],
}


def _command(reader, image, out):
    return [str(image) if a == "IN" else a.replace("OUT", str(out)) for a in READERS[reader]]


def texlab(*args, prefix=()):
    """texlab in a fresh process, as a user runs it."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([*prefix, sys.executable, "-m", "app", *args], capture_output=True,
                          text=True, env=env)


def one_line(stderr):
    assert "Traceback" not in stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("texlab: "), stderr
    return lines[0]


@pytest.mark.parametrize("name", sorted(BROKEN))
@pytest.mark.parametrize("reader", list(READERS))
def test_every_reader_refuses_a_broken_image_in_one_line(tmp_path, capsys, monkeypatch,
                                                         reader, name):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    make, reason = BROKEN[name]
    image = tmp_path / name
    make(image)
    assert main(_command(reader, image, tmp_path / "out")) == 2
    assert one_line(capsys.readouterr().err) .startswith(f"texlab: {image}: {reason}")
    assert sorted(p.name for p in tmp_path.iterdir()) == ([name] if image.exists() else [])


@pytest.mark.parametrize("name", ["empty.png", "truncated.png", "text.png"])
def test_a_fresh_process_prints_no_traceback(tmp_path, name):
    make, reason = BROKEN[name]
    make(tmp_path / name)
    result = texlab(*_command("shot", tmp_path / name, tmp_path / "out"))
    assert result.returncode == 2
    assert reason in one_line(result.stderr)


def _without_root_powers():
    """Root reads every file; a root without the DAC capabilities (setpriv, util-linux)
    meets file permissions as any user does."""
    if os.geteuid() != 0:
        return ()
    if not shutil.which("setpriv"):
        pytest.skip("root, and no setpriv to drop the permission-override capabilities")
    return ("setpriv", "--bounding-set", "-dac_override,-dac_read_search")


def test_an_unreadable_image_is_one_line_and_exit_2(tmp_path):
    secret = tmp_path / "secret.png"
    shutil.copy(CHECKER, secret)
    secret.chmod(0)
    result = texlab(*_command("shot", secret, tmp_path / "out"), prefix=_without_root_powers())
    assert result.returncode == 2
    assert one_line(result.stderr) == f"texlab: {secret}: permission denied"


def test_an_unwritable_folder_is_one_line_and_leaves_nothing(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    result = texlab("shot", "--technique", "texture-mapping", "--size", "16x16",
                    "-o", str(locked / "x.png"), prefix=_without_root_powers())
    assert result.returncode == 2
    assert one_line(result.stderr).startswith(f"texlab: {locked / 'x.png'}: cannot write")
    assert list(locked.iterdir()) == []


# -- conversions ---------------------------------------------------------------------------

def _save(tmp_path, name, image, **options):
    path = tmp_path / name
    image.save(path, **options)
    return path


def test_cmyk_jpeg_becomes_rgb_without_a_profile(tmp_path):
    cyan = Image.new("CMYK", (8, 8), (255, 0, 0, 0))
    rgba = image_io.load_image(_save(tmp_path, "cyan.jpg", cyan, quality=100))
    assert rgba.shape == (8, 8, 4) and (rgba[..., 3] == 255).all()
    assert np.abs(rgba[4, 4, :3].astype(int) - (0, 255, 255)).max() <= 3


def test_an_animated_gif_gives_its_first_frame_and_says_so(tmp_path, capsys):
    frames = [Image.new("RGB", (4, 4), colour) for colour in ("red", "lime", "blue")]
    path = tmp_path / "blink.gif"
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=100)
    rgba = image_io.load_image(path)
    assert rgba[0, 0].tolist() == [255, 0, 0, 255]
    assert capsys.readouterr().err == (f"texlab: warning: {path}: an animation of 3 frames, "
                                       "its first frame is used\n")


def test_a_name_with_spaces_and_non_ascii_characters_works(gl, tmp_path, capsys):
    folder = tmp_path / "mes images d'été"
    folder.mkdir()
    picture = _save(folder, "façade ✓ 1.png", Image.new("RGB", (8, 8), (255, 0, 255)))
    out = folder / "résultat ✓.png"
    assert main(["shot", "--technique", "texture-mapping", "--texture", str(picture),
                 "--set", "env=REPLACE", "--size", "48x32", "-o", str(out)]) == 0
    assert (np.asarray(Image.open(out)).reshape(-1, 3) == (255, 0, 255)).all(axis=1).mean() > .2
    broken = folder / "cassé ✗.png"
    broken.write_bytes(b"\x89PNG")
    assert main(["mipchain", str(broken), "-o", str(folder / "chaîne")]) == 2
    assert one_line(capsys.readouterr().err).startswith(f"texlab: {broken}: ")


@pytest.mark.parametrize("size", [(1, 1), (1, 64), (64, 1), (37, 23)])
def test_odd_sizes_upload_exactly_with_a_full_chain(renderer, size):
    """Rows of 1 or 37 RGBA texels are not 8-byte multiples: without an unpack alignment of 1
    the GPU would read each row from the wrong offset and shear the image."""
    from app.core.scene import ImageTexture

    width, height = size
    rng = np.random.default_rng(width * 100 + height)
    pixels = rng.integers(0, 256, (height, width, 4), dtype=np.uint8)
    texture = ImageTexture(pixels, mipmaps="hardware")
    levels = renderer.texture_levels(texture)
    assert np.array_equal(levels[0], pixels)
    assert [(level.shape[1], level.shape[0]) for level in levels] == level_sizes(width, height)
    assert levels[-1].shape[:2] == (1, 1)


@pytest.mark.parametrize("size", ["1x1", "1x40", "37x23"])
def test_odd_sized_user_images_match_the_reference(gl, tmp_path, capsys, size):
    width, height = (int(n) for n in size.split("x"))
    rng = np.random.default_rng(width + height)
    pixels = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    path = _save(tmp_path, f"{size}.png", Image.fromarray(pixels))
    assert main(["compare", "--technique", "texture-mapping", "--texture", str(path),
                 "--set", "texture=image", "--set", "env=REPLACE", "--set", "wrap=REPEAT",
                 "--set", "scale=3", "--size", "64x40"]) == 0
    assert "4 cases on" in capsys.readouterr().out  # both filters and views, wrapped 3 times
    assert main(["mipchain", str(path), "-o", str(tmp_path / "chain")]) == 0
    written = sorted((tmp_path / "chain").glob("*.png"))
    assert [Image.open(p).size for p in written] == level_sizes(width, height)


def test_an_image_over_the_gpu_limit_is_downscaled_with_a_warning(gl, tmp_path, capsys):
    largest = GpuRenderer(gl).max_texture_size
    wide = _save(tmp_path, "wide.png", Image.new("RGB", (largest + 16, 2), (0, 255, 0)))
    out = tmp_path / "out.png"
    assert main(["shot", "--technique", "texture-mapping", "--texture", str(wide),
                 "--set", "env=REPLACE", "--size", "32x32", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    assert (f"texlab: warning: {wide}: {largest + 16}x2 is over this GPU's GL_MAX_TEXTURE_SIZE "
            f"({largest}), downscaled to {largest}x2") in err
    assert (np.asarray(Image.open(out)).reshape(-1, 3) == (0, 255, 0)).all(axis=1).mean() > .1


@pytest.fixture
def small_disk(tmp_path):
    """A 64 kB file system (tmpfs), mounted for the test where this user may mount."""
    folder = tmp_path / "small-disk"
    folder.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(folder)],
                             capture_output=True)
    if mounted.returncode != 0:
        pytest.skip("cannot mount a small tmpfs here (tests/test_images.py fakes a full disk)")
    yield folder
    subprocess.run(["umount", str(folder)], check=True)


def test_a_full_disk_is_one_line_and_leaves_no_partial_file(small_disk):
    (small_disk / "filler.bin").write_bytes(b"\0" * 40_000)
    result = texlab("shot", "--technique", "texture-mapping", "--set", "texture=procedural",
                    "--size", "640x400", "-o", str(small_disk / "big.png"))
    assert result.returncode == 2
    assert one_line(result.stderr) == (f"texlab: {small_disk / 'big.png'}: cannot write "
                                       "(No space left on device)")
    assert sorted(p.name for p in small_disk.iterdir()) == ["filler.bin"]
