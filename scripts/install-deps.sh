#!/usr/bin/env bash
# Installs every Debian 12 package that binfuse's build, tests and benchmarks need.
# Idempotent and non-interactive: packages already present are skipped, `apt-get update` runs once
# per invocation and only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libopencv-dev libtbb-dev zlib1g-dev libpng-dev libtiff-dev
  libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libspdlog-dev libfmt-dev
  libassimp-dev libnanoflann-dev libembree-dev libbullet-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libopen3d-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)
# Peers used only by `make bench` (benchmarks compare binfuse against them).
# libpcl-dev: PCL MovingLeastSquares, the peer of bench_geometry (geometric sigma).
# python3-open3d, python3-opencv, hyperfine: the whole-run row (binfuse fuse against Open3D's
# VoxelBlockGrid driven from Python, bench/open3d_python_fuse.py, timed as processes).
BENCH_PACKAGES=(libopencv-contrib-dev libpcl-dev python3 python3-open3d python3-opencv hyperfine)

# The fuzz harnesses (make fuzz): clang 14 with its libFuzzer and sanitizer runtimes.
FUZZ_PACKAGES=(clang-14 libclang-rt-14-dev)

want=("${PACKAGES[@]}")
# The HTML report: Node.js + npm bundle its 3D viewer (three.js from npm, scripts/install-web-deps.sh)
# and the browser test drives Debian's Chromium. A Node.js already on PATH (e.g. a newer one) is kept.
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then want+=(nodejs npm); fi
if [[ ! -x /usr/bin/chromium ]]; then want+=(chromium); fi
if [[ "${1:-}" == "--bench" ]]; then want+=("${BENCH_PACKAGES[@]}"); fi
if [[ "${1:-}" == "--fuzz" ]]; then want+=("${FUZZ_PACKAGES[@]}"); fi

missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
