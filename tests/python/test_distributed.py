"""geodesc.distributed on a real Dask LocalCluster of 2 worker processes: the
sharded chain gives the database colmap_export writes in one process, and a
re-run after a lost feature file redoes only that image."""
import os
import sys

import cv2
import pytest

import geodesc

distributed = pytest.importorskip("dask.distributed", reason="Debian's python3-distributed is not installed")
import geodesc.distributed  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "support"))
from compare_colmap_databases import main as compare_databases  # noqa: E402

KEYPOINTS = 500
# Debian's dask 2022.12 on tornado 6.2 warns about its own event-loop set-up.
pytestmark = pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")


@pytest.fixture(scope="module")
def collection(pair, tmp_path_factory):
    """Five views: the graf pair and turned / scaled copies of it."""
    _, paths, _ = pair
    folder = tmp_path_factory.mktemp("collection")
    a, b = (cv2.imread(str(p), cv2.IMREAD_COLOR) for p in paths)
    views = {"v0.png": a, "v1.png": b, "v2.png": cv2.rotate(a, cv2.ROTATE_90_CLOCKWISE),
             "v3.png": cv2.resize(b, None, fx=0.8, fy=0.8), "v4.png": cv2.flip(a, 1)}
    for name, image in views.items():
        cv2.imwrite(str(folder / name), image)
    return folder


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as c:
        yield c


def test_sharded_chain_equals_colmap_export(collection, client, tmp_path):
    work = tmp_path / "work"
    summary = geodesc.distributed.colmap_database(client, str(collection), str(work), shards=3,
                                                  max_keypoints=KEYPOINTS)
    assert [r["assigned"] for r in summary["extract"]] == [2, 2, 1]
    assert sum(r["pairs_assigned"] for r in summary["match"]) == 10
    geodesc.colmap_export(str(tmp_path / "single.db"), str(collection), max_keypoints=KEYPOINTS)
    assert compare_databases(str(tmp_path / "single.db"), summary["database"]) == 0

    os.remove(work / "features" / "v3.png.gdf")
    again = geodesc.distributed.colmap_database(client, str(collection), str(work), shards=3,
                                                max_keypoints=KEYPOINTS)
    assert sum(r["kept"] for r in again["extract"]) == 4
    assert sum(r["extracted"] for r in again["extract"]) == 1
    assert compare_databases(str(tmp_path / "single.db"), again["database"]) == 0


def test_shard_functions_refuse_bad_shards(collection, tmp_path):
    with pytest.raises(ValueError, match="want K/N"):
        geodesc.extract_shard(str(collection), str(tmp_path), index=3, count=3)
    with pytest.raises(OSError, match="no such feature directory"):
        geodesc.match_pairs_shard(str(tmp_path / "none"), str(tmp_path / "m.gdmatches"))
