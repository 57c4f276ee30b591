"""The ratio rule and non-finite descriptors, as the CLI has them: ratio None
is the descriptor's own ratio, False no ratio test, a number a threshold in
(0, 1); anything else, and descriptors holding NaN or infinity, raise
ValueError (OSError for a damaged file)."""
import numpy as np
import pytest

import geodesc


def descriptors(n, seed, noise=0.0, of=None):
    rng = np.random.default_rng(seed)
    d = rng.standard_normal((n, 128)).astype(np.float32)
    if of is not None:
        d = of + noise * d
    return (d / np.linalg.norm(d, axis=1, keepdims=True)).astype(np.float32)


A = descriptors(300, 1)
B = descriptors(300, 2, noise=0.15, of=A)  # noisy copies: the ratio test drops some


def message_of(kind, call, *args, **kwargs):
    with pytest.raises(kind) as info:
        call(*args, **kwargs)
    message = str(info.value)
    assert message and "\n" not in message
    return message


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_descriptors_are_refused(bad):
    assert len(geodesc.match(A, B)[0]) > 100
    a = A.copy()
    a[7, 0] = bad
    assert "descriptor 7 holds a non-finite value" in message_of(ValueError, geodesc.match, a, B)
    assert "non-finite" in message_of(ValueError, geodesc.match, B, a)


@pytest.mark.parametrize("bad", [0, 0.0, -1, -0.5, 1, 1.0, 1.5, float("nan"), float("inf")])
def test_ratio_outside_the_unit_interval_is_refused(bad):
    assert "(0, 1)" in message_of(ValueError, geodesc.match, A, B, ratio=bad)


def test_ratio_none_false_and_a_threshold():
    own = len(geodesc.match(A, B)[0])  # bare arrays: GeoDesc's fallback 0.89
    assert own == len(geodesc.match(A, B, ratio=0.89)[0])
    off = len(geodesc.match(A, B, ratio=False)[0])
    strict = len(geodesc.match(A, B, ratio=0.6)[0])
    assert strict < own < off
    assert "ratio=True" in message_of(ValueError, geodesc.match, A, B, ratio=True)
    with pytest.raises(TypeError):
        geodesc.match(A, B, ratio="0.8")


def test_feature_file_with_a_nan_descriptor_is_refused(tmp_path, features):
    path = tmp_path / "a.gdf"
    features[0].save(str(path))
    data = bytearray(path.read_bytes())
    n, dim, dtype = np.frombuffer(bytes(data[12:24]), np.uint32)
    assert dtype == 0
    offset = 128 + int(n) * 36 + 3 * int(dim) * 4  # 36-byte keypoints (version 2)
    data[offset:offset + 4] = np.float32(np.nan).tobytes()
    body = bytes(data[:-8])
    h = 0xcbf29ce484222325  # FNV-1a 64, as the file's checksum
    for byte in body:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    path.write_bytes(body + h.to_bytes(8, "little"))
    assert "descriptor 3 holds a non-finite value" in message_of(OSError, geodesc.read_features, str(path))


def test_match_features_and_shards_take_the_same_rule(tmp_path, features):
    assert "(0, 1)" in message_of(ValueError, geodesc.match_features, features[0], features[1], ratio=0)
    off = geodesc.match_features(features[0], features[1], ratio=False)
    own = geodesc.match_features(features[0], features[1])
    assert len(off["matches"]) > len(own["matches"])
    for i, f in enumerate(features):
        f.save(str(tmp_path / f"{i}.png.gdf"))
    assert "(0, 1)" in message_of(ValueError, geodesc.match_pairs_shard, str(tmp_path), str(tmp_path / "m.gdmatches"),
                                  ratio=-1)
    assert not (tmp_path / "m.gdmatches").exists()


def test_colmap_export_takes_the_same_rule(tmp_path):
    message = message_of(ValueError, geodesc.colmap_export, str(tmp_path / "db.db"), str(tmp_path), ratio=0)
    assert "(0, 1)" in message
    assert not (tmp_path / "db.db").exists()
