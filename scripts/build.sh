#!/usr/bin/env bash
# Configures and builds hitrack (Release) in ${BUILD_DIR:-build}.
#   bash scripts/build.sh                 everything: libraries, CLI, tests, benchmarks
#   bash scripts/build.sh hitrack_cli     only the named targets (and what they need)
# Extra CMake options can be passed in $CMAKE_ARGS.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${BUILD_DIR:-$root/build}
# shellcheck disable=SC2086
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j"${JOBS:-2}" "${targets[@]}"
