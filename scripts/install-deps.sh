#!/usr/bin/env bash
# Installs every build and run-time dependency of geodesc from Debian bookworm.
# Idempotent: re-running only installs what is missing.
set -euo pipefail
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
PKGS=(
  build-essential cmake ninja-build pkg-config git
  libtorch-dev            # the L2-Net network, training (LibTorch C++ API)
  libopencv-dev           # image I/O, SIFT keypoints, RANSAC, drawing
  opencv-doc              # graf1.png / graf3.png demo pair used by the README
  libeigen3-dev           # small linear algebra (camera geometry, alignment)
  libcgal-dev libgmp-dev libmpfr-dev  # 3D Delaunay triangulation (visibility filter)
  libsqlite3-dev          # COLMAP database read/write
  colmap                  # verification and mapping (colmap 3.8)
  libcli11-dev            # command-line parsing
  nlohmann-json3-dev      # JSON output, model metadata, summaries
  libgtest-dev libgmock-dev  # unit tests
  libbenchmark-dev        # micro benchmarks
  libgoogle-perftools-dev # tcmalloc: LibTorch is 5-10x slower with glibc malloc here
  libhdf5-dev             # hloc-style feature files
  python3-numpy           # docs examples read our feature files from NumPy (tests check it)
  pybind11-dev            # the Python module (python/, `import geodesc`), built by CMake
  python3-pytest          # the Python module's tests (tests/python, in ctest)
  python3-h5py            # those tests read hloc features.h5 files back as hloc does
  python3-opencv          # examples/match_pair.py and the tests read images as OpenCV-Python users do
  clang libclang-rt-14-dev  # fuzz targets: clang with libFuzzer + ASan/UBSan runtimes (scripts/fuzz.sh)
  clang-tidy              # static analysis (scripts/tidy.sh, .clang-tidy)
  qemu-user               # an emulated AVX2-only CPU for scripts/zen2_check.sh (CI)
  slurmctld slurmd slurm-client munge  # tests/slurm: a one-node Slurm cluster on localhost runs scripts/slurm
  python3-distributed     # geodesc.distributed (Dask) and its LocalCluster test
  python3-torch           # tests: an independent reference for the published AffNet / OriNet networks
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -q
  $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
echo "geodesc dependencies installed"
