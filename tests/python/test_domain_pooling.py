"""Extractor(domain_pooling=N): the same keypoints, each descriptor the
renormalised mean over N window sizes, as `geodesc extract --domain-pooling N`
writes them."""
import cv2
import numpy as np
import pytest

import geodesc
from conftest import read_gdf

BUDGET = 300


def test_pooling_keeps_keypoints_and_is_the_mean_over_sizes(pair):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]), cv2.IMREAD_GRAYSCALE)
    plain_extractor = geodesc.Extractor(max_keypoints=BUDGET, precision="fp32")  # bf16 rounds by batch
    plain = plain_extractor.extract(image)
    pooled = geodesc.Extractor(max_keypoints=BUDGET, precision="fp32", domain_pooling=3).extract(image)
    np.testing.assert_array_equal(pooled.keypoints, plain.keypoints)
    total = 0
    for f in (2 ** -0.25, 1.0, 2 ** 0.25):  # the default step
        k = plain.keypoints.copy()
        k[:, 2] *= f
        total = total + plain_extractor.describe(image, k).descriptors
    expected = total / np.linalg.norm(total, axis=1, keepdims=True)
    np.testing.assert_allclose(pooled.descriptors, expected, atol=1e-4)
    assert np.abs(pooled.descriptors - plain.descriptors).max(axis=1).mean() > 1e-3


def test_pooling_is_the_cli_extract(pair, cli, tmp_path):
    _, paths, _ = pair
    cli("extract", paths[0], "--out", tmp_path, "--max-keypoints", BUDGET, "--domain-pooling", 3)
    f = geodesc.Extractor(max_keypoints=BUDGET, domain_pooling=3).extract(cv2.imread(str(paths[0])))
    keypoints, _, descriptors = read_gdf(tmp_path / (paths[0].name + ".gdf"))
    np.testing.assert_array_equal(f.keypoints, keypoints)
    np.testing.assert_array_equal(f.descriptors, descriptors)


def test_pooling_needs_a_patch_descriptor_and_a_range():
    with pytest.raises(ValueError, match="patch descriptor"):
        geodesc.Extractor(descriptor="sift", domain_pooling=3)
    with pytest.raises(ValueError, match=r"\[1, 9\]"):
        geodesc.Extractor(domain_pooling=0)
    with pytest.raises(ValueError, match="--pooling-step"):
        geodesc.Extractor(domain_pooling=3, pooling_step=0)
