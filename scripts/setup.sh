#!/usr/bin/env bash
# One command from a fresh Debian bookworm machine to a first result:
# installs the dependencies, builds geodesc, and matches the Oxford graffiti
# pair that Debian's opencv-doc package ships, with the shipped model.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
SECONDS=0
bash scripts/install-deps.sh
echo "== dependencies: ${SECONDS}s"
SECONDS=0
# The portable x86-64-v2 build: fast paths (AVX-512, bf16) are chosen at run
# time; -DGEODESC_NATIVE=ON builds for this machine only.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
echo "== build: ${SECONDS}s"
# `import geodesc` for the system python3 (the one Debian's numpy, h5py and
# pytest are for): a .pth file in its site directory names build/python, so a
# rebuilt module is picked up as it is (README "Python").
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
site=$(/usr/bin/python3 -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
$SUDO mkdir -p "$site"
echo "$root/build/python" | $SUDO tee "$site/geodesc.pth" >/dev/null
/usr/bin/python3 -c "import geodesc" && echo "python3: import geodesc works ($site/geodesc.pth)"
data=/usr/share/doc/opencv-doc/examples/data
mkdir -p out
descriptor=geodesc
[ -f models/geodesc.gdm ] || descriptor=sift   # until a trained model ships
build/geodesc match --descriptor "$descriptor" --geometry homography \
  --gt-homography "$data/H1to3p.xml" --viz out/graf1-graf3.png --json out/graf1-graf3.json \
  "$data/graf1.png" "$data/graf3.png"
echo "match picture: out/graf1-graf3.png, counts: out/graf1-graf3.json"
