#!/usr/bin/env python3
"""The cost model of docs/PERFORMANCE.md ("Large collections"), from the
measurements of scripts/collection_benchmark.sh (docs/results/collection/):
wall time of extraction, pair selection, matching and the merge for 10k / 100k
/ 1M images on N machines of 2 cores, for exhaustive and retrieval:20 pairs.
Prints Markdown; nothing in it is typed by hand.
  usage: scripts/collection_cost_model.py [RESULTS_DIR]"""
import json
import pathlib
import sys

results = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "docs/results/collection")
workers = json.loads((results / "workers.json").read_text())
extract = json.loads((results / "extract-all.json").read_text())
match = json.loads((results / "match-all.json").read_text())

# Per item, on one 2-core machine running 2 shards of one core each.
t_image = workers["two_shards_1_thread_s"] / workers["images"]
t_pair = match["match_seconds_2_shards"] / match["pairs"]
t_merge = match["merge_seconds"] / match["images"]
# Retrieval: VLAD of every image, then one similarity row per image (n^2 dot products).
t_vlad_pairs = match["pairs_seconds"]
n0 = match["images"]
pairs_per_image = match["pairs"] / n0


def fmt(seconds):
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 172800:
        return f"{seconds / 3600:.1f} h"
    if seconds < 3 * 31557600:
        return f"{seconds / 86400:.0f} d"
    return f"{seconds / 31557600:,.0f} years"


print(f"Measured on {workers['cpu']} (2 cores), load before the subset run {workers['load_before']}:")
print(f"- extraction {t_image:.2f} s per image per machine (2 shards x 1 thread; 1 process x 2 threads: "
      f"{workers['one_process_2_threads_s'] / workers['images']:.2f} s), whole collection {extract['images']} "
      f"images in {fmt(extract['seconds'])};")
print(f"- matching {1000 * t_pair:.0f} ms per pair per machine ({match['pairs']} retrieval:20 pairs, "
      f"{pairs_per_image:.1f} per image);")
print(f"- retrieval pairs (VLAD + top k) {fmt(t_vlad_pairs)} for {n0} images; merge {1000 * t_merge:.0f} ms per image.")
print()
print("| images | machines | extraction | exhaustive pairs | matching, exhaustive | matching, retrieval:20 "
      "| retrieval pairs, VLAD part (one machine) | merge (one machine) |")
print("|---|---|---|---|---|---|---|---|")
for n in (10_000, 100_000, 1_000_000):
    exhaustive = n * (n - 1) / 2
    # The measured time is almost all reading features and aggregating VLAD (linear in n); the
    # n^2 similarity product is not measured apart, so it is left out (see the note below the table).
    t_retrieval = t_vlad_pairs * n / n0
    for machines in (1, 10, 100):
        print(f"| {n:,} | {machines} | {fmt(n * t_image / machines)} | {exhaustive:.2e} | "
              f"{fmt(exhaustive * t_pair / machines)} | {fmt(n * pairs_per_image * t_pair / machines)} | "
              f"{fmt(t_retrieval)} | {fmt(n * t_merge)} |")
