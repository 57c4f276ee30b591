"""Extractor(view_synthesis=True): the plain features first, then the synthetic
views' keypoints, as `geodesc extract --view-synthesis` writes them."""
import cv2
import numpy as np
import pytest

import geodesc
from conftest import read_gdf

BUDGET, PER_VIEW = 200, 100  # small: the views multiply the work by about 9


def test_views_add_keypoints_after_the_plain_ones(pair):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]), cv2.IMREAD_GRAYSCALE)
    plain = geodesc.Extractor(max_keypoints=BUDGET).extract(image)
    views = geodesc.Extractor(max_keypoints=BUDGET, view_synthesis=True, view_keypoints=PER_VIEW).extract(image)
    n = len(plain)
    assert len(views) > n + 300
    np.testing.assert_array_equal(views.keypoints[:n], plain.keypoints)
    np.testing.assert_array_equal(views.descriptors[:n], plain.descriptors)
    np.testing.assert_allclose(np.linalg.norm(views.descriptors, axis=1), 1, atol=1e-5)
    h, w = image.shape
    added = views.keypoints[n:]
    assert (added[:, 0] >= 0).all() and (added[:, 0] <= w - 1).all() and (added[:, 1] <= h - 1).all()


def test_view_synthesis_is_the_cli_extract(pair, cli, tmp_path):
    folder, paths, _ = pair
    cli("extract", paths[0], "--out", tmp_path, "--max-keypoints", BUDGET, "--view-synthesis", "--vs-keypoints", PER_VIEW)
    f = geodesc.Extractor(max_keypoints=BUDGET, view_synthesis=True, view_keypoints=PER_VIEW).extract(
        cv2.imread(str(paths[0])))
    keypoints, _, descriptors = read_gdf(tmp_path / (paths[0].name + ".gdf"))
    np.testing.assert_array_equal(f.keypoints, keypoints)
    np.testing.assert_array_equal(f.descriptors, descriptors)


def test_bad_view_budget_is_a_value_error():
    with pytest.raises(ValueError, match="at least 16 keypoints per view"):
        geodesc.Extractor(view_synthesis=True, view_keypoints=4)
