#!/usr/bin/env bash
# Paired test of bf16 against fp32 training steps: copies a run's checkpoint
# twice, continues each copy for N steps (same batches: the sampler's rng is
# in the checkpoint), one in fp32 and one in bf16, and compares their logged
# losses step by step. Use it before trusting a long bf16 run.
#   usage: scripts/precision_ab.sh [N] [RUN_DIR]   (default 300 steps, work/runs/geodesc-fixed-hardnet)
#   env:   GEODESC_BIN, WORK (as scripts/train_shipped_model.sh), OUT (default work/precision-ab)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
n=${1:-300}
run=${2:-$here/work/runs/geodesc-fixed-hardnet}
out=${OUT:-$here/work/precision-ab}
[ -f "$run/checkpoint.pt" ] || { echo "$run: no checkpoint" >&2; exit 1; }
bin=${GEODESC_BIN:-$here/build/geodesc}
start=$("$bin" info "$run/last.gdm" --get /steps)
for p in fp32 bf16; do
  if [ ! -f "$out/$p/checkpoint.pt" ]; then
    rm -rf "$out/$p"; mkdir -p "$out/$p"
    cp "$run/checkpoint.pt" "$run/config.json" "$run/log.csv" "$run/last.gdm" "$out/$p/"
  fi
  GEODESC_BIN=$bin PRECISION=$p "$here/scripts/train_shipped_model.sh" "$out/$p" --stop-at $((start + n))
done
# Paired comparison of the steps after `start` (same batch at each step).
join -t, <(awk -F, -v s="$start" 'NR > 1 && $1 > s {print $1 "," $2}' "$out/fp32/log.csv" | sort -t, -k1,1) \
         <(awk -F, -v s="$start" 'NR > 1 && $1 > s {print $1 "," $2}' "$out/bf16/log.csv" | sort -t, -k1,1) |
  awk -F, '{f += $2; b += $3; if ($3 > $2) w++; k++}
           END {if (!k) {print "no steps to compare"; exit 1}
                printf "steps %d: mean loss fp32 %.6f, bf16 %.6f (bf16 / fp32 %.3f); bf16 higher on %d of %d steps\n",
                       k, f / k, b / k, b / f, w, k}'
