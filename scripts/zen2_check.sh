#!/usr/bin/env bash
# Runs the CPU-dispatching code of an existing build on an emulated AVX2-only
# CPU (QEMU user mode, -cpu EPYC-Rome: AMD Zen 2, no AVX-512), so that CI on an
# AVX-512 machine still proves the binaries run where AVX-512 is absent: cpuid
# reports no AVX-512 to the dispatch, and any AVX-512 instruction that leaked
# into baseline code would be an illegal instruction here.
#   scripts/zen2_check.sh        (needs qemu-user; says so and skips without it)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
if ! command -v qemu-x86_64 >/dev/null; then
  echo "zen2 check skipped: qemu-x86_64 not installed (apt-get install qemu-user)"; exit 0
fi
cpu=${GEODESC_EMULATED_CPU:-EPYC-Rome}
quiet() { grep -v '^qemu-x86_64: warning: TCG doesn' || true; }  # features TCG lacks, irrelevant here
emulate() { qemu-x86_64 -cpu "$cpu" "$@" 2>&1 | quiet; return "${PIPESTATUS[0]}"; }
failed=0
# The files compiled for AVX2 / AVX-512 as a whole (src/matching/block_product_*.cc) must
# define nothing the linker could pick for baseline code: no symbol outside
# their renamed Eigen namespace and their own entry point.
for isa in avx2 avx512; do
  obj=build/CMakeFiles/geodesc_core.dir/src/matching/block_product_$isa.cc.o
  leaked=$(nm -C --defined-only "$obj" | awk '$2 ~ /^[WVuiTDBR]$/' |
           grep -v -e "geodesc_eigen_$isa::" -e "geodesc::BlockProduct" -e "DW.ref.__gxx_personality_v0" || true)
  if [ -n "$leaked" ]; then
    echo "block_product_$isa.cc.o defines symbols baseline code could bind to:"; echo "$leaked" | head; failed=1
  else
    echo "block_product_$isa.cc.o: no shared symbols outside geodesc_eigen_$isa"
  fi
done
for t in util_tests:'CpuFeatures.*' features_tests:'PatchSampler.*' matching_tests:'Matcher.*:BlockProduct.*' \
         network_tests:'BackendTest.Bf16RefusedWhereTheCpuCannotRunIt'; do
  bin=build/tests/${t%%:*}
  if out=$(emulate "$bin" --gtest_brief=1 --gtest_filter="${t#*:}"); then
    echo "zen2 ($cpu) ${t%%:*}: $(echo "$out" | grep -o '[0-9]* tests\? from [0-9]* test suites\? ran' | head -1), passed"
  else
    echo "zen2 ($cpu) ${t%%:*}: FAILED"; echo "$out" | tail -20; failed=1
  fi
done
data=/usr/share/doc/opencv-doc/examples/data
out=$(emulate build/geodesc match --precision bf16 "$data/graf1.png" "$data/graf3.png") && rc=0 || rc=$?
if [ "$rc" = 1 ] && [ "$(echo "$out" | wc -l)" = 1 ] && [[ "$out" == "geodesc: precision bf16 needs"* ]]; then
  echo "zen2 ($cpu) match --precision bf16: one line, exit 1 (as it should)"
else
  echo "zen2 ($cpu) match --precision bf16: expected one line and exit 1, got exit $rc:"; echo "$out" | tail -5; failed=1
fi
exit $failed
