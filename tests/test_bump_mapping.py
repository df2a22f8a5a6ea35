"""Bump mapping's conventions: the lecture's 9 x 9 differences, the normal map's sign
conventions, tangent frames (mirrored ones included) and wrapping."""

import numpy as np
import pytest

from app.compare import compare_case
from app.core.geometry import quad, sphere, torus
from app.imaging.procedural import LECTURE_HEIGHTS, brick_heights
from app.techniques.base import state_label
from app.techniques.bump_mapping import MARKED, TECHNIQUE
from app.tools import normalmap

# The lecture's 9 x 9 differences worked out by hand at the 7 x 7 interior texels. Texture
# space has y up: y = 0 is the *bottom* image row (row 8 of LECTURE_HEIGHTS), so each table
# lists y = 7 (top) down to y = 1, x = 1 .. 7 left to right.
HAND_BU = (  # bU = T(x-1, y) - T(x+1, y)
    (-4, -4, 0, 4, 4, 2, 0),
    (-4, -4, 0, 4, 4, 2, 0),
    (-4, -4, 0, 4, 2, 0, 0),
    (-4, -4, 0, 2, 0, 0, 0),
    (-4, -4, -2, 0, 0, 0, 0),
    (-2, -4, -2, 0, 0, 0, 0),
    (0, -2, -2, 0, 0, 0, 0),
)
HAND_BV = (  # bV = T(x, y-1) - T(x, y+1)
    (0, 0, 0, 0, 0, 0, 0),
    (0, 0, 0, 0, 0, 2, 2),
    (0, 0, 0, 0, 2, 4, 4),
    (0, 0, 0, 2, 4, 4, 4),
    (-2, -2, -2, 0, 0, 0, 0),
    (-2, -4, -4, -4, -4, -4, -4),
    (0, -2, -4, -4, -4, -4, -4),
)


def _hand(table, x, y):
    return table[7 - y][x - 1]


def test_the_lecture_differences_match_the_hand_worked_table():
    heights = np.array(LECTURE_HEIGHTS, dtype=np.float32)
    bu, bv = normalmap.differences(heights, wrap=False)
    for y in range(1, 8):
        for x in range(1, 8):
            row = 8 - y  # y up: image row 8 is y = 0
            assert (bu[row, x], bv[row, x]) == (_hand(HAND_BU, x, y), _hand(HAND_BV, x, y)), \
                f"texel (x={x}, y={y})"


def test_the_slide_marked_texels_are_in_the_table():
    assert MARKED == {(3, 7): (0, 0), (5, 7): (4, 0), (5, 5): (2, 2), (3, 2): (-2, -4)}
    for (x, y), expected in MARKED.items():
        assert (_hand(HAND_BU, x, y), _hand(HAND_BV, x, y)) == expected


def _dome(size=65):
    y, x = np.mgrid[0:size, 0:size].astype(np.float32)
    centre = (size - 1) / 2
    return np.clip(1.0 - ((x - centre) ** 2 + (y - centre) ** 2) / (size * 0.4) ** 2, 0, 1)


@pytest.mark.parametrize("convention, upper_green", [("opengl", "above"), ("directx", "below")])
def test_dome_slopes_follow_the_convention(convention, upper_green):
    encoded = normalmap.encode(normalmap.normals(_dome(), intensity=4.0), convention)
    upper_slope = encoded[20, 32]  # above the centre in the picture
    right_slope = encoded[32, 44]
    green = upper_slope[1] / 255
    assert (green > 0.5) if upper_green == "above" else (green < 0.5)
    assert right_slope[0] / 255 > 0.5
    assert abs(int(upper_slope[0]) - 128) <= 1 and abs(int(right_slope[1]) - 128) <= 1
    assert tuple(encoded[0, 0][:3]) == (128, 128, 255)  # flat: straight out


def test_sixteen_bit_output_keeps_the_extra_precision():
    n = normalmap.normals(_dome(), intensity=0.05)
    coarse = normalmap.encode(n, bits=8)[..., :3].astype(np.float64) / 255
    fine = normalmap.encode(n, bits=16).astype(np.float64) / 65535
    exact = n * 0.5 + 0.5
    assert np.abs(fine - exact).max() <= 0.5 / 65535 + 1e-7
    assert np.abs(coarse - exact).max() > 100 * np.abs(fine - exact).max()


@pytest.mark.parametrize("mesh", [quad(((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0))),
                                  sphere(), torus()], ids=["quad", "sphere", "torus"])
def test_tangent_frames_are_orthonormal_and_point_where_u_grows(mesh):
    t, w, n = mesh.tangents[:, :3], mesh.tangents[:, 3], mesh.normals
    assert np.allclose(np.linalg.norm(t, axis=1), 1, atol=1e-5)
    assert np.abs(np.sum(t * n, axis=1)).max() < 1e-5
    assert set(np.unique(w)) <= {-1.0, 1.0}
    # Per triangle, the surface direction of growing u and of growing v.
    for a, b, c in mesh.indices:
        e1, e2 = mesh.positions[b] - mesh.positions[a], mesh.positions[c] - mesh.positions[a]
        d1, d2 = mesh.uv[b] - mesh.uv[a], mesh.uv[c] - mesh.uv[a]
        det = d1[0] * d2[1] - d2[0] * d1[1]
        if abs(det) < 1e-9:
            continue
        dp_du = (e1 * d2[1] - e2 * d1[1]) / det
        dp_dv = (e2 * d1[0] - e1 * d2[0]) / det
        for vertex in (a, b, c):
            bitangent = np.cross(n[vertex], t[vertex]) * w[vertex]
            assert np.dot(t[vertex], dp_du) > 0, f"T against u at vertex {vertex}"
            assert np.dot(bitangent, dp_dv) > 0, f"B against v at vertex {vertex}"


def test_the_mirrored_half_of_the_torus_is_left_handed():
    mesh = torus()
    first_half = mesh.positions[:, 1] > 1e-6  # the unmirrored half has y > 0 (phi in 0..pi)
    second_half = mesh.positions[:, 1] < -1e-6
    assert np.all(mesh.tangents[first_half, 3] == 1.0)
    assert np.all(mesh.tangents[second_half, 3] == -1.0)


def test_wrapping_makes_the_normal_map_tile_without_a_seam():
    heights = brick_heights(64)[..., 0].astype(np.float32) / 255
    tiled_heights = np.tile(heights, (2, 2))
    for bands in (normalmap.Bands(), normalmap.Bands(0.5, 1.0, 1.0, 0.5)):
        wrapped = normalmap.normals(heights, 2.0, bands, wrap=True)
        of_the_tiling = normalmap.normals(tiled_heights, 2.0, bands, wrap=True)
        assert np.abs(np.tile(wrapped, (2, 2, 1)) - of_the_tiling).max() < 1e-5
    clamped = normalmap.normals(heights, 2.0, wrap=False)
    inner = normalmap.normals(tiled_heights, 2.0, wrap=False)[64 - 32:64 + 32, 64 - 32:64 + 32]
    # Clamped edges differ from what the tiling has across the seam.
    assert np.abs(np.tile(clamped, (2, 2, 1))[32:96, 32:96] - inner).max() > 0.1


@pytest.mark.parametrize("state", TECHNIQUE.showcase_states(), ids=state_label)
def test_the_showcase_passes_the_conformance_model(renderer, state):
    """On any driver: intervals where the normal is the interpolated one (and the unlit
    views), the spec model's statistical tolerances where filtered heights perturb it."""
    case = compare_case(renderer, TECHNIQUE, state, (128, 128), model="conformance")
    assert case.metrics.passed, case.summary()
