"""Fixtures of the Python module's tests: small copies of the graf pair that
Debian's opencv-doc ships (the CLI reads the same files), the CLI of the same
build (GEODESC_CLI, set by ctest) and one shared extractor."""
import os
import subprocess

import cv2
import numpy as np
import pytest

import geodesc

DATA = "/usr/share/doc/opencv-doc/examples/data"
KEYPOINTS = 600  # small images and budgets: the suite runs in CI


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("GEODESC_CLI")
    if not path:
        path = os.path.join(os.path.dirname(__file__), "..", "..", "build", "geodesc")
    assert os.access(path, os.X_OK), f"no geodesc CLI at {path} (set GEODESC_CLI)"

    def run(*args):
        return subprocess.run([path, *map(str, args)], check=True, stdout=subprocess.PIPE, text=True).stdout

    return run


@pytest.fixture(scope="session")
def pair(tmp_path_factory):
    """graf1 and graf3 at half size (colour PNGs) in one folder, and H 1->3 scaled to them."""
    folder = tmp_path_factory.mktemp("graf")
    paths = []
    for name in ("graf1.png", "graf3.png"):
        image = cv2.imread(os.path.join(DATA, name), cv2.IMREAD_COLOR)
        assert image is not None, f"{DATA}/{name} missing (Debian package opencv-doc)"
        half = cv2.resize(image, (image.shape[1] // 2, image.shape[0] // 2), interpolation=cv2.INTER_AREA)
        path = folder / name
        cv2.imwrite(str(path), half)
        paths.append(path)
    scale = np.diag([0.5, 0.5, 1.0])
    homography = scale @ geodesc.read_homography(os.path.join(DATA, "H1to3p.xml")) @ np.linalg.inv(scale)
    return folder, paths, homography


@pytest.fixture(scope="session")
def cli_outputs(pair, cli, tmp_path_factory):
    """What the CLI writes for the pair, made once (each run loads LibTorch and
    the model): .gdf files and features.h5 (extract), the JSON and both pictures (match)."""
    folder, paths, _ = pair
    out = tmp_path_factory.mktemp("cli")
    cli("extract", "--images", folder, "--out", out, "--hloc", out / "features.h5", "--max-keypoints", KEYPOINTS)
    common = [*paths, "--max-keypoints", KEYPOINTS, "--geometry", "homography"]
    cli("match", *common, "--json", out / "m.json", "--viz", out / "viz.png", "--viz-lines", 40)
    cli("match", *common, "--viz", out / "viz-all.png", "--viz-all")
    return out


@pytest.fixture(scope="session")
def extractor():
    return geodesc.Extractor(max_keypoints=KEYPOINTS)


@pytest.fixture(scope="session")
def features(pair, extractor):
    """Python features of both images, from images read as OpenCV-Python reads them."""
    _, paths, _ = pair
    return [extractor.extract(cv2.imread(str(p), cv2.IMREAD_UNCHANGED)) for p in paths]


def read_gdf(path):
    """A .gdf feature file read with NumPy alone (docs/FILE_FORMATS.md): keypoints (x, y, scale, orientation),
    responses, descriptors."""
    raw = open(path, "rb").read()
    version, n, d, dtype = (int(v) for v in np.frombuffer(raw, np.uint32, 4, 8))
    width = 9 if version >= 2 else 6  # 4-byte fields per keypoint (version 1: without the affine shape)
    rows = np.frombuffer(raw, np.float32, n * width, 128).reshape(n, width)
    desc = np.frombuffer(raw, np.uint8 if dtype else np.float32, n * d, 128 + 4 * width * n).reshape(n, d)
    return rows[:, :4], rows[:, 4], desc
