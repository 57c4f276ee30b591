#!/usr/bin/env bash
# Runs the whole test suite (unit and end-to-end) of an existing build, then
# the reliability checks of docs/RELIABILITY.md that are cheap enough for CI:
# the fuzz targets replaying their corpora (no fuzzing), a short kill test,
# and every unit test binary under ASan + UBSan (GEODESC_SANITIZER_TESTS=core: only
# the LibTorch-free stages, 0: none).
# GEODESC_QUICK=1 runs only the ctest suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
[ -x build/geodesc ] || { echo "no build: run scripts/setup.sh first" >&2; exit 1; }
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j2 --timeout 900
[ "${GEODESC_QUICK:-0}" = 1 ] && exit 0
step() { echo "== $1"; SECONDS=0; }
done_step() { echo "== $1: ${SECONDS}s"; }
step "fuzz targets: build, seed corpora, replay"
bash scripts/fuzz.sh build >/dev/null
bash scripts/fuzz.sh seeds
bash scripts/fuzz.sh replay
done_step "fuzz replay"
step "kill tests (2 kills per command)"
bash scripts/kill_tests.sh 2
done_step "kill tests"
# On by default since session 4, when they found an undefined shift; every stage
# since session 6 (docs/RELIABILITY.md section 4 gives the cost).
case "${GEODESC_SANITIZER_TESTS:-all}" in
  0) ;;
  core) step "core unit tests under ASan + UBSan"; bash scripts/sanitize.sh; done_step "sanitizer tests" ;;
  *) step "all unit tests under ASan + UBSan"; bash scripts/sanitize.sh all; done_step "sanitizer tests" ;;
esac
