#!/usr/bin/env bash
# Runs the whole test suite (unit and end-to-end) of an existing build.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
[ -x build/geodesc ] || { echo "no build: run scripts/setup.sh first" >&2; exit 1; }
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j2 --timeout 900
