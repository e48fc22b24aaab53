#!/usr/bin/env bash
# Installs the Debian packages tessera builds against, and only those that are missing.
# Idempotent and silent when everything is present. Usage: scripts/install-deps.sh [build|bench|video|fuzz]
#   build (default): compiler, CMake, libraries, GoogleTest and OpenMPI (tessera builds without
#                    it too; with it, `make test` runs the MPI tests)
#   bench:           the build set plus what `make bench` uses
#   video:           the build set plus ffmpeg, with which `make animation` encodes an MP4 and a GIF
#   fuzz:            the build set plus what `make fuzz` uses
set -euo pipefail

build_packages=(
  g++ cmake make pkg-config
  libglm-dev            # vector math
  libstb-dev            # stb_image / stb_image_write (compiled into Debian's libstb)
  libtinyobjloader-dev  # Wavefront OBJ/MTL
  libxxhash-dev         # xxHash: the mesh cache's content hash and checksums
  nlohmann-json3-dev    # scene files
  libcli11-dev          # command line
  libgtest-dev          # unit tests
  libopenmpi-dev openmpi-bin  # distributed rendering (TESSERA_MPI) and its tests, which run mpirun
)
bench_packages=(gnuplot-nox libbenchmark-dev libembree-dev)
video_packages=(ffmpeg)  # optional: `make animation` renders the frames without it
fuzz_packages=(
  clang                 # libFuzzer's compiler (Debian's clang 14)
  libclang-rt-14-dev    # libFuzzer and the sanitizer runtimes for clang
  libomp-14-dev         # OpenMP for clang (g++ has its own libgomp)
)

wanted=("${build_packages[@]}")
case "${1:-build}" in
  build) ;;
  bench) wanted+=("${bench_packages[@]}") ;;
  video) wanted+=("${video_packages[@]}") ;;
  fuzz) wanted+=("${fuzz_packages[@]}") ;;
  *) echo "usage: scripts/install-deps.sh [build|bench|video|fuzz]" >&2; exit 2 ;;
esac

missing=()
for package in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$package")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    as_root=(sudo)
  else
    echo "tessera: missing Debian packages: ${missing[*]}" >&2
    echo "tessera: install them as root with:" >&2
    echo "  sudo apt-get update && sudo apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
else
  as_root=()
fi

echo "tessera: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
"${as_root[@]}" apt-get update -qq
"${as_root[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
