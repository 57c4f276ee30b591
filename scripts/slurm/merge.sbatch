#!/usr/bin/env bash
# The last job of the chain: every shard's matches into one COLMAP database
# (written whole or not at all), then COLMAP's verification and mapper.
#   sbatch scripts/slurm/merge.sbatch IMAGES FEATURES MATCHES DATABASE [SPARSE_DIR]
#SBATCH --job-name=geodesc-merge
#SBATCH --cpus-per-task=2
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: sbatch $0 IMAGES FEATURES MATCHES DATABASE [SPARSE_DIR]" >&2; exit 2; }
images=$1 features=$2 matches=$3 database=$4 sparse=${5:-}
shopt -s nullglob
files=("$matches"/shard-*.gdmatches)
[ ${#files[@]} -gt 0 ] || { echo "no shard match files in $matches" >&2; exit 1; }
exec "${GEODESC_BIN:-geodesc}" colmap-merge --images "$images" --features "$features" --matches "${files[@]}" \
  --database "$database" --overwrite ${sparse:+--reconstruct "$sparse"}
