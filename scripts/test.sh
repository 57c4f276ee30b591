#!/usr/bin/env bash
# Runs the whole test suite (unit and end-to-end) of an existing build, then
# the reliability checks of docs/RELIABILITY.md that are cheap enough for CI:
# the CPU-dispatching code on an emulated AVX2-only CPU, the fuzz targets
# replaying their corpora (no fuzzing), a short kill test, and the core
# (LibTorch-free) unit tests under ASan + UBSan. Each step prints its wall time.
#   GEODESC_SANITIZER_TESTS=core (default) the core stages under the sanitizers,
#     =all every stage (scripts/sanitize.sh all: about 30 more minutes; run it
#     by hand before changing code that only the LibTorch stages test), =0 none.
#   GEODESC_QUICK=1 runs only the ctest suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
[ -x build/geodesc ] || { echo "no build: run scripts/setup.sh first" >&2; exit 1; }
step() { echo "== $1"; SECONDS=0; }
done_step() { echo "== $1: ${SECONDS}s"; }
step "build (incremental)"
cmake --build build -j"$(nproc)"
done_step "build"
step "ctest"
ctest --test-dir build --output-on-failure -j2 --timeout 900
done_step "ctest"
[ "${GEODESC_QUICK:-0}" = 1 ] && exit 0
step "emulated Zen 2 CPU (no AVX-512)"
bash scripts/zen2_check.sh
done_step "zen2 check"
step "fuzz targets: build, seed corpora, replay"
# The build's output only where it fails (its errors are on stdout).
fuzz_log=$(mktemp)
bash scripts/fuzz.sh build >"$fuzz_log" 2>&1 || { tail -40 "$fuzz_log"; echo "fuzz targets: build failed" >&2; exit 1; }
rm -f "$fuzz_log"
bash scripts/fuzz.sh seeds
bash scripts/fuzz.sh replay
done_step "fuzz replay"
step "kill tests (2 kills per command)"
bash scripts/kill_tests.sh 2
done_step "kill tests"
# Core stages since they found an undefined shift (2026-12-13); every stage
# ran in CI from 2026-12-14 to 2026-12-15 and took 36 of its 60 minutes (docs/RELIABILITY.md section 4).
case "${GEODESC_SANITIZER_TESTS:-core}" in
  0) ;;
  all) step "all unit tests under ASan + UBSan"; bash scripts/sanitize.sh all; done_step "sanitizer tests" ;;
  *) step "core unit tests under ASan + UBSan"; bash scripts/sanitize.sh; done_step "sanitizer tests" ;;
esac
