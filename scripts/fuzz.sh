#!/usr/bin/env bash
# Runs one libFuzzer target for a while, outside CI (docs/testing.md):
#   bash scripts/fuzz.sh TARGET [MINUTES] [BUILD_DIR]
# TARGET: scenario, urdf or mujoco; MINUTES: default 20; BUILD_DIR: a build
# with -DHITRACK_BUILD_FUZZERS=ON (default build-sanitize, as scripts/test.sh
# configures it). The corpus grows in BUILD_DIR/fuzz/corpus/TARGET (seeded
# from the seeds, the slow scenario seeds included), crash inputs land in
# BUILD_DIR/fuzz/artifacts/TARGET/, and libFuzzer's final statistics
# (executions, coverage) are printed. Exit 1 if a crash was found.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
target=${1:?usage: fuzz.sh scenario|urdf|mujoco [MINUTES] [BUILD_DIR]}
minutes=${2:-20}
build=$(cd "${3:-$root/build-sanitize}" && pwd)
fuzzer=$build/fuzz/fuzz_$target
[[ -x $fuzzer ]] || { echo "fuzz.sh: $fuzzer not built (cmake -DHITRACK_BUILD_FUZZERS=ON ...)" >&2; exit 2; }
corpus=$build/fuzz/corpus/$target
artifacts=$build/fuzz/artifacts/$target
mkdir -p "$corpus" "$artifacts"
cp -n "$build/fuzz/seeds/$target"/* "$corpus"/ 2>/dev/null || true
[[ $target == scenario ]] && cp -n "$build/fuzz/seeds/scenario_slow"/* "$corpus"/
regressions=()
[[ -d $root/fuzz/regressions/$target ]] && regressions=("$root/fuzz/regressions/$target")
# leaks inside dependencies that hitrack cannot fix (each entry says why)
export LSAN_OPTIONS=suppressions=$root/tests/lsan.supp
echo "fuzz.sh: $target for $minutes min, corpus $corpus ($(ls "$corpus" | wc -l) inputs)" >&2
"$fuzzer" -max_total_time=$((minutes * 60)) -timeout=60 -rss_limit_mb=4096 -print_final_stats=1 \
  -artifact_prefix="$artifacts/" "$corpus" "${regressions[@]}"
