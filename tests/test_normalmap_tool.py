"""`texlab normalmap`: the CPU and GPU paths agree, 16 bits stay 16 bits, bad input is one
line, and nothing a user wrote is overwritten."""

import numpy as np
import pytest
from PIL import Image

from app.cli import main
from app.imaging.io import load_image, load_image_keeping_depth, png16_bytes
from app.tools import normalmap

from conftest import ROOT
from test_cli import one_line_error, texlab

PHOTO = ROOT / "assets" / "photos" / "gravel.png"
RECIPES = {
    "defaults": normalmap.Recipe(),
    "every band": normalmap.Recipe(2.0, normalmap.Bands(1, 0.5, 0.25, 0.125, 0.1, 0.05)),
    "clamped, denoised, sharpened, DirectX": normalmap.Recipe(
        3.0, normalmap.Bands(1, 1, 0, 0), wrap=False, denoise=2, sharpen=1.5,
        convention="directx"),
    "16 bits": normalmap.Recipe(4.0, normalmap.Bands(1, 1, 1, 1), bits=16),
    "16 bits, clamped, sharpened": normalmap.Recipe(1.0, wrap=False, sharpen=0.7, bits=16),
}


@pytest.fixture(scope="module")
def mapper(gl):
    from app.tools.normalmap_gpu import GpuNormalMapper

    if gl.ctx.version_code < 400:
        pytest.skip(f"normalmap --gpu needs OpenGL 4.0; this context offers "
                    f"{gl.ctx.version_code / 100:.1f}")
    mapper = GpuNormalMapper(gl)
    yield mapper
    mapper.release()


@pytest.fixture(scope="module")
def photo_heights():
    return normalmap.height_from_image(load_image(PHOTO))[100:300, 50:290]  # 240 x 200


@pytest.mark.parametrize("name", RECIPES)
def test_the_gpu_path_matches_numpy_within_one_step(mapper, photo_heights, name):
    recipe = RECIPES[name]
    cpu = normalmap.make_maps(photo_heights, recipe)
    gpu = mapper.make_maps(normalmap.quantise(photo_heights), recipe)
    for kind in ("normal", "height", "cavity"):
        ours, theirs = getattr(cpu, kind), getattr(gpu, kind)
        assert ours.shape == theirs.shape and ours.dtype == theirs.dtype, kind
        difference = np.abs(ours.astype(np.int64) - theirs.astype(np.int64))
        assert difference.max() <= 1, f"{kind}: {difference.max()} steps apart"
        assert (difference > 0).mean() < 0.01, kind  # and almost everywhere identical


def test_box_sums_are_the_naive_sums():
    rng = np.random.default_rng(2)
    heights = rng.integers(0, 65536, (37, 53)).astype(np.int32)
    for radius in (1, 2, 6, 16, 40):
        for wrap in (True, False):
            padded = np.pad(heights, radius, mode="wrap" if wrap else "edge").astype(np.int64)
            naive = sum(padded[dy:dy + 37, dx:dx + 53] for dy in range(2 * radius + 1)
                        for dx in range(2 * radius + 1))
            assert np.array_equal(normalmap.box_sums(heights, radius, wrap), naive)


def test_the_widest_band_sums_stay_exact_in_int32():
    top = np.full((24, 20), normalmap.TOP, np.int32)  # every height at its highest
    widest = max(normalmap.BANDS.values())
    for wrap in (True, False):
        sums = normalmap.box_sums(top, widest, wrap)
        assert (sums == (2 * widest + 1) ** 2 * normalmap.TOP).all()


def test_a_ramp_has_the_same_slope_in_every_band():
    # wide enough that the widest band's box and neighbours (2 x 90 texels) stay inside
    ramp = np.tile(np.linspace(0.2, 0.8, 1024, dtype=np.float32), (8, 1))
    slopes = []
    for band in normalmap.BANDS:
        bands = normalmap.Bands(**{name: float(name == band) for name in normalmap.BANDS})
        n = normalmap.normals(ramp, 10.0, bands, wrap=False)
        slopes.append(n[4, 512, 0] / n[4, 512, 2])
    assert len(slopes) == 6
    assert np.allclose(slopes, slopes[0], rtol=1e-2) and slopes[0] < 0  # rises to the right


def test_normalmap_writes_every_map_asked_for(gl, tmp_path):
    out = {name: tmp_path / f"{name}.png" for name in ("normal", "height", "cavity", "preview")}
    result = texlab("normalmap", str(PHOTO), "-o", str(out["normal"]), "--height",
                    str(out["height"]), "--cavity", str(out["cavity"]), "--preview",
                    str(out["preview"]), "--medium", "1")
    assert result.returncode == 0, result.stderr
    normal = np.asarray(Image.open(out["normal"]))
    assert normal.shape == (512, 512, 4) and normal[..., 2].min() > 128  # all facing out
    assert np.asarray(Image.open(out["height"])).shape == (512, 512)
    cavity = np.asarray(Image.open(out["cavity"]))
    assert cavity.min() < 128 < cavity.max()  # the gaps between the stones are dark
    preview = np.asarray(Image.open(out["preview"]).convert("RGB"))
    assert preview.shape == (360, 480, 3)
    centre = preview[120:240, 180:300].astype(float)
    assert centre.std() > 10  # lit bumps, not a flat shade


def test_sixteen_bit_heights_in_give_sixteen_bit_maps_out(gl, tmp_path):
    y, x = np.mgrid[0:64, 0:64]
    gentle = (30000 + 3 * x + 2 * y).astype(np.uint16)  # steps far below one 8-bit step
    source = tmp_path / "heights16.png"
    source.write_bytes(png16_bytes(gentle))
    assert np.array_equal(load_image_keeping_depth(source), gentle)
    out = tmp_path / "normals16.png"
    assert main([str(a) for a in ("normalmap", source, "-o", out, "--bits", "16", "--clamp",
                                  "--intensity", "200")]) == 0
    written = Image.open(out)
    assert written.mode == "RGB"  # Pillow reads 16-bit RGB as 8 bits: decode it ourselves
    normals16 = _decode_png16_rgb(out.read_bytes(), 64, 64)
    cli_bands = normalmap.Bands(1.0, 0.5, 0.25, 0.0)  # the command's defaults
    expected = normalmap.make_maps(gentle / 65535.0, normalmap.Recipe(
        200.0, cli_bands, wrap=False, bits=16)).normal
    assert np.array_equal(normals16, expected)
    assert len(np.unique(normals16[20:44, 20:44, 0])) == 1  # a plane: one normal
    assert normals16[32, 32, 0] < 32768 - 100  # rises to the right: red below the middle


def test_the_coarse_bands_are_options_of_the_command(tmp_path):
    source = tmp_path / "crop.png"
    crop = load_image(PHOTO)[:96, :128]
    Image.fromarray(crop).save(source)
    out = tmp_path / "coarse.png"
    assert main([str(a) for a in ("normalmap", source, "-o", out, "--fine", "0", "--medium",
                                  "0", "--large", "0", "--coarse", "1", "--very-coarse",
                                  "0.5")]) == 0
    expected = normalmap.make_maps(normalmap.height_from_image(crop), normalmap.Recipe(
        2.0, normalmap.Bands(0, 0, 0, 0, coarse=1, very_coarse=0.5))).normal
    assert np.array_equal(np.asarray(Image.open(out)), expected)


def _decode_png16_rgb(data: bytes, width: int, height: int) -> np.ndarray:
    """Our own writer's files: IDAT after IHDR, filter 0 on every row."""
    import zlib

    start = data.index(b"IDAT") + 4
    length = int.from_bytes(data[start - 8:start - 4], "big")
    rows = np.frombuffer(zlib.decompress(data[start:start + length]), np.uint8)
    rows = rows.reshape(height, 1 + width * 6)
    assert not rows[:, 0].any()
    return rows[:, 1:].copy().view(">u2").reshape(height, width, 3).astype(np.uint16)


@pytest.mark.parametrize("args, message", [
    (["--bits", "12"], "invalid choice: 12"),
    (["--fine", "0", "--medium", "0", "--large", "0"], "every band's weight is 0"),
    (["--intensity", "-1"], "--intensity must be a number from 0 to 1000000, got -1"),
    (["--medium", "inf"], "--medium must be a number from 0 to 1000000, got inf"),
    (["--denoise", "40"], "--denoise must be an integer from 0 to 16, got 40"),
    (["--wrap", "--clamp"], "not allowed with argument"),
])
def test_bad_options_are_one_line_and_exit_2(tmp_path, args, message):
    line = one_line_error(texlab("normalmap", str(PHOTO), "-o", str(tmp_path / "n.png"),
                                 *args), 2)
    assert message in line
    assert not (tmp_path / "n.png").exists()


def test_a_channel_that_the_image_lacks_is_one_line_and_exit_2(tmp_path):
    source = tmp_path / "grey16.png"
    source.write_bytes(png16_bytes(np.full((8, 8), 40000, np.uint16)))
    line = one_line_error(texlab("normalmap", str(source), "-o", str(tmp_path / "n.png"),
                                 "--channel", "g"), 2)
    assert "a grey image has no channel 'g'" in line


def test_nothing_is_overwritten_without_force(tmp_path):
    taken = tmp_path / "cavity.png"
    taken.write_bytes(b"mine")
    normal = tmp_path / "normal.png"
    line = one_line_error(texlab("normalmap", str(PHOTO), "-o", str(normal), "--cavity",
                                 str(taken)), 2)
    assert "cavity.png: already exists (use --force" in line
    assert taken.read_bytes() == b"mine" and not normal.exists()  # checked before any work
    line = one_line_error(texlab("normalmap", str(PHOTO), "-o", str(PHOTO), "--force"), 2)
    assert "is the input" in line
    line = one_line_error(texlab("normalmap", str(PHOTO), "-o", str(normal), "--height",
                                 str(normal)), 2)
    assert "given for both" in line
    line = one_line_error(texlab("normalmap", str(PHOTO), "-o", str(tmp_path / "n.jpg")), 2)
    assert "name it .png" in line
