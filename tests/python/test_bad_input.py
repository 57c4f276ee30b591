"""Bad input raises ValueError (OSError for files) with the library's
one-line message, never a crash."""
import numpy as np
import pytest

import geodesc


def raises(kind, call, *args, match=None, **kwargs):
    with pytest.raises(kind, match=match) as info:
        call(*args, **kwargs)
    message = str(info.value)
    assert message and "\n" not in message
    return message


GRAY = np.full((64, 64), 128, np.uint8)


@pytest.mark.parametrize("image, match", [
    (np.zeros((64, 64), np.float32), "uint8"),
    (np.zeros((64, 64, 2), np.uint8), "H x W"),
    (np.zeros((64,), np.uint8), "H x W"),
    (np.zeros((0, 0), np.uint8), "empty"),
    (np.zeros((8, 8), np.uint8), "at least 16"),
    ("graf1.png", "NumPy array"),
    (None, "NumPy array"),
])
def test_bad_images(extractor, image, match):
    raises(ValueError, extractor.extract, image, match=match)
    raises(ValueError, extractor.describe, image, np.zeros((1, 4), np.float32), match=match)


def test_bad_keypoints(extractor):
    raises(ValueError, extractor.describe, GRAY, np.zeros((3, 3), np.float32), match="N x 4")
    raises(ValueError, extractor.describe, GRAY, np.zeros((3, 4), np.int32), match="float")
    raises(ValueError, extractor.describe, GRAY, np.array([[10, 10, -1, 0]], np.float32), match="scale")
    raises(ValueError, extractor.describe, GRAY, np.array([[np.nan, 10, 2, 0]], np.float32), match="finite")
    raises(ValueError, extractor.describe, GRAY, [1, 2, 3], match="cv2.KeyPoint")


def test_bad_patches(extractor):
    raises(ValueError, extractor.describe_patches, np.zeros((2, 16, 16), np.uint8), match="32 x 32")
    raises(ValueError, extractor.describe_patches, np.zeros((2, 32, 32), np.int32), match="uint8 or float32")
    raises(ValueError, geodesc.Extractor(descriptor="sift").describe_patches, np.zeros((1, 32, 32), np.uint8),
           match="GeoDesc")


def test_bad_descriptors():
    d = np.eye(4, 128, dtype=np.float32)
    raises(ValueError, geodesc.match, d.astype(np.float64), d, match="float32 or uint8")
    raises(ValueError, geodesc.match, d[0], d, match="N x D")
    raises(ValueError, geodesc.match, d, d[:, :64], match="dimensions differ")
    raises(ValueError, geodesc.match, [1, 2], d, match="NumPy array")
    raises(ValueError, geodesc.match, d, d, ratio=float("nan"), match="ratio")
    raises(ValueError, geodesc.match, d, d, device="tpu")


def test_bad_options_and_files(tmp_path):
    raises(OSError, geodesc.Extractor, model=str(tmp_path / "missing.gdm"), match="missing.gdm")
    garbage = tmp_path / "garbage.gdm"
    garbage.write_bytes(b"not a model at all")
    raises(OSError, geodesc.Extractor, model=str(garbage), match="garbage.gdm")
    raises(OSError, geodesc.Model, str(tmp_path / "missing.gdm"), match="missing.gdm")
    raises(ValueError, geodesc.Extractor, device="tpu")
    raises(ValueError, geodesc.Extractor, precision="int4")
    raises(ValueError, geodesc.Extractor, descriptor="orb")
    raises(OSError, geodesc.read_features, str(tmp_path / "missing.gdf"), match="missing.gdf")
    raises(OSError, geodesc.read_homography, str(tmp_path / "missing.txt"))
    raises(OSError, geodesc.HlocFeatureWriter, str(tmp_path / "no" / "such" / "dir.h5"))
    raises(OSError, geodesc.colmap_export, str(tmp_path / "a.db"), str(tmp_path / "no-images"))


def test_bad_outputs(features, tmp_path):
    writer = geodesc.HlocFeatureWriter(str(tmp_path / "f.h5"))
    writer.add("a.png", features[0])
    raises(ValueError, writer.add, "a.png", features[0], match="a.png")
    writer.commit()
    raises(ValueError, writer.add, "b.png", features[0], match="committed")


def test_bad_drawing(features):
    image = np.zeros((320, 400, 3), np.uint8)
    f = features[0]
    raises(ValueError, geodesc.draw_matches, image, f, image, f, np.array([[0, 10**6]]), match="out of range")
    raises(ValueError, geodesc.draw_matches, image, f, image, f, np.array([[0, 1]]), np.array([True, False]),
           match="one bool per match")
    raises(ValueError, geodesc.draw_matches, image, f, image, f, np.array([0, 1]), match="M x 2")
    raises(ValueError, geodesc.draw_matches, image, f, image, f, np.array([[0.5, 1.0]]), match="integer")
    raises(ValueError, geodesc.draw_matches, image, f, image, f, np.zeros((0, 2), int), max_lines=-1,
           match="max_lines")
