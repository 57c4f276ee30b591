#!/usr/bin/env bash
# Paper Table 2 ablation: trains configs 2, 3 and 4 (configs/ablation-config*.json)
# with one equal budget on the same scenes as work/runs/geodesc. Config 5 is that
# run itself (configs/ablation-config5.json: E2 summed, models/l2net-geodesc-e2sum.gdm),
# read at the same step from its log; config 5b (E2 averaged) is the shipped model.
# Safe to re-run after an interruption: every run resumes from its checkpoint.
#   usage: scripts/train_ablation.sh [STEPS]   (default 1500)
#   env:   GEODESC_BIN (default build/geodesc), UNTIL (stop every run at this step for
#          now, default STEPS; the runs keep STEPS as their total), EXCLUDE (scene left out, default lund:
#          it was prepared after the shipped run began, so the runs stay comparable),
#          CONFIGS (default "2 3 4"; "5b" trains configs/ablation-config5b.json)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
steps=${1:-1500}
chunk=${CHUNK:-250}
until=${UNTIL:-$steps}
bin=${GEODESC_BIN:-$here/build/geodesc}
exclude=${EXCLUDE:-lund}
configs=${CONFIGS:-2 3 4}
data=()
for d in "$here"/work/scenes/*/dataset; do
  scene=$(basename "$(dirname "$d")")
  [ "$scene" = "$exclude" ] && continue
  [ -f "$d/index.bin" ] && data+=("$d")
done
[ ${#data[@]} -gt 0 ] || { echo "no prepared scenes: run scripts/prepare_training_data.sh" >&2; exit 1; }
# Round robin in chunks of one validation interval, so that an interrupted
# run still leaves all three runs at (nearly) the same step.
for ((stop = chunk; stop < until + chunk; stop += chunk)); do
  [ $stop -gt $until ] && stop=$until
  for n in $configs; do
    run=$here/work/runs/ablation-config$n
    echo "== config $n: to step $stop of $steps on ${#data[@]} scenes into $run"
    "$bin" train --data "${data[@]}" --out "$run" --config "$here/configs/ablation-config$n.json" \
      --steps "$steps" --stop-at "$stop" --resume
  done
done
# Each run's record (its resolved config and log) for the report's ablation table
# (scripts/run_benchmarks.sh reads docs/results/runs/): work/ may not survive.
for n in $configs; do
  record=$here/docs/results/runs/ablation-config$n
  mkdir -p "$record"
  cp "$here/work/runs/ablation-config$n/config.json" "$here/work/runs/ablation-config$n/log.csv" "$record/"
done
