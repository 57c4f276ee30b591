#!/usr/bin/env bash
# docs/RESULTS.md from everything that feeds it: the benchmarks' JSON files
# (docs/results/), the training runs' records (the ablation table), the
# training study (scripts/study.sh) and the reconstruction study
# (scripts/reconstruction_study.sh), each where it exists, and
# docs/BEYOND_THE_PAPER.md. One place, so that
# every script that adds results regenerates the same whole report.
#   env: GEODESC_BIN (default build/geodesc)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
bin=${GEODESC_BIN:-$here/build/geodesc}
R=docs/results
# The ablation table reads the runs' records (config.json + log.csv) that docs/results/runs/
# keeps: the run folders themselves live in work/ and may be gone.
runs=()
for r in $R/runs/*/; do [ -f "$r/log.csv" ] && runs+=("${r%/}"); done
sections=()
[ -f $R/study/reference/config.json ] && sections+=(--study $R/study)
[ -f $R/reconstruction/rows.txt ] && sections+=(--reconstruction $R/reconstruction)
# The tables beyond the paper (view synthesis, compact descriptors, the model's ratio, DSP-SIFT):
# docs/BEYOND_THE_PAPER.md, made anew from its JSON files, then a section of RESULTS.md.
python3 scripts/beyond_the_paper_tables.py > docs/BEYOND_THE_PAPER.md.tmp && mv docs/BEYOND_THE_PAPER.md.tmp docs/BEYOND_THE_PAPER.md
sections+=(--append docs/BEYOND_THE_PAPER.md)
# The reconstruction path judged by ground truth (camera-accuracy study, sparse views, messy folder):
# docs/RECONSTRUCTION.md, made anew from its records, then a section of RESULTS.md.
python3 scripts/reconstruction_accuracy_report.py $R > docs/RECONSTRUCTION.md.tmp && mv docs/RECONSTRUCTION.md.tmp docs/RECONSTRUCTION.md
sections+=(--append docs/RECONSTRUCTION.md)
# The keypoint frame options (scripts/frames_benchmark.sh): docs/FRAMES.md, then a section of RESULTS.md.
python3 scripts/frames_report.py $R > docs/FRAMES.md.tmp && mv docs/FRAMES.md.tmp docs/FRAMES.md
sections+=(--append docs/FRAMES.md)
"$bin" eval report --results $R --out docs/RESULTS.md ${runs[@]+--runs "${runs[@]}"} ${sections[@]+"${sections[@]}"}
