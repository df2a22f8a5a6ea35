"""The shipped textures are exactly what their generators make (`make assets` regenerates)."""

import numpy as np
import pytest

from app.imaging.font import text_mask
from app.imaging.io import asset_image
from app.imaging.procedural import GENERATED


@pytest.mark.parametrize("name", sorted(GENERATED))
def test_shipped_texture_matches_its_generator(name):
    assert np.array_equal(asset_image(name), GENERATED[name]())


def test_checker_cell_zero_is_bottom_left_and_numbered():
    checker = GENERATED["checker"]()
    cell = checker.shape[0] // 8
    bottom_left = checker[-cell:, :cell, :3]
    top_right = checker[:cell, -cell:, :3]
    assert bottom_left[0, 0, 0] < top_right[0, 0, 0]  # red grows with u
    assert bottom_left[0, 0, 1] < top_right[0, 0, 1]  # green grows with v
    digit = text_mask("0", scale=2)
    assert len(np.unique(bottom_left.reshape(-1, 3), axis=0)) == 2 and digit.any()


def test_bricks_tile_seamlessly():
    """The wrap-around joint looks like any joint between two bricks inside the tile."""
    bricks = GENERATED["bricks"]().astype(int)[..., :3]
    across_u = np.abs(bricks[:, 0] - bricks[:, -1]).mean()
    joint_u = np.abs(bricks[:, 64] - bricks[:, 63]).mean()
    across_v = np.abs(bricks[0] - bricks[-1]).mean()
    joint_v = np.abs(bricks[32] - bricks[31]).mean()
    assert across_u < 1.5 * joint_u and across_v < 1.5 * joint_v
