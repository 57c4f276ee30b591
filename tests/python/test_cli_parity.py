"""The Python module gives exactly the CLI's results on the same image files:
keypoints, descriptors, matches and the match picture."""
import json

import cv2
import numpy as np

import geodesc
from conftest import KEYPOINTS, read_gdf


def test_extract_is_the_cli_extract(pair, cli_outputs, features):
    _, paths, _ = pair
    for path, f in zip(paths, features):
        keypoints, scores, descriptors = read_gdf(cli_outputs / (path.name + ".gdf"))
        assert len(f) > 200
        np.testing.assert_array_equal(f.keypoints, keypoints)
        np.testing.assert_array_equal(f.scores, scores)
        np.testing.assert_array_equal(f.descriptors, descriptors)


def test_quantized_extract_is_the_cli_extract(pair, cli, tmp_path):
    folder, paths, _ = pair
    cli("extract", "--images", folder, "--out", tmp_path, "--max-keypoints", 200, "--quantize")
    f = geodesc.Extractor(max_keypoints=200, quantize=True).extract(cv2.imread(str(paths[0])))
    assert f.descriptors.dtype == np.uint8
    np.testing.assert_array_equal(f.descriptors, read_gdf(tmp_path / (paths[0].name + ".gdf"))[2])


def test_match_is_the_cli_match(cli_outputs, features):
    expected = np.array(json.load(open(cli_outputs / "m.json"))["matches"], dtype=np.float64)  # rows: a, b, distance, inlier
    result = geodesc.match_features(*features, geometry="homography")
    assert len(result["matches"]) > 100
    np.testing.assert_array_equal(result["matches"], expected[:, :2].astype(np.int64))
    np.testing.assert_allclose(result["distances"], expected[:, 2], rtol=1e-5)
    np.testing.assert_array_equal(result["inliers"], expected[:, 3] != 0)
    # The bare matcher gives the same putative matches at the model's ratio (bare arrays carry
    # no model, so it is passed; the CLI used the shipped model's, or 0.89 without one).
    ratio = geodesc.Model().matching_ratio or 0.89
    matches, distances = geodesc.match(features[0].descriptors, features[1].descriptors, ratio=ratio)
    np.testing.assert_array_equal(matches, result["matches"])
    np.testing.assert_array_equal(distances, result["distances"])


def test_picture_is_the_cli_picture(pair, cli_outputs, features):
    _, paths, _ = pair
    result = geodesc.match_features(*features, geometry="homography")
    images = [cv2.imread(str(p)) for p in paths]
    caption = f"geodesc: {int(result['inliers'].sum())} inliers / {len(result['matches'])} putative"
    assert result["inliers"].sum() > 40  # the subset is a subset
    for name, kwargs in (("viz.png", {"max_lines": 40}), ("viz-all.png", {"all_matches": True})):
        drawn = geodesc.draw_matches(images[0], features[0], images[1], features[1], result["matches"],
                                     result["inliers"], caption=caption, **kwargs)
        np.testing.assert_array_equal(drawn, cv2.imread(str(cli_outputs / name)))
