#!/bin/sh
# Builds the libFuzzer targets with clang (a separate configure in build/fuzz, the main build
# keeps g++) and runs each for a bounded time. Exit 0 when no fuzzer found a crash, else 1;
# crashing inputs are left in build/fuzz/artifacts/<fuzzer>/.
#
#   fuzz/run.sh [SECONDS]        (default 60 per fuzzer; env JOBS for the build, default 2)
#
# The working corpora are copies in build/fuzz/corpus/<fuzzer> seeded from fuzz/corpus/ and
# scenarios/*.yaml, so the checked-in seeds stay as they are.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${FUZZ_BUILD_DIR:-$root/build/fuzz}
seconds=${1:-60}
jobs=${JOBS:-2}

# (re)configured every time: cheap once configured, and it picks up new targets
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCOTRANS_BUILD_FUZZERS=ON -DCOTRANS_BUILD_TESTS=OFF -DCOTRANS_BUILD_BENCHMARKS=OFF \
  -DCOTRANS_BUILD_APPS=OFF -DCOTRANS_BUILD_PYTHON=OFF -DCOTRANS_WITH_MUJOCO=OFF \
  -DCOTRANS_WITH_DDS=OFF > /dev/null
fuzzers="fuzz_scenario fuzz_expression fuzz_urdf"
# the message decoder's target exists where Cyclone DDS is installed (fuzz/CMakeLists.txt)
if grep -q "fuzz_messages" "$build/build.ninja"; then fuzzers="$fuzzers fuzz_messages"; fi
cmake --build "$build" -j "$jobs" --target $fuzzers

# leaks of third-party libraries only, each with its reason (fuzz/lsan.supp)
LSAN_OPTIONS="suppressions=$here/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export LSAN_OPTIONS
status=0
for fuzzer in $fuzzers; do
  seeds=$here/corpus/${fuzzer#fuzz_}
  work=$build/corpus/$fuzzer
  artifacts=$build/artifacts/$fuzzer
  mkdir -p "$work" "$artifacts"
  if [ -d "$seeds" ]; then cp "$seeds"/* "$work"/; fi
  if [ "$fuzzer" = fuzz_scenario ]; then cp "$root"/scenarios/*.yaml "$work"/; fi
  if [ "$fuzzer" = fuzz_urdf ]; then cp "$root"/robots/*.urdf "$work"/; fi
  echo "== $fuzzer for ${seconds} s"
  if ! "$build/bin/$fuzzer" "$work" -max_total_time="$seconds" -max_len=65536 -timeout=10 \
      -rss_limit_mb=1536 -print_final_stats=1 -artifact_prefix="$artifacts/" \
      $(case $fuzzer in fuzz_messages) ;; fuzz_urdf) echo "-dict=$here/urdf.dict" ;;
        *) echo "-dict=$here/scenario.dict" ;; esac); then
    echo "$fuzzer: FAILED, see $artifacts" >&2
    status=1
  fi
done
exit $status
