"""The reference rasteriser: coverage, the fill rule, interpolation, derivatives, clipping."""

import numpy as np
import pytest

from app.cpu import raster


def _ortho_clip(points_xy, size):
    """Clip coordinates for window positions given in pixels (w = 1, z = 0)."""
    points = np.asarray(points_xy, dtype=np.float64)
    ndc = points / np.asarray(size) * 2.0 - 1.0
    return np.concatenate([ndc, np.zeros((len(points), 1)), np.ones((len(points), 1))], axis=1)


def _coverage_count(clip, indices, size):
    fragments = raster.rasterize(clip, {"k": np.zeros((len(clip), 1))}, np.array(indices), size)
    count = np.zeros(size[::-1], dtype=int)
    np.add.at(count, (fragments.y, fragments.x), 1)
    return count


def test_two_triangles_sharing_an_edge_through_pixel_centres_draw_every_pixel_once():
    size = (16, 16)
    # A square from pixel centre 2.5 to 12.5 split along its diagonal: edges through centres.
    clip = _ortho_clip([(2.5, 2.5), (12.5, 2.5), (12.5, 12.5), (2.5, 12.5)], size)
    count = _coverage_count(clip, [(0, 1, 2), (0, 2, 3)], size)
    assert count.max() == 1
    # Left and lower edges are owned, right and upper are not: columns 2..11, rows 2..11.
    assert count.sum() == 100 and count[2:12, 2:12].all()


def test_fill_rule_owns_left_and_lower_edges():
    a, b = np.array([0, 0]), np.array([0, -5])  # going down: a left edge of a CCW triangle
    assert raster.owns_edge(a, b)
    assert not raster.owns_edge(b, a)
    assert raster.owns_edge(np.array([0, 0]), np.array([5, 0]))  # lower edge, left to right
    assert not raster.owns_edge(np.array([5, 0]), np.array([0, 0]))  # upper edge


def test_clockwise_triangles_are_drawn_unless_culled():
    size = (8, 8)
    clip = _ortho_clip([(1, 1), (1, 7), (7, 1)], size)  # clockwise on screen
    assert _coverage_count(clip, [(0, 1, 2)], size).sum() > 0
    culled = raster.rasterize(clip, {"k": np.zeros((3, 1))}, np.array([(0, 1, 2)]), size,
                              cull_back_faces=True)
    assert len(culled) == 0


def test_perspective_correct_interpolation_matches_the_projected_plane():
    """A floor receding from the camera: u interpolated perspective-correctly equals the u
    found by intersecting each pixel's ray with the plane; affine interpolation does not."""
    size = (32, 32)
    # Two vertices at w = 1 and one at w = 4: clip coordinates of a plane seen at an angle.
    clip = np.array([[-1.0, -1.0, 0.0, 1.0], [1.0, -1.0, 0.0, 1.0], [0.0, 4.0, 0.0, 4.0]])
    u = np.array([[0.0], [1.0], [0.5]])
    v = np.array([[0.0], [0.0], [1.0]])
    correct = raster.rasterize(clip, {"u": u, "v": v}, np.array([(0, 1, 2)]), size)
    affine = raster.rasterize(clip, {"u": u, "v": v}, np.array([(0, 1, 2)]), size,
                              perspective=False)
    # Exact v at a pixel: the screen position y_ndc = (4v - (1 - v)) / (1 + 3v) solved for v.
    y_ndc = (correct.y + 0.5) / size[1] * 2 - 1
    exact_v = (y_ndc + 1) / (4 - 3 * y_ndc + 1)
    assert correct.values["v"][:, 0] == pytest.approx(exact_v, abs=1e-9)
    assert np.abs(affine.values["v"][:, 0] - exact_v).max() > 0.1


def test_derivatives_are_per_two_by_two_quad():
    size = (8, 8)
    clip = _ortho_clip([(0, 0), (8, 0), (8, 8), (0, 8)], size)
    # u grows 0.25 per pixel in x and 0.5 per pixel in y: u = 0.25 x + 0.5 y on screen.
    xy = np.array([(0, 0), (8, 0), (8, 8), (0, 8)], dtype=np.float64)
    u = (0.25 * xy[:, 0] + 0.5 * xy[:, 1])[:, None]
    fragments = raster.rasterize(clip, {"u": u}, np.array([(0, 1, 2), (0, 2, 3)]), size)
    assert fragments.ddx["u"][:, 0] == pytest.approx(0.25)
    assert fragments.ddy["u"][:, 0] == pytest.approx(0.5)


def test_derivatives_of_a_curved_attribute_come_from_the_quads_first_row_and_column():
    size = (4, 4)
    # One triangle over the whole viewport with w from 1 to 2: u is curved on screen.
    clip = np.array([[-1.0, -1.0, 0.0, 1.0], [6.0, -2.0, 0.0, 2.0], [-2.0, 6.0, 0.0, 2.0]])
    u = np.array([[0.0], [1.0], [0.0]])
    fragments = raster.rasterize(clip, {"u": u}, np.array([(0, 1, 2)]), size)
    assert len(fragments) == 16
    at = {(x, y): value for x, y, value in zip(fragments.x, fragments.y,
                                               fragments.values["u"][:, 0], strict=True)}
    for x, y, dx in zip(fragments.x, fragments.y, fragments.ddx["u"][:, 0], strict=True):
        x0, y0 = x & ~1, y & ~1
        assert dx == pytest.approx(at[(x0 + 1, y0)] - at[(x0, y0)])
    assert len(set(np.round(fragments.ddx["u"][:, 0], 12))) > 1  # it does vary per quad


def test_near_plane_clipping_keeps_only_the_visible_part():
    size = (16, 16)
    # One vertex behind the camera (z < -w): the triangle is cut, not drawn through infinity.
    clip = np.array([[-0.5, -0.5, 0.0, 1.0], [0.5, -0.5, 0.0, 1.0], [0.0, 0.5, -3.0, 1.0]])
    fragments = raster.rasterize(clip, {"k": np.ones((3, 1))}, np.array([(0, 1, 2)]), size)
    # z + w is 1 at the base and -2 at the apex: the cut is a third of the way up each side,
    # at y_ndc = -0.5 + 1/3 = -1/6, i.e. window y = (1 - 1/6) * 8 = 6.67 (the apex would be 12).
    centres = fragments.y + 0.5
    assert 6.0 < centres.max() <= 8 * (1 - 1 / 6)
    assert fragments.depth.min() >= 0.0


def test_a_triangle_entirely_behind_the_near_plane_draws_nothing():
    clip = np.array([[-0.5, -0.5, -2.0, 1.0], [0.5, -0.5, -2.0, 1.0], [0.0, 0.5, -2.0, 1.0]])
    fragments = raster.rasterize(clip, {"k": np.ones((3, 1))}, np.array([(0, 1, 2)]), (8, 8))
    assert len(fragments) == 0


def test_snap_ambiguity_marks_the_pixels_that_could_change():
    size = (16, 16)
    # A vertex exactly halfway between two sub-pixel steps, with an edge near pixel centres.
    half_step = 0.5 / raster.SUBPIXEL
    clip = _ortho_clip([(2.5 + half_step, 2.5), (12.5, 2.5), (2.5, 12.5)], size)
    fragments = raster.rasterize(clip, {"k": np.zeros((3, 1))}, np.array([(0, 1, 2)]), size)
    assert len(fragments.tie_pixels[0]) > 0


def test_selected_fragments_take_each_varying_s_rows_as_one_by_one_would():
    """select on the rasteriser's side-by-side varyings (one take per plane) gives every
    field the per-varying selection gives, and the selection of a selection too."""
    from dataclasses import replace

    size = (24, 16)
    clip = _ortho_clip([(1.3, 0.7), (22.6, 2.1), (9.4, 15.2), (20.0, 14.0)], size)
    rng = np.random.default_rng(2)
    varyings = {"color": rng.random((4, 4)), "coord0": rng.random((4, 2)),
                "coord1": rng.random((4, 2))}
    fragments = raster.rasterize(clip, varyings, np.array([(0, 1, 2), (1, 3, 2)]), size,
                                 band=0.1)
    assert fragments.stacked is not None and len(fragments) > 100
    mask = rng.random(len(fragments)) < 0.7
    fast = fragments.select(mask)
    slow = replace(fragments, stacked=None).select(mask)
    for taken in (fast, fast.select([0, 3, 5])):
        one_by_one = slow if taken is fast else slow.select([0, 3, 5])
        for name in ("x", "y", "depth", "primitive", "ulps", "covered", "certain"):
            assert np.array_equal(getattr(taken, name), getattr(one_by_one, name)), name
        for name in ("values", "ddx", "ddy", "other_ddx", "other_ddy"):
            mine, theirs = getattr(taken, name), getattr(one_by_one, name)
            assert mine.keys() == theirs.keys() == varyings.keys()
            assert all(np.array_equal(mine[k], theirs[k]) for k in mine), name
