#!/usr/bin/env bash
# ThreadSanitizer run of the streaming tests (tests/test_streamed_reference.cpp):
# the lock-free mailbox between a writer and a reader thread, and the closed
# loop with a streaming thread. Builds only what that test needs — the
# real-time core (hitrack_core's source list, read from src/CMakeLists.txt),
# the native model's URDF constructor, the model plant and the test — with
# clang++ -fsanitize=thread, and runs it with halt_on_error=1 (any data race
# fails the run).
#
# A direct compile rather than a CMake build with -DHITRACK_SANITIZERS=thread:
# the test links the umbrella library there, i.e. every layer (MuJoCo,
# yaml-cpp, the studies), ten times what this test uses. GoogleTest is
# compiled from Debian's sources (/usr/src/googletest) with the same flags so
# that its own state is instrumented too.
#
#   bash scripts/tsan_streaming.sh            build in ${TSAN_BUILD_DIR:-build-tsan}, run
#   JOBS=1 bash scripts/tsan_streaming.sh     fewer parallel compiles (default: nproc)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${TSAN_BUILD_DIR:-$root/build-tsan}
jobs=${JOBS:-$(nproc)}
cxx=${CXX_TSAN:-clang++}
SECONDS=0
mkdir -p "$out"

# hitrack_core's sources, as the library lists them (one place to add a file)
mapfile -t core < <(sed -n '/^set(HITRACK_CORE_SOURCES/,/)/p' "$root/src/CMakeLists.txt" |
  grep -o '[a-z_/]*\.cpp')
sources=()
for s in "${core[@]}" model/native_model_urdf.cpp model/urdf_support.cpp sim/model_plant.cpp; do
  sources+=("$root/src/$s")
done
sources+=("$root/tests/test_streamed_reference.cpp")
gtest=/usr/src/googletest/googletest
sources+=("$gtest/src/gtest-all.cc" "$gtest/src/gtest_main.cc")

# -O1 as the ASan build; -g1 (line tables) is enough for the reports' stacks
# and compiles the Eigen-heavy kernels faster than full debug information
flags="-std=c++17 -O1 -g1 -fsanitize=thread -fno-omit-frame-pointer \
  -I$root/include -I$root/src -I$root/tests -isystem /usr/include/eigen3 \
  -isystem $gtest/include -I$gtest -DHITRACK_SOURCE_DIR=\\\"$root\\\" -DHITRACK_CLI=\\\"\\\""

# a generated Makefile: parallel compiles, and a second run recompiles only
# what changed (the compiler's dependency files track the headers)
{
  echo "CXX := $cxx"
  echo "FLAGS := $flags"
  objects=()
  for src in "${sources[@]}"; do
    obj="obj/$(echo "${src#"$root"/}" | sed 's|^/||; s|/|_|g').o"
    objects+=("$obj")
    printf '%s: %s\n\t@mkdir -p obj\n\t$(CXX) $(FLAGS) -MMD -MP -c $< -o $@\n' "$obj" "$src"
  done
  echo "test_streamed_reference: ${objects[*]}"
  printf '\t$(CXX) -fsanitize=thread -o $@ $^ -lurdfdom_model -lconsole_bridge -lpthread\n'
  echo "-include \$(wildcard obj/*.d)"
} >"$out/Makefile.new"
# the Makefile changes only when the source list or the flags do
cmp -s "$out/Makefile.new" "$out/Makefile" && rm "$out/Makefile.new" ||
  { mv "$out/Makefile.new" "$out/Makefile"; rm -rf "$out/obj"; }
make -C "$out" -j"$jobs" --no-print-directory -s test_streamed_reference
echo "tsan_streaming: built in ${SECONDS} s"

# second_deadlock_stack: a lock-order report would name both stacks (none is
# expected: nothing here locks)
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}" \
  "$out/test_streamed_reference" --gtest_brief=1
echo "tsan_streaming: done in ${SECONDS} s"
