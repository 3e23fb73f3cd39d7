#!/usr/bin/env bash
# Installs the Debian 12 packages hitrack needs (only those missing).
#   bash scripts/setup.sh          what building the libraries and the CLI and
#                                  running the paper's experiments need
#   bash scripts/setup.sh --test   also what the test suite's checks need: the
#                                  sanitizer build (clang), the format check and
#                                  the API reference (doxygen)
set -euo pipefail
# MuJoCo's CMake config needs the qhull headers and OpenGL development files,
# which libmujoco-dev does not depend on. URDF files are read with urdfdom and
# turned into KDL chains by the project itself (kdl_parser's Debian CMake
# config drags in ROS packages that do not configure here).
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libmujoco-dev libqhull-dev libopengl-dev libgl-dev liborocos-kdl-dev liburdfdom-dev
  python3 python3-matplotlib python3-numpy
  # the Python package (built for Debian's /usr/bin/python3; sweeps use pandas
  # and PyYAML, Dask only when given a cluster)
  python3-dev pybind11-dev python3-pandas python3-yaml
  # the 3D replay viewer (web/: three.js, urdf-loader, bundled with esbuild)
  nodejs
)
case "${1:-}" in
  --test) packages+=(clang libclang-rt-14-dev clang-format doxygen
                    # GoogleTest's sources, compiled with ThreadSanitizer
                    # (scripts/tsan_streaming.sh)
                    googletest
                    # the replay pages' browser tests (playwright-core drives it)
                    chromium
                    # the Python tests: pytest, data frames, Dask sweeps, YAML variants,
                    # the type-stub check (mypy's stubtest)
                    python3-pytest python3-distributed python3-mypy) ;;
  "") ;;
  *) echo "setup: unknown argument '$1' (expected nothing or --test)" >&2; exit 2 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# npm: Debian's package, unless the installed Node.js brings its own
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing npm" >&2
  sudo_cmd=()
  [[ $(id -u) -ne 0 ]] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends npm
fi
# the viewer's packages, exactly as web/package-lock.json pins them
root=$(cd "$(dirname "$0")/.." && pwd)
if [[ ! -d $root/web/node_modules ]] ||
  [[ $root/web/package-lock.json -nt $root/web/node_modules/.package-lock.json ]]; then
  echo "setup: installing the replay viewer's npm packages (web/package-lock.json)" >&2
  (cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
fi
# esbuild 0.28 and playwright-core 1.60 (web/package.json) need Node.js >= 18
node_major=$(node -p 'process.versions.node.split(".")[0]')
if ((node_major < 18)); then
  echo "setup: Node.js $(node --version) is too old for the replay viewer's tools (>= 18)" >&2
  exit 1
fi
echo "setup: node $(node --version), npm $(npm --version)" >&2
