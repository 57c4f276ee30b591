"""geodesc.reconstruct: the CLI's `reconstruct` from Python, on the rendered
room-corner scene (tests/tools/make_synthetic_scene)."""
import os
import shutil
import subprocess

import pytest

import geodesc

pytestmark = pytest.mark.skipif(shutil.which("colmap") is None, reason="colmap is not installed")


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    tool = os.environ.get("GEODESC_SYNTHETIC_SCENE")
    if not tool:
        tool = os.path.join(os.path.dirname(__file__), "..", "..", "build", "tests", "make_synthetic_scene")
    assert os.access(tool, os.X_OK), f"no make_synthetic_scene at {tool} (set GEODESC_SYNTHETIC_SCENE)"
    folder = tmp_path_factory.mktemp("scene") / "images"
    subprocess.run([tool, str(folder), "5"], check=True, stdout=subprocess.DEVNULL)
    return folder


def test_reconstruct_defaults_and_paper_protocol(scene, tmp_path):
    r = geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift")
    assert r["registered_images"] == r["images"] == 5
    assert r["points"] > 500 and r["mean_reprojection_error"] < 1.0
    assert not r["model_dir"].endswith("refined")  # the defaults do not refine
    assert os.path.isfile(r["database"])
    with pytest.raises(OSError, match="exists already"):
        geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift")
    p = geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift", paper_protocol=True,
                            refine=True, overwrite=True)
    assert p["model_dir"].endswith("refined") and p["registered_images"] == 5


def test_reconstruct_bad_input(tmp_path):
    with pytest.raises(OSError, match="no such image directory"):
        geodesc.reconstruct(str(tmp_path / "none"), str(tmp_path / "out"))
    with pytest.raises(ValueError):
        geodesc.reconstruct(str(tmp_path), str(tmp_path / "out"), descriptor="nope")


def test_reconstruct_parity_with_the_cli(scene, tmp_path):
    # The CLI's options: one camera, a pairs scheme, COLMAP options as strings or a dict; model.png and
    # every model with its images, as the CLI's summary lists them.
    r = geodesc.reconstruct(str(scene), str(tmp_path / "out"), descriptor="sift", single_camera=True,
                            pairs="sequential:2", mapper_options={"Mapper.tri_min_angle": 1.5},
                            verification_options=["SiftMatching.max_error=4"])
    assert r["registered_images"] == 5 and r["picture"] == str(tmp_path / "out" / "model.png")
    assert os.path.getsize(r["picture"]) > 1000
    assert len(r["models"]) == 1 and r["models"][0]["images"] == sorted(os.listdir(scene))
    assert r["unregistered"] == [] and r["no_verified_partner"] == []
    assert any(line.startswith("model ") for line in r["summary"])
    with pytest.raises(ValueError, match="expected a Mapper"):
        geodesc.reconstruct(str(scene), str(tmp_path / "bad"), mapper_options=["SiftMatching.max_error=4"])
    with pytest.raises(ValueError, match="Section.name=value"):
        geodesc.reconstruct(str(scene), str(tmp_path / "bad"), mapper_options=["tri_min_angle"])


def test_reconstruct_one_photo_and_nothing_to_map(scene, tmp_path):
    one = tmp_path / "one"
    one.mkdir()
    first = sorted(os.listdir(scene))[0]
    shutil.copy(scene / first, one / first)
    with pytest.raises(OSError, match="need at least 2 images"):
        geodesc.reconstruct(str(one), str(tmp_path / "out1"), descriptor="sift")
    # A photo and random noise: nothing verifies, and the error carries the summary.
    import numpy as np
    import cv2
    image = cv2.imread(str(scene / first), cv2.IMREAD_GRAYSCALE)
    noise = np.random.default_rng(3).integers(0, 256, image.shape, dtype=np.uint8)
    cv2.imwrite(str(one / "noise.png"), noise)
    with pytest.raises(OSError, match="no model") as e:
        geodesc.reconstruct(str(one), str(tmp_path / "out2"), descriptor="sift")
    assert "no verified partner" in str(e.value) and "what to try" in str(e.value)
