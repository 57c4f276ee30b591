#!/usr/bin/env bash
# Fuzzing the readers of outside data (fuzz/, docs/RELIABILITY.md).
#
#   scripts/fuzz.sh build            build the libFuzzer targets (clang) into build-fuzz/
#   scripts/fuzz.sh seeds            write the seed corpora with our own writers
#   scripts/fuzz.sh replay           run every target once over its corpus, no fuzzing (CI)
#   scripts/fuzz.sh run SECONDS [T]  fuzz each target (or only T) for SECONDS, one at a time;
#                                    RUNS=N stops a target earlier, after N executions
#
# Corpora: fuzz/corpus/<target>/ (generated seeds) plus fuzz/regressions/<target>/
# (committed inputs that once crashed). Fuzzing writes new inputs to
# build-fuzz/corpus/<target>/ and crashes to build-fuzz/findings/<target>/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
build=build-fuzz
targets=(model_file feature_file scene_index patch_file sparse_binary sparse_text colmap_database homography image_decode hpatches
         torch_state_dict match_file vlad_codebook)
# Our own allocations are bounded by the input size; 2 GB catches runaways.
common=(-rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=20)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

do_build() {
  CC=clang CXX=clang++ cmake -S fuzz -B "$build" -G Ninja -DGEODESC_FUZZ=ON >/dev/null
  cmake --build "$build" -j"$(nproc)"
}

do_seeds() {
  [ -x "$build/make_seed_corpora" ] || do_build
  rm -rf fuzz/corpus
  "$build/make_seed_corpora" fuzz/corpus
}

corpora_of() {  # the directories that hold target $1's inputs
  local dirs=(fuzz/corpus/$1)
  [ -d fuzz/regressions/$1 ] && dirs+=(fuzz/regressions/$1)
  [ -d "$build/corpus/$1" ] && [ -n "${WITH_FOUND:-}" ] && dirs+=("$build/corpus/$1")
  echo "${dirs[@]}"
}

do_replay() {
  [ -d fuzz/corpus ] || do_seeds
  local failed=0
  for t in "${targets[@]}"; do
    local n
    n=$(find $(corpora_of "$t") -type f | wc -l)
    if "$build/fuzz_$t" "${common[@]}" -runs=0 $(corpora_of "$t") >"$build/replay_$t.log" 2>&1; then
      echo "replay $t: $n inputs ok"
    else
      echo "replay $t: FAILED (see $build/replay_$t.log)"; tail -20 "$build/replay_$t.log"; failed=1
    fi
  done
  return $failed
}

do_run() {
  local seconds=$1; shift
  local only=("$@")
  [ ${#only[@]} -gt 0 ] || only=("${targets[@]}")
  [ -d fuzz/corpus ] || do_seeds
  for t in "${only[@]}"; do
    mkdir -p "$build/corpus/$t" "$build/findings/$t"
    local log="$build/fuzz_$t.log" extra=()
    # The full-size model seed (2.6 MB) is replayed, but mutating it is slow.
    [ "$t" = model_file ] && extra=(-max_len=65536)
    [ -n "${RUNS:-}" ] && extra+=(-runs="$RUNS")
    echo "fuzzing $t for ${seconds}s (log $log)"
    nice -n 10 "$build/fuzz_$t" "${common[@]}" "${extra[@]}" -max_total_time="$seconds" -print_final_stats=1 \
      -artifact_prefix="$build/findings/$t/" "$build/corpus/$t" $(corpora_of "$t") >"$log" 2>&1 || true
    local execs
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
    echo "  $t: $execs executions, $(ls "$build/findings/$t" | wc -l) findings, corpus $(ls "$build/corpus/$t" | wc -l)"
  done
}

case "${1:-}" in
  build) do_build ;;
  seeds) do_seeds ;;
  replay) do_replay ;;
  run) shift; do_run "${1:?seconds}" "${@:2}" ;;
  *) sed -n 2,12p "$0"; exit 2 ;;
esac
