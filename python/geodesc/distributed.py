"""The sharded pipeline on a Dask cluster: images -> COLMAP database.

Each step is one task per shard, run by whatever workers the client has
(a LocalCluster on one machine, or dask-scheduler / dask-worker processes on
many; README, "Large collections"). Workers must see the same paths (a
shared file system) and have geodesc importable. The result is the database
that ``geodesc colmap-export`` writes in one process for the same options:

    from dask.distributed import Client
    import geodesc.distributed
    client = Client("tcp://scheduler:8786")
    summary = geodesc.distributed.colmap_database(client, "photos/", "work/", shards=64)

Re-running after a failure redoes only the missing feature files (valid
ones are kept) and rewrites the match files, which are cheap next to
extraction.
"""
import os

import geodesc


# One task per worker thread, so each task uses one core (threads=1) unless told otherwise.
def _extract(images, features, index, count, options):
    return geodesc.extract_shard(images, features, index=index, count=count, **{"threads": 1, **options})


def _match(features, out, index, count, pairs, ratio, min_matches):
    return geodesc.match_pairs_shard(features, out, index=index, count=count, pairs=pairs, ratio=ratio,
                                     min_matches=min_matches, threads=1)


def extract(client, images, features, shards, **options):
    """Extracts every image of the folder `images` into `features` (one
    <name>.gdf per image) in `shards` tasks; `options` are extract_shard's
    (model, max_keypoints, descriptor, device, precision, frames, threads:
    default 1, one core per task). Returns the
    per-shard result dicts."""
    futures = [client.submit(_extract, images, features, k, shards, options, pure=False) for k in range(shards)]
    return client.gather(futures)


def match(client, features, matches_dir, shards, pairs="exhaustive", ratio=None, min_matches=15):
    """Matches the pairs (a scheme or a pairs file) in `shards` tasks, each
    writing matches_dir/shard-K-of-N.gdmatches. Returns (paths, results)."""
    os.makedirs(matches_dir, exist_ok=True)
    paths = [os.path.join(matches_dir, f"shard-{k}-of-{shards}.gdmatches") for k in range(shards)]
    futures = [client.submit(_match, features, p, k, shards, pairs, ratio, min_matches, pure=False)
               for k, p in enumerate(paths)]
    return paths, client.gather(futures)


def colmap_database(client, images, work, shards=None, pairs="exhaustive", ratio=None, min_matches=15,
                    single_camera=False, **options):
    """The whole chain: extraction and matching over the cluster, then the
    merge into work/database.db (on the client's machine). `shards` defaults
    to the number of worker threads. Returns a dict with each step's results.
    The features keep SIFT's frames unless `frames` is given, as colmap_export
    and `geodesc reconstruct` do (chosen by camera accuracy)."""
    if shards is None:
        shards = max(1, sum(client.nthreads().values()))
    options = {"frames": "sift", **options}
    features = os.path.join(work, "features")
    extracted = extract(client, images, features, shards, **options)
    match_files, matched = match(client, features, os.path.join(work, "matches"), shards, pairs, ratio,
                                 min_matches)
    database = os.path.join(work, "database.db")
    merged = geodesc.colmap_merge(database, images, features, match_files, single_camera=single_camera,
                                  min_matches=min_matches)
    return {"database": database, "extract": extracted, "match": matched, "merge": merged}
