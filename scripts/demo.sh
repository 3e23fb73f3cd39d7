#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds what the paper's experiments need
# (the libraries and the command-line tool: no tests, no benchmarks), and runs
# them: logs, summaries, plots and an index page in ${OUT:-out/demo}.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/setup.sh"
bash "$root/scripts/build.sh" hitrack_cli
"${BUILD_DIR:-$root/build}/hitrack" demo --out "${OUT:-$root/out/demo}"
