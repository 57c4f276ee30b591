#!/usr/bin/env bash
# Submits the whole chain to Slurm: an extraction array, a matching array that
# starts when every extraction task has succeeded, and the merge + mapper job
# after that. Prints the three job ids. README, "Large collections".
#   usage: scripts/slurm/submit.sh IMAGES WORK [EXTRACT_SHARDS] [MATCH_SHARDS] [PAIRS]
#     WORK gets features/, matches/, database.db and sparse/ (SPARSE=0: no mapper).
#   env: GEODESC_BIN (default: geodesc on PATH), SBATCH_FLAGS (e.g. "--partition=cpu
#        --time=2:00:00"), EXTRACT_FLAGS / MATCH_FLAGS (passed to extract / match-pairs;
#        the chain feeds a reconstruction, so extract gets --frames sift, as colmap-export's
#        default, unless EXTRACT_FLAGS chooses the frames)
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: $0 IMAGES WORK [EXTRACT_SHARDS] [MATCH_SHARDS] [PAIRS]" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
images=$(cd "$1" && pwd) work=$2 n_extract=${3:-8} n_match=${4:-8} pairs=${5:-exhaustive}
mkdir -p "$work"
work=$(cd "$work" && pwd)
extract_flags=${EXTRACT_FLAGS:-}
case " $extract_flags " in
  *--frames*|*--upright*|*--affine-shape*) ;;
  *) extract_flags="--frames sift $extract_flags" ;;
esac
# shellcheck disable=SC2086  # the flag lists are words by design
{
  extract=$(sbatch --parsable ${SBATCH_FLAGS:-} --array=0-$((n_extract - 1)) --output="$work/extract-%a.log" \
    "$here/extract.sbatch" "$images" "$work/features" $extract_flags)
  match=$(sbatch --parsable ${SBATCH_FLAGS:-} --dependency=afterok:"$extract" --array=0-$((n_match - 1)) \
    --output="$work/match-%a.log" "$here/match.sbatch" "$work/features" "$pairs" "$work/matches" ${MATCH_FLAGS:-})
  merge=$(sbatch --parsable ${SBATCH_FLAGS:-} --dependency=afterok:"$match" --output="$work/merge.log" \
    "$here/merge.sbatch" "$images" "$work/features" "$work/matches" "$work/database.db" \
    "$([ "${SPARSE:-1}" = 0 ] || echo "$work/sparse")")
}
echo "extract $extract"
echo "match $match"
echo "merge $merge"
