#!/usr/bin/env bash
# The large-collection measurements (docs/PERFORMANCE.md, "Large
# collections"), on the whole of ../shared/data/train as one collection
# (symlinks <scene>__<file> in WORK/collection; no image is copied):
#   1. a subset (every 8th photo): 1 process on both cores against 2 shards of
#      one core each, timed in one run; the two outputs must be identical;
#   2. the whole collection in 2 shards (the features for 3-5);
#   3. VLAD codebooks: on the even-numbered scenes, scored on the odd ones (held
#      out), and the reverse; the shipped one on all training scenes;
#   4. retrieval recall against the co-visible pairs of the prepared scenes'
#      SfM models (work/scenes/<scene>/sparse/best, scripts/prepare_training_data.sh);
#   5. retrieval:20 pairs, matched in 2 shards and merged into one database.
# Writes docs/results/collection/*.{txt,json}; resumable (finished steps are kept).
#   usage: scripts/collection_benchmark.sh [WORK]     (default work/collection-benchmark)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
data=$here/../shared/data/train
work=${1:-$here/work/collection-benchmark}
out=docs/results/collection
mkdir -p "$work" "$out"
cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)
isa=$(grep -o 'avx[^ ]*' /proc/cpuinfo | sort -u | tr '\n' ' ')
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# The collection and its subset, as symlinks.
if [ ! -d "$work/collection" ]; then
  mkdir -p "$work/collection.tmp"
  for d in "$data"/*/images; do
    s=$(basename "$(dirname "$d")")
    for f in "$d"/*; do ln -s "$f" "$work/collection.tmp/${s}__$(basename "$f")"; done
  done
  mv "$work/collection.tmp" "$work/collection"
fi
if [ ! -d "$work/subset" ]; then
  mkdir -p "$work/subset.tmp"
  ls "$work/collection" | awk 'NR % 8 == 1' | while read -r f; do ln -s "$(readlink "$work/collection/$f")" "$work/subset.tmp/$f"; done
  mv "$work/subset.tmp" "$work/subset"
fi
n_all=$(ls "$work/collection" | wc -l) n_sub=$(ls "$work/subset" | wc -l)
echo "collection: $n_all photos of $(ls "$data" | wc -l) scenes; subset $n_sub"

# 1. One process on both cores against two shards of one core each, timed in
# one run; the two outputs must be identical.
load() { cut -d' ' -f1 /proc/loadavg; }
compare_workers() {  # compare_workers IMAGES N_IMAGES JSON
  local images=$1 n=$2 json=$3 one two t load0 identical=true f
  load0=$(load)
  rm -rf "$work/one" "$work/two"
  t=$(now); "$bin" extract --images "$images" --out "$work/one" --threads 2 >/dev/null; one=$(since "$t")
  t=$(now)
  "$bin" extract --images "$images" --out "$work/two" --shard 0/2 --threads 1 >/dev/null &
  "$bin" extract --images "$images" --out "$work/two" --shard 1/2 --threads 1 >/dev/null
  wait
  two=$(since "$t")
  for f in "$work"/one/*.gdf; do cmp -s "$f" "$work/two/$(basename "$f")" || identical=false; done
  printf '{"benchmark": "collection-workers", "cpu": "%s", "isa": "%s", "images": %s, "one_process_2_threads_s": %s, "two_shards_1_thread_s": %s, "identical_features": %s, "load_before": %s, "load_after": %s}\n' \
    "$cpu" "$isa" "$n" "$one" "$two" "$identical" "$load0" "$(load)" > "$json"
  rm -rf "$work/one" "$work/two"
}
# On the subset (SKIP_WORKERS=1: later, on a quiet machine); on the whole
# collection with WHOLE=1 (about 25 min of a quiet machine).
[ -n "${SKIP_WORKERS:-}" ] || [ -f "$out/workers.json" ] || compare_workers "$work/subset" "$n_sub" "$out/workers.json"
[ -f "$out/workers.json" ] && cat "$out/workers.json"
[ -z "${WHOLE:-}" ] || [ -f "$out/workers-whole.json" ] || compare_workers "$work/collection" "$n_all" "$out/workers-whole.json"
[ -f "$out/workers-whole.json" ] && cat "$out/workers-whole.json"

# 2. The whole collection in two shards.
if [ ! -f "$out/extract-all.json" ]; then
  load0=$(load)
  t=$(now)
  "$bin" extract --images "$work/collection" --out "$work/features" --shard 0/2 --threads 1 > "$work/extract-0.log" &
  "$bin" extract --images "$work/collection" --out "$work/features" --shard 1/2 --threads 1 > "$work/extract-1.log"
  wait
  s=$(since "$t")
  kp=$(cat "$work"/extract-*.log | grep -o '([0-9]* keypoints' | tr -dc '0-9\n' | awk '{s += $1} END {print s}')
  printf '{"benchmark": "collection-extract", "cpu": "%s", "images": %s, "shards": 2, "seconds": %s, "keypoints": %s, "load_before": %s, "load_after": %s}\n' \
    "$cpu" "$n_all" "$s" "${kp:-0}" "$load0" "$(load)" > "$out/extract-all.json"
fi
cat "$out/extract-all.json"

# 3-4. Codebooks and retrieval recall. Scenes with an SfM model are the ground truth.
scenes=() models=()
for d in "$data"/*/; do
  s=$(basename "$d")
  [ -f "$here/work/scenes/$s/sparse/best/images.bin" ] && { scenes+=("$s"); models+=("--scene" "$s=$here/work/scenes/$s/sparse/best"); }
done
echo "scene models: ${#scenes[@]}"
half_dirs() {  # half_dirs 0|1: the image folders of the even or odd scenes
  local i; for i in "${!scenes[@]}"; do [ $((i % 2)) = "$1" ] && echo "$data/${scenes[$i]}/images"; done
}
half_features() {  # the feature files of one half, as symlinks
  local dir=$work/features-half$1 i f
  [ -d "$dir" ] && { echo "$dir"; return; }
  mkdir -p "$dir.tmp"
  for i in "${!scenes[@]}"; do
    [ $((i % 2)) = "$1" ] || continue
    for f in "$work/features/${scenes[$i]}__"*.gdf; do ln -s "$f" "$dir.tmp/$(basename "$f")"; done
  done
  mv "$dir.tmp" "$dir"; echo "$dir"
}
for h in 0 1; do
  other=$((1 - h))
  [ -f "$work/codebook-half$h.gdv" ] || mapfile -t dirs < <(half_dirs "$h")
  [ -f "$work/codebook-half$h.gdv" ] || "$bin" train-codebook --images "${dirs[@]}" --every 3 --out "$work/codebook-half$h.gdv"
  if [ ! -f "$out/retrieval-trained-half$h-scored-half$other.json" ]; then
    feats=$(half_features "$other")
    sm=()
    for i in "${!scenes[@]}"; do [ $((i % 2)) = "$other" ] && sm+=("--scene" "${scenes[$i]}=$here/work/scenes/${scenes[$i]}/sparse/best"); done
    "$bin" eval retrieval --features "$feats" --codebook "$work/codebook-half$h.gdv" "${sm[@]}" \
      --json "$out/retrieval-trained-half$h-scored-half$other.json" | tee "$out/retrieval-trained-half$h-scored-half$other.txt"
  fi
done
codebook=models/geodesc-vlad64.gdv
if [ ! -f "$codebook" ]; then
  mapfile -t all_dirs < <(for s in "${scenes[@]}"; do echo "$data/$s/images"; done)
  "$bin" train-codebook --images "${all_dirs[@]}" --every 3 --out "$codebook"
fi
[ -f "$out/retrieval-all.json" ] || "$bin" eval retrieval --features "$work/features" --codebook "$codebook" \
  "${models[@]}" --json "$out/retrieval-all.json" | tee "$out/retrieval-all.txt"

# 5. Retrieval pairs, matched in two shards, merged.
if [ ! -f "$out/match-all.json" ]; then
  load0=$(load)
  t=$(now); "$bin" pairs --features "$work/features" --scheme retrieval:20 --codebook "$codebook" --out "$work/pairs.txt"
  ps=$(since "$t")
  rm -rf "$work/matches"; mkdir -p "$work/matches"
  t=$(now)
  "$bin" match-pairs --features "$work/features" --pairs "$work/pairs.txt" --out "$work/matches/shard-0.gdmatches" --shard 0/2 --threads 1 > "$work/match-0.log" &
  "$bin" match-pairs --features "$work/features" --pairs "$work/pairs.txt" --out "$work/matches/shard-1.gdmatches" --shard 1/2 --threads 1 > "$work/match-1.log"
  wait
  ms=$(since "$t")
  t=$(now)
  "$bin" colmap-merge --images "$work/collection" --features "$work/features" --matches "$work"/matches/*.gdmatches \
    --database "$work/collection.db" --overwrite > "$work/merge.log"
  gs=$(since "$t")
  np=$(wc -l < "$work/pairs.txt")
  printf '{"benchmark": "collection-match", "cpu": "%s", "images": %s, "pairs": %s, "pairs_seconds": %s, "match_seconds_2_shards": %s, "merge_seconds": %s, "merge": "%s", "load_before": %s, "load_after": %s}\n' \
    "$cpu" "$n_all" "$np" "$ps" "$ms" "$gs" "$(head -1 "$work/merge.log")" "$load0" "$(load)" > "$out/match-all.json"
fi
cat "$out/match-all.json"
