"""A model's calibrated ratio (its card's matching_ratio) is what
match(), match_features() and colmap_export() use when ratio is None; DSP-SIFT
is a descriptor like the others."""
import json

import cv2
import numpy as np
import pytest

import geodesc

from conftest import KEYPOINTS


@pytest.fixture(scope="module")
def calibrated(pair, cli, tmp_path_factory):
    """A copy of the shipped model whose card holds the ratio calibrated on warps of the pair's images."""
    folder, _, _ = pair
    out = tmp_path_factory.mktemp("calibrated")
    cli("eval", "ratio", "--data", "", "--synthetic", folder, "--warps", 1, "--max-keypoints", 300,
        "--store-in", out / "cal.gdm", "--json", out / "r.json")
    return out / "cal.gdm", json.load(open(out / "r.json"))


def test_model_carries_its_ratio(calibrated):
    path, report = calibrated
    model = geodesc.Model(str(path))
    assert model.matching_ratio == pytest.approx(round(report["matching_ratio"], 3), abs=1e-6)
    assert model.card["matching_ratio_calibration"]["baseline"] == "sift"
    shipped = geodesc.Model()
    assert shipped.matching_ratio is None or 0 < shipped.matching_ratio < 1


def test_match_defaults_to_the_models_ratio(pair, calibrated):
    path, _ = calibrated
    _, paths, _ = pair
    ratio = geodesc.Model(str(path)).matching_ratio
    extractor = geodesc.Extractor(model=str(path), max_keypoints=KEYPOINTS)
    fa, fb = (extractor.extract(cv2.imread(str(p))) for p in paths)
    by_default = geodesc.match(fa, fb)
    explicit = geodesc.match(fa, fb, ratio=ratio)
    np.testing.assert_array_equal(by_default[0], explicit[0])
    r = geodesc.match_features(fa, fb, geometry="homography")
    np.testing.assert_array_equal(r["matches"], explicit[0])
    # Bare arrays carry no model: the fallback 0.89.
    arrays = geodesc.match(fa.descriptors, fb.descriptors)
    np.testing.assert_array_equal(arrays[0], geodesc.match(fa, fb, ratio=0.89)[0])


def test_dspsift_extractor(pair):
    _, paths, _ = pair
    extractor = geodesc.Extractor(descriptor="dspsift", max_keypoints=KEYPOINTS)
    f = extractor.extract(cv2.imread(str(paths[0])))
    assert f.descriptors.shape == (len(f.keypoints), 128)
    norms = np.linalg.norm(f.descriptors, axis=1)
    np.testing.assert_allclose(norms, 1.0, atol=1e-4)
    assert (f.descriptors >= 0).all()
