#!/usr/bin/env bash
# Generates the API reference from the public headers into ${1:-build/api}/html
# (doxygen, docs/Doxyfile); fails on any doxygen warning.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$root/build/api}
mkdir -p "$out"
cd "$root"
(cat docs/Doxyfile; echo "OUTPUT_DIRECTORY = $out") | doxygen - 
echo "API reference: $out/html/index.html"
