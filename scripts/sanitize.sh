#!/usr/bin/env bash
# The unit tests under AddressSanitizer + UndefinedBehaviorSanitizer
# (CMake option GEODESC_SANITIZE, build dir build-asan/).
#   scripts/sanitize.sh          the core (LibTorch-free) stages
#   scripts/sanitize.sh all      every stage, LibTorch ones included (slow to build)
#   scripts/sanitize.sh STAGE... only these (e.g. network training: what a change touched)
# Any sanitizer report fails the run (UBSan does not recover; ASan aborts).
# Then valgrind on the SIFT-family descriptor tests (below: what ASan cannot see).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
stages=(util image colmap features matching sfm evaluation)
if [ "${1:-}" = all ]; then
  stages+=(network describe training matching_torch cli)
elif [ $# -gt 0 ]; then
  stages=("$@")
fi
# -O1 -g1 (line tables only): enough for ASan's file:line reports, and faster
# to compile than -O2 -g (CGAL and LibTorch templates are heavy on debug info).
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DGEODESC_SANITIZE=ON >/dev/null
targets=()
for s in "${stages[@]}"; do targets+=("${s}_tests"); done
cmake --build build-asan -j"$(nproc)" --target "${targets[@]}"
# LeakSanitizer needs ptrace-like access that some containers deny; leaks are
# checked where it works (GEODESC_ASAN_LEAKS=1).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=${GEODESC_ASAN_LEAKS:-0}:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
for s in "${stages[@]}"; do
  bin=$(find build-asan/tests -name "${s}_tests" -type f -perm -u+x | head -1)
  if "$bin" --gtest_brief=1 >"build-asan/${s}_tests.log" 2>&1; then
    echo "asan+ubsan ${s}_tests: $(grep -o '[0-9]* tests\? from [0-9]* test suites\? ran' "build-asan/${s}_tests.log" | head -1), passed"
  else
    echo "asan+ubsan ${s}_tests: FAILED (build-asan/${s}_tests.log)"; tail -30 "build-asan/${s}_tests.log"; failed=1
  fi
done
# ASan sees only our instrumented code; OpenCV is Debian's uninstrumented build,
# so its own heap overflows (the SIFT descriptor's, docs/RELIABILITY.md S4) pass
# unseen. valgrind sees them: the SIFT-family descriptor tests (DSP-SIFT's many
# window sizes included) under memcheck, on the regular build's binary.
plain=$root/build/tests/features_tests
if command -v valgrind >/dev/null && [ -x "$plain" ]; then
  if valgrind --error-exitcode=1 --quiet "$plain" --gtest_brief=1 --gtest_filter='DspSift.*' \
      >build-asan/valgrind_descriptors.log 2>&1; then
    echo "valgrind features_tests (DspSift.*, with RootSIFT): passed"
  else
    echo "valgrind features_tests: FAILED (build-asan/valgrind_descriptors.log)"; tail -30 build-asan/valgrind_descriptors.log; failed=1
  fi
else
  echo "valgrind or build/tests/features_tests missing: the descriptors' OpenCV calls not checked"
fi
exit $failed
