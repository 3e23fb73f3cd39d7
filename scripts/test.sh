#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the whole test suite:
#   1. format check (clang-format, the tree against .clang-format)
#   2. Release build with warnings as errors; every test (allocation and
#      package tests and long studies included)
#   3. Debug build with AddressSanitizer + UndefinedBehaviorSanitizer (clang,
#      warnings as errors); the suite but the allocation test (its counting
#      malloc and ASan's cannot both stand), the package test (an outside
#      consumer without the sanitizer runtime), the Python module (the
#      interpreter is not instrumented), the browser tests of the replay
#      pages (the pages are the same), the long studies and the full
#      closed-loop runs of test_limits_fig6 (label long); with it, the
#      libFuzzer targets replay their seeds and regression inputs and run
#      briefly (ctest label fuzz)
#      and the streaming test (a reference fed from another thread) built
#      with ThreadSanitizer (scripts/tsan_streaming.sh)
#   4. the API reference (doxygen, warnings as errors)
# Build folders: ${BUILD_DIR:-build} and ${SANITIZE_BUILD_DIR:-build-sanitize}.
# SKIP_SANITIZE=1 leaves out step 3 (for a quick local run).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=${JOBS:-2}
stage() { printf '\n== %s (%s)\n' "$*" "$(date -u +%H:%M:%S)"; }
SECONDS=0

stage "setup"
bash "$root/scripts/setup.sh" --test

stage "format check"
bash "$root/scripts/check_format.sh"

stage "Release build (-Werror)"
CMAKE_ARGS="-DHITRACK_WARNINGS_AS_ERRORS=ON" bash "$root/scripts/build.sh"
stage "Release tests"
(cd "${BUILD_DIR:-$root/build}" && ctest --output-on-failure -j"$jobs")

if [[ ${SKIP_SANITIZE:-0} != 1 ]]; then
  stage "Debug + ASan/UBSan build (clang, -Werror)"
  sbuild=${SANITIZE_BUILD_DIR:-$root/build-sanitize}
  # Debug keeps every assertion (Eigen's and HITRACK_ASSERT); -O1 keeps the
  # closed-loop tests' running time within a few times the Release one
  cmake -S "$root" -B "$sbuild" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
    -DHITRACK_SANITIZERS=address,undefined -DHITRACK_WARNINGS_AS_ERRORS=ON \
    -DHITRACK_BUILD_BENCHMARKS=OFF -DHITRACK_BUILD_PYTHON=OFF -DHITRACK_BUILD_FUZZERS=ON >/dev/null
  cmake --build "$sbuild" -j"$jobs"
  stage "Debug + ASan/UBSan tests"
  # leaks inside dependencies that hitrack cannot fix: tests/lsan.supp
  (cd "$sbuild" && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    LSAN_OPTIONS=suppressions=$root/tests/lsan.supp \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --output-on-failure -j"$jobs" -LE "allocation|package|study|long|web")
  # the lock-free hand-over between threads, under ThreadSanitizer
  stage "ThreadSanitizer: streaming test"
  bash "$root/scripts/tsan_streaming.sh"
fi

stage "API reference (doxygen)"
bash "$root/scripts/api_docs.sh" "${BUILD_DIR:-$root/build}/api"

stage "done in ${SECONDS} s"
