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
    # SIFT's frames: describe() takes the circles as (x, y, scale, orientation) rows.
    plain_extractor = geodesc.Extractor(max_keypoints=BUDGET, precision="fp32", frames="sift")  # bf16 rounds by batch
    plain = plain_extractor.extract(image)
    pooled = geodesc.Extractor(max_keypoints=BUDGET, precision="fp32", domain_pooling=3, frames="sift").extract(image)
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


def test_pooled_features_say_so_and_are_not_matched_against_plain_ones(pair, cli, tmp_path):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]), cv2.IMREAD_GRAYSCALE)
    plain = geodesc.Extractor(max_keypoints=BUDGET).extract(image)
    pooled = geodesc.Extractor(max_keypoints=BUDGET, domain_pooling=3, pooling_step=0.5).extract(image)
    assert (plain.pooling_windows, plain.pooling_step, plain.frames) == (1, 0.0, "ours-affnet")
    assert (pooled.pooling_windows, pooled.pooling_step) == (3, 0.5)
    # The setting survives a feature file, written by Python or by the CLI.
    pooled.save(str(tmp_path / "pooled.gdf"))
    assert geodesc.read_features(str(tmp_path / "pooled.gdf")).pooling_windows == 3
    cli("extract", paths[0], "--out", tmp_path, "--max-keypoints", BUDGET, "--domain-pooling", 5)
    written = geodesc.read_features(str(tmp_path / (paths[0].name + ".gdf")))
    assert (written.pooling_windows, written.pooling_step) == (5, 0.25)
    geodesc.match_features(pooled, pooled)
    with pytest.raises(ValueError, match="described differently"):
        geodesc.match_features(plain, pooled)
    with pytest.raises(ValueError, match="described differently"):
        geodesc.match(plain, pooled)
