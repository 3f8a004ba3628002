#!/usr/bin/env bash
# Installs every Debian bookworm package cotrans needs to build, test and run, and three.js (npm,
# tools/viewer/package-lock.json) for the browser viewer `cotrans view`.
# Idempotent: packages already present are skipped; apt-get runs only when something is missing,
# npm only when tools/viewer/node_modules lacks the pinned three.js.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git clang-format
  ccache                             # compiler cache (CMake uses it when found)
  libeigen3-dev                      # linear algebra, unsupported/Eigen/AutoDiff
  coinor-libipopt-dev                # NLP solver (reference), pkg-config: ipopt
  libmujoco-dev libqhull-dev         # independent physics engine for cross-checks
  libosmesa6-dev zlib1g-dev          # MuJoCo's renderer offscreen (OSMesa), its PNG frames (zlib)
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
  chromium                           # headless screenshots of `cotrans view` pages (tests)
  bsdutils                           # script(1): the progress line's test on a pseudo-terminal
)

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VIEWER="$ROOT/tools/viewer"

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# node and npm (three.js below): Debian's nodejs and npm, unless a node with npm is there already
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js, at the one version tools/viewer/package-lock.json pins, into the git-ignored
# tools/viewer/node_modules; only when it is missing or another version
want="$(sed -n 's/.*"three": *"\([0-9.]*\)".*/\1/p' "$VIEWER/package.json" | head -n 1)"
have="$(sed -n 's/^ *"version": *"\([0-9.]*\)".*/\1/p' \
  "$VIEWER/node_modules/three/package.json" 2>/dev/null | head -n 1 || true)"
if [ -n "$want" ] && [ "$want" = "$have" ]; then
  echo "install-deps: three.js $have present"
else
  echo "install-deps: installing three.js $want (npm) into tools/viewer/node_modules"
  if [ -f "$VIEWER/package-lock.json" ]; then
    (cd "$VIEWER" && npm ci --no-audit --no-fund --ignore-scripts)
  else
    (cd "$VIEWER" && npm install --no-audit --no-fund --ignore-scripts)
  fi
fi
