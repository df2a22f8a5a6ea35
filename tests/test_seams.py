"""Seams: `texlab seamless` makes images tile, atlas gutters keep neighbours out, and the
sphere's seam shows only when it is made wrong."""

import numpy as np
import pytest
from PIL import Image

from app.core.geometry import sphere
from app.imaging.atlas import pack
from app.imaging.io import asset_image, asset_photo, load_image_keeping_depth, png16_bytes
from app.imaging.mipmap import box_chain
from app.techniques import Inputs, get
from app.tools import seamless

from conftest import ROOT
from test_cli import one_line_error, texlab


def _crop(image):
    """Off the tile grid, so that the procedural textures no longer tile either."""
    height, width = image.shape[:2]
    return image[7:height - 30, 11:width - 50]


IMAGES = {"gravel photo": lambda: asset_photo("gravel"),
          "brick-wall photo": lambda: asset_photo("brick-wall"),
          "pebbles, cropped": lambda: _crop(asset_image("pebbles")),
          "bricks, cropped": lambda: _crop(asset_image("bricks"))}


@pytest.mark.parametrize("name", IMAGES)
def test_periodic_removes_the_seam_and_keeps_the_picture(name):
    image = IMAGES[name]()
    before = seamless.seam_report(image)
    tiling = seamless.make_seamless(image, "periodic")
    after = seamless.seam_report(tiling)
    assert before.ratio > 2.5  # the input really has a seam
    assert after.border <= after.interior, after.line()  # no larger than inside
    change = np.abs(tiling[..., :3].astype(float) - image[..., :3]).mean()
    # Only the smooth shading moves (measured: 2.9 and 3.7 steps on the photos).
    assert change < (5.0 if "photo" in name else 20.0), change
    assert tiling.shape == image.shape and tiling.dtype == image.dtype


@pytest.mark.parametrize("name", IMAGES)
def test_crossfade_makes_the_border_as_plain_as_the_inside(name):
    image = IMAGES[name]()
    before = seamless.seam_report(image)
    after = seamless.seam_report(seamless.make_seamless(image, "crossfade"))
    # Its border joins two original neighbours, so it is as plain as a typical column pair
    # (measured: 0.43 to 1.06 of the interior).
    assert after.ratio < seamless.SEAM_UNSEEN and after.ratio < before.ratio / 3, after.line()


def test_crossfade_keeps_the_contrast():
    """The variance-preserving blend: no washed-out band where the copies meet."""
    image = asset_photo("gravel")
    tiling = seamless.make_seamless(image, "crossfade").astype(float)
    middle_band = tiling[:, 120:136, 0]  # where the weights are near one half
    assert middle_band.std() > 0.85 * image[..., 0].std()


def test_periodic_is_exact_on_a_ramp_plus_texture():
    """A ramp is all 'smooth component': what tiles is the texture on top of it."""
    y, x = np.mgrid[0:64, 0:96]
    texture = 60 + 20 * np.sin(2 * np.pi * x / 16) * np.cos(2 * np.pi * y / 8)  # tiles
    ramp = 1.2 * x + 0.5 * y
    image = np.clip(texture + ramp, 0, 255).round().astype(np.uint8)
    tiling = seamless.make_seamless(np.dstack([image] * 3), "periodic")[..., 0].astype(float)
    detail = tiling - tiling.mean() - (texture - texture.mean())
    assert np.abs(detail).mean() < 6.0  # what is left is the ramp's smooth remainder
    assert seamless.seam_report(tiling).ratio < 1.0


def test_sixteen_bit_grey_stays_sixteen_bit(tmp_path):
    heights = asset_photo("gravel")[:200, :300, 0].astype(np.uint16) * 257
    source = tmp_path / "heights.png"
    source.write_bytes(png16_bytes(heights))
    out = tmp_path / "tiling.png"
    result = texlab("seamless", str(source), "-o", str(out))
    assert result.returncode == 0, result.stderr
    tiling = load_image_keeping_depth(out)
    assert tiling.dtype == np.uint16 and tiling.shape == heights.shape
    assert seamless.seam_report(tiling).ratio < 1.0


def test_check_reports_before_and_after(tmp_path):
    out = tmp_path / "tiling.png"
    result = texlab("seamless", str(ROOT / "assets" / "photos" / "gravel.png"), "-o", str(out),
                    "--check", "--method", "crossfade", "--overlap", "0.5")
    assert result.returncode == 0, result.stderr
    before, after = result.stdout.strip().splitlines()
    assert "gravel.png: border jump 44.85, interior 13.83 (ratio 3.24: the seam shows; " \
           "1.15 or less tiles unseen)" in before
    assert after.startswith(f"{out}: border jump") and Image.open(out).size == (512, 512)


@pytest.mark.parametrize("args, message", [
    ([], "give -o OUT.png, or --check"),
    (["-o", "x.png", "--overlap", "0"], "--overlap must be a number over 0 and up to 1, got 0"),
    (["-o", "x.png", "--method", "mirror"], "invalid choice: 'mirror'"),
    (["-o", "x.jpg"], "name it .png"),
])
def test_bad_usage_is_one_line_and_exit_2(tmp_path, args, message):
    photo = ROOT / "assets" / "photos" / "gravel.png"
    line = one_line_error(texlab("seamless", str(photo), *args, cwd=tmp_path), 2)
    assert message in line
    assert not (tmp_path / "x.png").exists()


def test_an_existing_output_is_kept(tmp_path):
    out = tmp_path / "tiling.png"
    out.write_bytes(b"mine")
    line = one_line_error(texlab("seamless", str(ROOT / "assets" / "photos" / "gravel.png"),
                                 "-o", str(out)), 2)
    assert "already exists" in line and out.read_bytes() == b"mine"


# -- atlas gutters ------------------------------------------------------------------------------

def _materials():
    return [np.full((32, 32, 4), (*colour, 255), np.uint8)
            for colour in ((200, 40, 40), (40, 200, 40), (40, 40, 200), (220, 220, 60))]


def test_gutters_repeat_each_region_s_edge():
    atlas = pack(_materials(), columns=2, cell=64, gutter=8)
    assert atlas.pixels.shape == (128, 128, 4)
    for index, colour in enumerate(((200, 40, 40), (40, 200, 40), (40, 40, 200),
                                    (220, 220, 60))):
        row, column = divmod(index, 2)
        cell = atlas.pixels[row * 64:(row + 1) * 64, column * 64:(column + 1) * 64]
        assert np.all(cell[..., :3] == colour)  # the gutter holds the region's own colour
        u0, v0, u1, v1 = atlas.regions[index]
        assert (u0 * 128, u1 * 128) == (column * 64 + 8, column * 64 + 56)
        assert (128 - v1 * 128, 128 - v0 * 128) == (row * 64 + 8, row * 64 + 56)  # v up


@pytest.mark.parametrize("gutter, clean", [(0, False), (8, True)])
def test_coarse_levels_read_the_neighbour_only_without_a_gutter(gutter, clean):
    """What bilinear reads one texel outside a region at mipmap level 3 (8 x 8 texels of
    level 0 per texel): with an 8-texel gutter, still the region's own colour."""
    atlas = pack(_materials(), columns=2, cell=64, gutter=gutter)
    level3 = box_chain(atlas.pixels)[2].astype(int)  # levels 1, 2, 3: index 2
    u0, _, u1, _ = atlas.regions[0]
    right_edge = round(u1 * 128 / 8)  # the first level-3 texel right of region 0
    outside = level3[2:6, right_edge, :3]
    inside = level3[2:6, right_edge - 1, :3]
    assert np.all(outside == inside) == clean


def test_the_atlas_cube_bleeds_less_with_gutters(renderer):
    """Far away (and magnified with the matching LOD bias), the cube's face edges pick up
    the atlas neighbours' colours without gutters: those pixels move when gutters go on."""
    technique = get("seams")
    pictures = {gutter: renderer.render(technique.frame(
        technique.state({"scene": "cube", "gutter": gutter}), Inputs((240, 150))),
        (240, 150))[..., :3].astype(int) for gutter in ("off", "on")}
    moved = np.abs(pictures["on"] - pictures["off"]).max(axis=2)
    assert (moved > 24).sum() > 100  # a real change, along the edges


# -- the sphere's seam --------------------------------------------------------------------------

def test_a_welded_seam_runs_u_backwards_across_one_strip():
    def spread(mesh):
        u = mesh.uv[:, 0][mesh.indices]
        return u.max(axis=1) - u.min(axis=1)

    assert spread(sphere()).max() <= 1 / 16 + 1e-6
    welded = spread(sphere(shared_seam=True))
    assert welded.max() == pytest.approx(15 / 16) and (welded > 0.5).sum() == 14


@pytest.mark.parametrize("wrap, seam_shows", [("REPEAT", False), ("CLAMP_TO_EDGE", True)])
def test_clamping_shows_the_longitude_seam(renderer, wrap, seam_shows):
    technique = get("seams")
    picture = renderer.render(technique.frame(technique.state({"scene": "sphere", "wrap": wrap}),
                                              Inputs((128, 128))), (128, 128))[..., :3]
    jumps = np.abs(np.diff(picture.astype(int), axis=1)).sum(axis=2)[40:88, 40:88].mean(axis=0)
    assert (jumps.max() > 10 * max(np.median(jumps), 1.0)) == seam_shows
