#!/usr/bin/env bash
# One Slurm array task of sharded extraction: the images i with
# i % SLURM_ARRAY_TASK_COUNT == SLURM_ARRAY_TASK_ID of IMAGES, into FEATURES.
# Re-queued or re-run, a task keeps its valid feature files and redoes the rest.
#   sbatch --array=0-$((N-1)) scripts/slurm/extract.sbatch IMAGES FEATURES [geodesc extract flags...]
#SBATCH --job-name=geodesc-extract
#SBATCH --cpus-per-task=2
#SBATCH --requeue
set -euo pipefail
[ $# -ge 2 ] || { echo "usage: sbatch --array=0-(N-1) $0 IMAGES FEATURES [extract flags...]" >&2; exit 2; }
images=$1 features=$2
shift 2
exec "${GEODESC_BIN:-geodesc}" extract --images "$images" --out "$features" \
  --shard "${SLURM_ARRAY_TASK_ID:?not a Slurm array task}/${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}" \
  --threads "${SLURM_CPUS_PER_TASK:-0}" "$@"
