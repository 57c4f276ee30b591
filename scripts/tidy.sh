#!/usr/bin/env bash
# clang-tidy (.clang-tidy) over our sources, using build/compile_commands.json.
#   scripts/tidy.sh [FILES...]    default: src/ (core and torch) and apps/
# Prints the findings and a per-check count; exit 1 if there are any.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
[ -f build/compile_commands.json ] || { echo "configure build/ first (cmake -S . -B build)" >&2; exit 1; }
files=("$@")
[ ${#files[@]} -gt 0 ] || mapfile -t files < <(ls src/*/*.cc src/*/*/*.cc apps/geodesc/*.cc)
out=$(mktemp)
for f in "${files[@]}"; do
  clang-tidy -p build --quiet "$f" 2>/dev/null | grep -v "^[0-9]* warnings\? generated" >>"$out"
done
grep -E "warning:|error:" "$out" | sort -u
echo "--- per check:"
grep -oE "\[[a-z0-9.,-]+\]$" "$out" | sort | uniq -c | sort -rn
n=$(grep -cE "warning:|error:" "$out")
echo "clang-tidy: $n finding(s) in ${#files[@]} files"
rm -f "$out"
[ "$n" = 0 ]
