"""Extractor(affine_shape=True): the same keypoints, with patches cut on their
affine-adapted ellipses, as `geodesc extract --affine-shape` writes them."""
import cv2
import numpy as np
import pytest

import geodesc
from conftest import read_gdf

BUDGET = 300


def test_affine_shapes_keep_positions_and_change_patches(pair):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]), cv2.IMREAD_GRAYSCALE)
    plain = geodesc.Extractor(max_keypoints=BUDGET, frames="sift").extract(image)
    affine = geodesc.Extractor(max_keypoints=BUDGET, affine_shape=True).extract(image)
    assert len(affine) == len(plain)
    np.testing.assert_array_equal(affine.keypoints[:, :3], plain.keypoints[:, :3])  # x, y, scale
    np.testing.assert_allclose(np.linalg.norm(affine.descriptors, axis=1), 1, atol=1e-5)
    # Adapted keypoints get their orientation re-measured in the normalised frame.
    changed = np.abs(affine.descriptors - plain.descriptors).max(axis=1) > 1e-3
    assert changed.mean() > 0.3


def test_affine_shape_is_the_cli_extract(pair, cli, tmp_path):
    _, paths, _ = pair
    cli("extract", paths[0], "--out", tmp_path, "--max-keypoints", BUDGET, "--affine-shape")
    f = geodesc.Extractor(max_keypoints=BUDGET, affine_shape=True).extract(cv2.imread(str(paths[0])))
    keypoints, _, descriptors = read_gdf(tmp_path / (paths[0].name + ".gdf"))
    np.testing.assert_array_equal(f.keypoints, keypoints)
    np.testing.assert_array_equal(f.descriptors, descriptors)


def test_affine_shape_needs_a_patch_descriptor():
    with pytest.raises(ValueError, match="patch descriptor"):
        geodesc.Extractor(descriptor="sift", affine_shape=True)
