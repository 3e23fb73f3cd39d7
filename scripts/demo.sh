#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, and runs the paper's experiments:
# logs, summaries, plots and an index page in ${OUT:-out/demo}.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh"
"${BUILD_DIR:-$root/build}/hitrack" demo --out "${OUT:-$root/out/demo}"
