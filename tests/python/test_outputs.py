"""Files from Python as the CLI writes them: hloc's features.h5 (read back
with h5py), .gdf feature files, a COLMAP database."""
import sqlite3

import h5py
import numpy as np
import pytest

import geodesc


def test_hloc_features_round_trip(features, tmp_path):
    path = tmp_path / "features.h5"
    with geodesc.HlocFeatureWriter(str(path)) as out:
        out.add("graf1.png", features[0])
        out.add("sub/graf3.png", features[1])
    with h5py.File(path, "r") as h5:
        for name, f in (("graf1.png", features[0]), ("sub/graf3.png", features[1])):
            g = h5[name]
            np.testing.assert_array_equal(g["keypoints"][()], f.keypoints[:, :2])
            np.testing.assert_array_equal(g["descriptors"][()], f.descriptors.T)
            np.testing.assert_array_equal(g["scores"][()], f.scores)
            np.testing.assert_array_equal(g["scales"][()], f.keypoints[:, 2])
            np.testing.assert_array_equal(g["oris"][()], f.keypoints[:, 3])
            np.testing.assert_array_equal(g["image_size"][()], f.image_size)


def test_hloc_file_is_the_cli_file(pair, cli_outputs, features, tmp_path):
    _, paths, _ = pair
    with geodesc.HlocFeatureWriter(str(tmp_path / "py.h5")) as out:
        for p, f in zip(paths, features):
            out.add(p.name, f)
    with h5py.File(cli_outputs / "features.h5", "r") as a, h5py.File(tmp_path / "py.h5", "r") as b:
        assert sorted(a.keys()) == sorted(b.keys())
        for name in a:
            for key in a[name]:
                np.testing.assert_array_equal(a[name][key][()], b[name][key][()])


def test_failed_hloc_write_leaves_no_file(features, tmp_path):
    path = tmp_path / "features.h5"
    with pytest.raises(RuntimeError):
        with geodesc.HlocFeatureWriter(str(path)) as out:
            out.add("a.png", features[0])
            raise RuntimeError("interrupted")
    assert not path.exists()


def test_gdf_round_trip(features, tmp_path):
    path = str(tmp_path / "a.gdf")
    features[0].save(path)
    back = geodesc.read_features(path)
    np.testing.assert_array_equal(back.keypoints, features[0].keypoints)
    np.testing.assert_array_equal(back.descriptors, features[0].descriptors)
    assert back.model_id == features[0].model_id


def test_colmap_export(pair, tmp_path):
    folder, _, _ = pair
    db = tmp_path / "scene.db"
    summary = geodesc.colmap_export(str(db), str(folder), max_keypoints=300)
    assert summary["images"] == ["graf1.png", "graf3.png"] and summary["pairs_written"] == 1
    con = sqlite3.connect(db)
    assert [r[0] for r in con.execute("SELECT name FROM images ORDER BY image_id")] == summary["images"]
    assert [r[0] for r in con.execute("SELECT cols FROM keypoints")] == [6, 6]  # COLMAP's affine frames
    assert [r[0] for r in con.execute("SELECT cols FROM descriptors")] == [128, 128]
    (rows,), = con.execute("SELECT rows FROM matches")
    assert rows == summary["matches"] > 15
