#!/usr/bin/env bash
# The installed C++ package end to end: `cmake --install BUILD --prefix P`,
# then a consumer project outside the tree (consumer/) configured with
# find_package(geodesc) against P alone, built, and run on graf1/graf3 with
# the installed model. Fails if a public header, the package config or a
# transitive dependency is missing from the install.
#   install_consumer_test.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1 work=$2
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
# The headers installed are the public ones only, not the internals.
test -f "$work/prefix/include/geodesc/geodesc.h"
test -f "$work/prefix/lib/cmake/geodesc/geodescConfig.cmake"
if test -e "$work/prefix/include/geodesc/training"; then echo "internal headers installed" >&2; exit 1; fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$here/consumer" -B "$work/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" >"$work/build.log" || { cat "$work/build.log"; exit 1; }
data=/usr/share/doc/opencv-doc/examples/data
out=$("$work/build/match_two" "$work/prefix/share/geodesc/models/geodesc.gdm" "$data/graf1.png" "$data/graf3.png")
echo "$out"
# graf 1-3 under a homography: hundreds of inliers with the shipped model (a
# broken install or build gives an error or none).
inliers=$(echo "$out" | sed -n 's/.* inliers \([0-9]*\)$/\1/p')
test -n "$inliers" && test "$inliers" -ge 100
