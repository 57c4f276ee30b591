"""Array views that cannot be copied raise MemoryError (or ValueError), never
crash. NumPy makes a stride-0 view of any shape without memory; the module
copies such views into contiguous arrays, and a copy that cannot fit in the
machine's memory is refused before anything is allocated (the shapes here are
10^13 elements and more, so the tests run in no time on any machine)."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import geodesc

GRAY = np.full((64, 64), 128, np.uint8)


def view(shape, dtype):
    """A shape-sized view of one element: no memory, but a huge copy."""
    return np.lib.stride_tricks.as_strided(np.zeros(1, dtype), shape=shape, strides=(0,) * len(shape))


def refused(call, *args, what):
    with pytest.raises(MemoryError, match=what) as info:
        call(*args)
    assert "\n" not in str(info.value) and "does not fit in memory" in str(info.value)


def test_images(extractor):
    image = view((10**7, 10**7), np.uint8)
    refused(extractor.extract, image, what="image")
    refused(extractor.describe, image, np.zeros((1, 4), np.float32), what="image")
    refused(extractor.extract, view((10**7, 10**7, 3), np.uint8), what="image")
    refused(geodesc.draw_matches, image, np.zeros((0, 4), np.float32), GRAY, np.zeros((0, 4), np.float32),
            np.zeros((0, 2), np.int64), what="image")


def test_sides_beyond_opencv(extractor):
    """OpenCV counts rows and columns in an int: longer sides are refused before any copy."""
    with pytest.raises(ValueError, match="more than OpenCV"):
        extractor.extract(view((3 * 10**9, 16), np.uint8))
    with pytest.raises(ValueError, match="more than OpenCV"):
        geodesc.match(view((3 * 10**9, 128), np.uint8), np.eye(4, 128, dtype=np.float32))
    with pytest.raises(ValueError, match="H x W x 3"):
        extractor.extract(view((16, 16, 2**32 + 3), np.uint8))


def test_keypoints(extractor):
    for dtype in (np.float32, np.float64):  # float64 rows need a copy in any case
        refused(extractor.describe, GRAY, view((10**13, 4), dtype), what="keypoints")
    refused(geodesc.draw_matches, GRAY, view((10**13, 4), np.float32), GRAY, np.zeros((0, 4), np.float32),
            np.zeros((0, 2), np.int64), what="keypoints")


def test_patches(extractor):
    for dtype in (np.uint8, np.float32):
        refused(extractor.describe_patches, view((10**11, 32, 32), dtype), what="patches")


def test_descriptors():
    d = np.eye(4, 128, dtype=np.float32)
    for dtype in (np.float32, np.uint8):
        huge = view((2 * 10**9, 10**5), dtype)
        refused(geodesc.match, huge, d, what="descriptors")
        refused(geodesc.match, d, huge, what="descriptors")


def test_matches_and_inliers():
    keypoints = np.array([[20, 20, 2, 0]], np.float32)
    refused(geodesc.draw_matches, GRAY, keypoints, GRAY, keypoints, view((10**13, 2), np.int64), what="matches")
    # Inliers are measured against the matches before they are converted.
    with pytest.raises(ValueError, match="one bool per match"):
        geodesc.draw_matches(GRAY, keypoints, GRAY, keypoints, np.zeros((1, 2), np.int64), view((10**13,), np.float64))


def test_views_that_fit_are_copied(extractor):
    """A broadcast view small enough to copy works as its copy does."""
    rows = np.random.default_rng(3).standard_normal((4, 128)).astype(np.float32)
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    broadcast = np.broadcast_to(rows[:1], (5, 128))
    matches, _ = geodesc.match(broadcast, rows)
    assert len(matches) == 1 and matches[0, 1] == 0
    for got, want in zip(geodesc.match(broadcast, rows), geodesc.match(np.ascontiguousarray(broadcast), rows)):
        np.testing.assert_array_equal(got, want)
    patches = np.broadcast_to(np.arange(32, dtype=np.uint8)[None, None, :], (3, 32, 32))
    np.testing.assert_array_equal(extractor.describe_patches(patches),
                                  extractor.describe_patches(np.ascontiguousarray(patches)))


def test_failed_copy_that_passes_the_size_check():
    """Where the copy fits the machine but NumPy cannot allocate it (here an
    address-space limit), NumPy's MemoryError comes through: the conversion
    never hands on a null array."""
    script = textwrap.dedent("""
        import resource
        import numpy as np
        import geodesc
        def view(shape, dtype):
            return np.lib.stride_tricks.as_strided(np.zeros(1, dtype), shape=shape, strides=(0,) * len(shape))
        extractor = geodesc.Extractor()  # made first: the limit is for the copies
        size = int(open("/proc/self/statm").read().split()[0]) * resource.getpagesize()
        resource.setrlimit(resource.RLIMIT_AS, (size + 2**30, resource.getrlimit(resource.RLIMIT_AS)[1]))
        calls = [
            lambda: geodesc.match(view((2**21, 1024), np.float32), np.eye(4, 1024, dtype=np.float32)),
            lambda: extractor.extract(view((2**16, 2**17), np.uint8)),
        ]
        for call in calls:
            try:
                call()
            except MemoryError as e:
                print("MemoryError", str(e).splitlines()[0][:80])
    """)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    run = subprocess.run([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=env, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.count("MemoryError") == 2, run.stdout + run.stderr[-2000:]
