#!/usr/bin/env bash
# Installs every Debian bookworm package cotrans needs to build, test and run.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  ccache                             # compiler cache (CMake uses it when found)
  libeigen3-dev                      # linear algebra, unsupported/Eigen/AutoDiff
  coinor-libipopt-dev                # NLP solver (reference), pkg-config: ipopt
  libmujoco-dev libqhull-dev         # independent physics engine for cross-checks
  libyaml-cpp-dev                    # scenario files
  liburdfdom-dev                     # robots from URDF (io/urdf_robot.hpp, issue 19)
  nlohmann-json3-dev                 # summary.json
  libcli11-dev                       # command-line parsing
  libfmt-dev libspdlog-dev           # formatting, logging
  libgtest-dev libgmock-dev          # unit tests
  libbenchmark-dev                   # benchmarks
  python3-matplotlib python3-numpy   # figures (run with /usr/bin/python3)
  pybind11-dev python3-pytest        # Python bindings (python/, docs/python.md) and their tests
  ffmpeg                             # videos of runs (cotrans render, run --video)
  cyclonedds-dev cyclonedds-tools    # DDS transport (libddsc, idlc), issue 6
  iproute2                           # ip netns for the two-host transport test
  libddsc0debian openssl             # DDS Security plugins, the test keystore (issue 17)
  libasan8 libubsan1 libtsan2        # g++'s sanitizer runtimes (the asan and tsan presets)
  clang libclang-rt-14-dev llvm      # libFuzzer and clang's sanitizers (fuzz/), llvm-symbolizer
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
