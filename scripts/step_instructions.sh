#!/usr/bin/env bash
# Instructions per control step of a scenario's closed-loop run, counted by
# callgrind: repeatable for the same binary and inputs whatever the machine's
# load, so a steadier yardstick for small changes than timings on a shared
# machine. Counts everything inside TrackingController::step (model update,
# tasks, references, hierarchy, law) over the whole recorded run.
#   bash scripts/step_instructions.sh [SCENARIO] [HITRACK_BINARY]
#   (defaults: scenarios/fig6.yaml, build/hitrack)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
scenario=${1:-$root/scenarios/fig6.yaml}
binary=${2:-$root/build/hitrack}
command -v valgrind >/dev/null || { echo "step_instructions: needs valgrind" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
valgrind --tool=callgrind --callgrind-out-file="$work/callgrind.out" \
  --toggle-collect='hitrack::TrackingController::step*' \
  "$binary" run "$scenario" --out "$work/run" --no-plots >"$work/log" 2>&1 ||
  { cat "$work/log" >&2; exit 1; }
steps=$(($(wc -l <"$work/run/log.csv") - 1))
instructions=$(sed -n 's/^summary: *//p' "$work/callgrind.out")
echo "$(basename "$scenario"): $instructions instructions in $steps recorded steps," \
  "$((instructions / steps)) per step"
