"""Extractor: arrays, shapes and dtypes, describe() on given keypoints,
describe_patches(), and the GIL released while it runs."""
import threading

import cv2
import numpy as np

import geodesc
from conftest import KEYPOINTS


def test_features_arrays(features):
    f = features[0]
    keypoints, scores, descriptors = f
    assert keypoints.shape == (len(f), 4) and keypoints.dtype == np.float32
    assert scores.shape == (len(f),) and scores.dtype == np.float32
    assert descriptors.shape == (len(f), 128) and descriptors.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(descriptors, axis=1), 1, atol=1e-5)
    assert f.image_size == (400, 320) and f.descriptor == "geodesc" and len(f.model_id) == 16
    assert (keypoints[:, 2] > 0).all() and not keypoints.flags.writeable


def test_gray_and_bgr_input_agree(pair, extractor):
    _, paths, _ = pair
    bgr = cv2.imread(str(paths[0]), cv2.IMREAD_COLOR)
    gray = cv2.cvtColor(bgr, cv2.COLOR_BGR2GRAY)
    a, b = extractor.extract(bgr), extractor.extract(gray)
    np.testing.assert_array_equal(a.descriptors, b.descriptors)
    # A strided view (every other column) is accepted as well.
    assert len(extractor.extract(np.ascontiguousarray(gray)[:, ::2])) > 0


def test_describe_given_keypoints(pair, extractor, features):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]))
    # The default frames are affine (ours-affnet): the features themselves, or their
    # N x 2 x 2 frames as N x 6 rows, give back the same descriptors.
    f = features[0]
    assert f.frames == "ours-affnet" and f.affine_shape
    again = extractor.describe(image, f)
    np.testing.assert_array_equal(again.keypoints, f.keypoints)
    np.testing.assert_array_equal(again.descriptors, f.descriptors)
    # As N x 6 rows (x, y, a11, a12, a21, a22): the frames round through float32 rows.
    again = extractor.describe(image, np.hstack([f.keypoints[:, :2], f.affine.reshape(-1, 4)]))
    np.testing.assert_allclose(again.affine, f.affine, atol=1e-4)
    assert np.mean(np.sum(again.descriptors * f.descriptors, axis=1)) > 0.999
    # Circles (x, y, scale, orientation rows), with SIFT's frames.
    extractor = geodesc.Extractor(max_keypoints=KEYPOINTS, frames="sift")
    f = extractor.extract(image)
    again = extractor.describe(image, f.keypoints)
    np.testing.assert_array_equal(again.keypoints, f.keypoints)
    np.testing.assert_array_equal(again.descriptors, f.descriptors)
    # cv2.KeyPoint lists: size = 2 sigma, angle in degrees.
    from_cv = extractor.describe(image, f.to_cv_keypoints())
    np.testing.assert_allclose(from_cv.keypoints, f.keypoints, atol=1e-4)
    assert np.mean(np.sum(from_cv.descriptors * f.descriptors, axis=1)) > 0.999
    # Keypoints of another detector, as float64 rows.
    orb = cv2.ORB_create(100).detect(image)
    rows = np.array([[k.pt[0], k.pt[1], k.size / 2, np.deg2rad(k.angle)] for k in orb])
    assert extractor.describe(image, rows).descriptors.shape == (len(orb), 128)


def test_describe_patches_standardises():
    extractor = geodesc.Extractor()
    rng = np.random.default_rng(1)
    patches = rng.integers(0, 256, (5, 32, 32), dtype=np.uint8)
    d = extractor.describe_patches(patches, input_blur=False)
    assert d.shape == (5, 128) and d.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1, atol=1e-5)
    # Standardised first: brightness and contrast do not change a descriptor.
    np.testing.assert_allclose(extractor.describe_patches(patches.astype(np.float32) * 0.5 + 40, input_blur=False), d,
                               atol=1e-4)
    assert not np.allclose(d[0], d[1])


def test_describe_patches_input_blur():
    """Patches are blurred to the model's training blur by default, the same as
    blurring them by hand first and passing input_blur=False."""
    extractor = geodesc.Extractor()
    rng = np.random.default_rng(2)
    patches = rng.integers(0, 256, (4, 32, 32)).astype(np.float32)
    sigma = 32.0 / extractor.window_k  # the shipped model samples at level blur 1
    by_hand = np.stack([cv2.GaussianBlur(p, (0, 0), sigma, borderType=cv2.BORDER_REFLECT_101) for p in patches])
    blurred = extractor.describe_patches(patches, input_blur=True)
    np.testing.assert_array_equal(extractor.describe_patches(patches), blurred)
    as_cut = extractor.describe_patches(patches, input_blur=False)
    np.testing.assert_allclose(blurred, extractor.describe_patches(by_hand, input_blur=False), atol=1e-4)
    assert np.all(np.sum(blurred * as_cut, axis=1) < 0.95)
    assert extractor.describe_patches(np.zeros((0, 32, 32), np.uint8)).shape == (0, 128)


def test_quantize_is_the_float_descriptor_rounded(pair):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]), cv2.IMREAD_GRAYSCALE)
    f = geodesc.Extractor(max_keypoints=100).extract(image)
    q = geodesc.Extractor(max_keypoints=100, quantize=True).extract(image)
    assert q.descriptors.dtype == np.uint8 and q.quantized
    np.testing.assert_array_equal(q.descriptors, np.clip(np.floor(128 * f.descriptors + 128), 0, 255))


def test_extraction_releases_the_gil(pair, extractor):
    _, paths, _ = pair
    image = cv2.imread(str(paths[0]))
    done = threading.Event()
    ticks = 0

    def work():
        extractor.extract(image)
        done.set()

    thread = threading.Thread(target=work)
    thread.start()
    while not done.is_set():  # runs only while extraction has let go of the GIL
        ticks += 1
    thread.join()
    assert ticks > 1000
