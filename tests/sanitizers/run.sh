#!/bin/sh
# Builds cotrans_tests with a sanitizer preset of CMakePresets.json in a tree of its own and runs
# its tests there; the CTests sanitizers.asan_unit and sanitizers.tsan_threads (label `long`,
# tests/CMakeLists.txt) call it, so the README's test command runs both.
#
#   tests/sanitizers/run.sh asan|tsan SOURCE_DIR BUILD_DIR
#
#   asan  AddressSanitizer + UndefinedBehaviorSanitizer over every `unit` test (ctest -L unit)
#   tsan  ThreadSanitizer over the threaded code: the worker pool (WorkerPool.*), the parallel
#         linearization and the prefetch (AgentOcp.*ThreadCount, AgentOcp.*Prefetch*), the
#         in-process closed loops with their background measurements (ClosedLoop.*) and the DDS
#         layer with Cyclone's threads (Dds.*)
#
# Any report fails the run (halt_on_error / -fno-sanitize-recover): a race or an error in our
# code is a bug to fix, not to suppress. tests/sanitizers/tsan.supp lists the only suppressions,
# in third-party libraries, each with its reason.
# Environment: JOBS (build and ctest parallelism, default 2); CCACHE_LAUNCHER (a compiler
# launcher for the build, e.g. ccache; CI builds from scratch without one).
set -eu
preset=$1
src=$(cd "$2" && pwd)
mkdir -p "$3"
build=$(cd "$3" && pwd)
jobs=${JOBS:-2}
case $preset in
  asan | tsan) ;;
  *) echo "tests/sanitizers/run.sh: preset asan or tsan expected, got '$preset'" >&2; exit 2 ;;
esac

t0=$(date +%s)
# the tsan tree builds only the test sources it runs
only=""
if [ "$preset" = tsan ]; then
  only="-DCOTRANS_TEST_SOURCES_ONLY=common/test_parallel.cpp;ocp/test_agent_ocp.cpp;sim/test_closed_loop.cpp;comm/test_dds.cpp"
fi
launcher=""
if [ -n "${CCACHE_LAUNCHER:-}" ]; then
  launcher="-DCMAKE_CXX_COMPILER_LAUNCHER=$CCACHE_LAUNCHER -DCMAKE_C_COMPILER_LAUNCHER=$CCACHE_LAUNCHER"
fi
# only the library and cotrans_tests: no CLI, no benchmarks, no Python module (its tests would
# find no module: ctest -L unit below runs every unit test of the tree; the presets' flags)
# shellcheck disable=SC2086
(cd "$src" && cmake --preset "$preset" -B "$build" -G Ninja -DCOTRANS_BUILD_APPS=OFF \
  -DCOTRANS_BUILD_BENCHMARKS=OFF -DCOTRANS_BUILD_PYTHON=OFF -DCOTRANS_SANITIZER_TESTS=OFF \
  ${only:+"$only"} $launcher) > "$build.configure.log" 2>&1 ||
  { cat "$build.configure.log"; exit 1; }
cmake --build "$build" -j "$jobs" --target cotrans_tests
t1=$(date +%s)

# the DDS tests' domains shifted away from the release build's copy of them (tests/comm/test_dds.cpp)
COTRANS_TEST_DDS_DOMAIN_OFFSET=${COTRANS_TEST_DDS_DOMAIN_OFFSET:-150}
export COTRANS_TEST_DDS_DOMAIN_OFFSET
supp=$src/tests/sanitizers
case $preset in
  asan)
    export ASAN_OPTIONS="abort_on_error=0:halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=0:strict_string_checks=1"
    export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
    ctest --test-dir "$build" -L '^unit$' -j "$jobs" --output-on-failure --timeout 1500
    ;;
  tsan)
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$supp/tsan.supp:print_suppressions=0"
    # one process, not ctest: the closed loops run 5-15x slower under TSan than the per-test
    # timeouts of the release build assume (the CTest's own timeout bounds the whole run)
    (cd "$build/tests" && "$build/bin/cotrans_tests" --gtest_brief=1 \
      --gtest_filter='WorkerPool.*:ClosedLoop.*:Dds.*:AgentOcp.LinearizationDoesNotDependOnTheThreadCount:AgentOcp.PrefetchedStagesGiveTheSameLinearizationBitForBit')
    ;;
esac
t2=$(date +%s)
echo "sanitizers/$preset: build $((t1 - t0)) s, tests $((t2 - t1)) s"
