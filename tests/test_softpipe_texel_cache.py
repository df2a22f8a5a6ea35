"""softpipe (Mesa 22.3) reads one texel of some bilinear footprints from the wrong place, and
the conformance model says so instead of allowing it.

softpipe fetches texels through a cache of 32 x 32 texel tiles, direct-mapped onto 16 slots
(slot = (tile column + 9 tile row) mod 16 at level 0), and takes a LINEAR sample's four
texels one after another, each as a pointer into its tile's slot. Where the footprint
straddles four tiles and the tile of the third texel, tau(i0, j1), shares a slot with the
tile of the second, tau(i1, j0), the third fetch overwrites the slot the second one points
into: softpipe then weighs the texel at tau(i1, j0)'s place inside the *other* tile. On a
256 x 256 texture that happens where t wraps (REPEAT) between texel rows 255 and 0 at every
tile column boundary, and where s wraps across column 255|0 between tile rows 3 and 4.

GL 4.6 section 8.14.2 (equation 8.11) defines LINEAR as the weighted sum of exactly the four
texels tau(i0, j0), tau(i1, j0), tau(i0, j1), tau(i1, j1): no precision the specification
leaves free (sub-pixel bits, varying interpolation, sub-texel weights, clipping) reads a texel
32 columns and 224 rows away. So the state this breaks is a driver bug, documented in the
README ("Two drivers") and pinned here; it is not exempted from the model.
"""

from dataclasses import replace

import numpy as np
import pytest

from app.compare import compare_case
from app.core.conformance import verdict
from app.core.scene import (
    Camera,
    Draw,
    Frame,
    ImageTexture,
    Material,
    Mesh,
    Sampler,
    TexEnvStage,
    TextureUnit,
)
from app.cpu.renderer import render as reference
from app.techniques import Inputs, get

from conftest import interval

TILE = 32  # softpipe's texture tile, texels
SLOTS = 16  # its direct-mapped cache entries
SIZE = (4, 4)
# The one state of `texlab compare --all` softpipe fails (128 x 128, pixel (7, 39)).
TUNNEL = {"scene": "tunnel", "filter": "LINEAR", "texture": "image"}


def _slot(column: int, row: int) -> int:
    """The cache entry softpipe keeps the level-0 tile (column, row) in."""
    return (column + 9 * row) % SLOTS


def _lit_tiles(*tiles) -> ImageTexture:
    """256 x 256, black but for each named tile (column, row; rows counted in t, from the
    bottom) at 255 in its own channel: red for the first, green for the second."""
    texels = np.zeros((256, 256, 4), np.uint8)
    texels[..., 3] = 255
    for channel, (column, row) in enumerate(tiles):
        texels[row * TILE:(row + 1) * TILE, column * TILE:(column + 1) * TILE, channel] = 255
    return ImageTexture(np.ascontiguousarray(texels[::-1]))  # image rows run top down


def _corner_frame(column: int, row: int) -> Frame:
    """Every pixel samples (GL_LINEAR, REPEAT) the corner where tile (column, row) meets the
    next column and row, wrapping: the footprint is the last texel column and row of the tile
    and the first of the next, each of the four texels at weight 1/4. Red lights the tile of
    tau(i0, j1), green the tile of tau(i1, j0)."""
    w, h = SIZE
    st = ((column + 1) * TILE / 256, (row + 1) * TILE / 256)
    camera = Camera(eye=(0, 0, 1), target=(0, 0, 0), ortho=(0, w, 0, h), near=0.1, far=10)
    quad = Mesh.build([(0, 0, 0), (w, 0, 0), (w, h, 0), (0, h, 0)], [(0, 1, 2), (0, 2, 3)],
                      np.tile(st, (4, 1)))
    texture = _lit_tiles((column, (row + 1) % 8), ((column + 1) % 8, row))
    unit = TextureUnit(texture, Sampler("LINEAR", "LINEAR", "REPEAT", "REPEAT"),
                       TexEnvStage("REPLACE"))
    return Frame(camera, (Draw(quad, Material((unit,))),), clear_color=(0, 0, 0, 1))


def _softpipe_only(renderer):
    if not renderer.gl.renderer.startswith("softpipe"):
        pytest.skip(f"pins softpipe's texel cache; the driver is {renderer.gl.renderer}")


def test_the_model_allows_a_tile_corner_only_its_own_four_texels():
    """The spec's value, a quarter of each lit tile, is inside the interval; softpipe's,
    red twice and no green, is outside it."""
    frame = _corner_frame(5, 7)
    assert (reference(frame, SIZE).image[1, 1, :2] == (64, 64)).all()
    lo, hi, _ = interval(frame, SIZE)
    spec = np.full(SIZE + (4,), (64, 64, 0, 255), np.uint8)
    softpipe = np.full(SIZE + (4,), (128, 0, 0, 255), np.uint8)
    assert verdict(spec, lo, hi)[0]
    assert verdict(softpipe, lo, hi)[1].all()


def test_softpipe_weighs_a_texel_of_the_colliding_tile(renderer):
    """At the 16 tile corners where t or s wraps, softpipe reads tau(i1, j0) from the tile of
    tau(i0, j1) exactly where the two tiles share a cache entry, and right elsewhere."""
    _softpipe_only(renderer)
    for column, row in [(c, r) for c in range(8) for r in (3, 7)]:
        collides = _slot((column + 1) % 8, row) == _slot(column, (row + 1) % 8)
        expected = (128, 0) if collides else (64, 64)
        got = renderer.render(_corner_frame(column, row), SIZE)[1, 1, :2]
        assert tuple(got) == expected, (column, row, collides)


def test_the_tunnel_state_fails_on_softpipe_by_that_texel_alone(renderer):
    """`compare --all`'s one failure on softpipe: one pixel outside its interval, and there
    softpipe reads nothing from the tile of the footprint's tau(i1, j0) (texel (192, 255),
    tile (6, 7), the probe says), whose weight the reference gives it."""
    _softpipe_only(renderer)
    technique = get("minification")
    state = technique.state(TUNNEL)
    case = compare_case(renderer, technique, state, (128, 128))
    gpu, bounds = case.gpu, case.reference
    outside = np.argwhere(verdict(gpu, bounds.lo, bounds.hi)[1])
    assert outside.tolist() == [[39, 7]]
    frame = technique.frame(state, Inputs((128, 128), 0.0, None))
    (draw,) = frame.draws
    (unit,) = draw.material.units
    material = replace(draw.material, units=(replace(unit, texture=_lit_tiles((6, 7))),))
    lit = replace(frame, draws=(replace(draw, material=material),))
    assert renderer.render(lit, (128, 128))[39, 7, 0] == 0
    assert reference(lit, (128, 128)).image[39, 7, 0] > 60  # weight a (1 - b), about 0.31
