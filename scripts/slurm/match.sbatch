#!/usr/bin/env bash
# One Slurm array task of sharded matching: the pairs p with
# p % SLURM_ARRAY_TASK_COUNT == SLURM_ARRAY_TASK_ID of PAIRS (a scheme such as
# exhaustive or sequential:10, or a pairs file), into MATCHES/shard-K-of-N.gdmatches.
#   sbatch --array=0-$((N-1)) scripts/slurm/match.sbatch FEATURES PAIRS MATCHES [match-pairs flags...]
#SBATCH --job-name=geodesc-match
#SBATCH --cpus-per-task=2
#SBATCH --requeue
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: sbatch --array=0-(N-1) $0 FEATURES PAIRS MATCHES [match-pairs flags...]" >&2; exit 2; }
features=$1 pairs=$2 matches=$3
shift 3
k=${SLURM_ARRAY_TASK_ID:?not a Slurm array task} n=${SLURM_ARRAY_TASK_COUNT:?not a Slurm array task}
mkdir -p "$matches"
exec "${GEODESC_BIN:-geodesc}" match-pairs --features "$features" --pairs "$pairs" \
  --out "$matches/shard-$k-of-$n.gdmatches" --shard "$k/$n" --threads "${SLURM_CPUS_PER_TASK:-0}" "$@"
