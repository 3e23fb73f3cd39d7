cmake_minimum_required(VERSION 3.16)
project(hitrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HITRACK_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HITRACK_BUILD_BENCHMARKS "Build the Google Benchmark binary" ON)
option(HITRACK_BUILD_PYTHON "Build the Python module (pybind11, numpy)" ON)

include(GNUInstallDirs)

# All dependencies are Debian 12 packages (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)
find_package(Threads REQUIRED)

# ---------------------------------------------------------------- warnings
# -Wall -Wextra -Wpedantic on every target of the project; CI turns them into
# errors (scripts/test.sh), a user's build does not fail on a newer compiler's
# new warning.
option(HITRACK_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
function(hitrack_target_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<BOOL:${HITRACK_WARNINGS_AS_ERRORS}>:-Werror>)
endfunction()

# ---------------------------------------------------------------- target CPU
# -march=native compiles for the build machine's instruction set (AVX2 and FMA
# on most x86-64 of the last decade). Off by default: binaries travel, and
# with AVX Eigen aligns fixed-size members to 32 bytes, so the layout of
# hitrack's classes changes: a program linking a library built so must be
# compiled with the same flag (hitrack_core's exported target carries it, so
# CMake consumers get it). Its measured effect: docs/performance.md.
option(HITRACK_NATIVE_ARCH "Compile for the build machine's CPU (-march=native)" OFF)
if(HITRACK_NATIVE_ARCH)
  add_compile_options(-march=native)
endif()

# ---------------------------------------------------------------- sanitizers
# e.g. -DHITRACK_SANITIZERS=address,undefined (scripts/test.sh builds the suite
# so, with clang, in a second build folder). Every target is instrumented; a
# sanitizer report fails the test that triggered it.
set(HITRACK_SANITIZERS "" CACHE STRING "Comma-separated -fsanitize= list (empty: none)")
if(HITRACK_SANITIZERS)
  add_compile_options(-fsanitize=${HITRACK_SANITIZERS} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${HITRACK_SANITIZERS})
endif()

# ---------------------------------------------------------------- fuzzing
# libFuzzer targets (fuzz/): with clang and the sanitizers; every library is
# then instrumented for coverage.
option(HITRACK_BUILD_FUZZERS "Build the libFuzzer targets (clang, with HITRACK_SANITIZERS)" OFF)
if(HITRACK_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# ---------------------------------------------------------------- libraries
add_subdirectory(src)

# ---------------------------------------------------------------- command-line tool
add_executable(hitrack_cli
  apps/compare_command.cpp
  apps/compare_support.cpp
  apps/demo_command.cpp
  apps/main.cpp
  apps/model_check_command.cpp
  apps/robustness_command.cpp
  apps/run_command.cpp
  apps/run_support.cpp
  apps/view_command.cpp)
hitrack_target_warnings(hitrack_cli)
set_target_properties(hitrack_cli PROPERTIES OUTPUT_NAME hitrack)
target_link_libraries(hitrack_cli PRIVATE hitrack_tools hitrack_study CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(hitrack_cli PRIVATE
  HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HITRACK_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/hitrack"
  HITRACK_WEB_BUILD_DIR="${PROJECT_BINARY_DIR}/web"
  HITRACK_VERSION="${PROJECT_VERSION}")

# ---------------------------------------------------------------- the 3D replay viewer
# web/: three.js + urdf-loader bundled by esbuild into one file that
# replay.html inlines (docs/replay.md). Needs Node.js and `npm ci` in web/
# (scripts/setup.sh does both); without them the runs write replay.json and
# say why replay.html is missing.
find_program(HITRACK_NODE NAMES node nodejs)
set(HITRACK_WEB_BUILD_DIR ${PROJECT_BINARY_DIR}/web)
if(HITRACK_NODE AND EXISTS ${PROJECT_SOURCE_DIR}/web/node_modules/esbuild)
  file(GLOB HITRACK_WEB_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/web/src/*.js)
  add_custom_command(OUTPUT ${HITRACK_WEB_BUILD_DIR}/viewer.js
    COMMAND ${HITRACK_NODE} ${PROJECT_SOURCE_DIR}/web/build.mjs --out ${HITRACK_WEB_BUILD_DIR}/viewer.js
    DEPENDS ${HITRACK_WEB_SOURCES} ${PROJECT_SOURCE_DIR}/web/build.mjs
      ${PROJECT_SOURCE_DIR}/web/package-lock.json
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/web
    COMMENT "Bundling the replay viewer (esbuild)")
  add_custom_command(OUTPUT ${HITRACK_WEB_BUILD_DIR}/replay.html.in
    COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/web/replay.html.in ${HITRACK_WEB_BUILD_DIR}/replay.html.in
    DEPENDS ${PROJECT_SOURCE_DIR}/web/replay.html.in)
  add_custom_target(hitrack_web ALL
    DEPENDS ${HITRACK_WEB_BUILD_DIR}/viewer.js ${HITRACK_WEB_BUILD_DIR}/replay.html.in)
  add_dependencies(hitrack_cli hitrack_web)
  install(FILES ${HITRACK_WEB_BUILD_DIR}/viewer.js ${HITRACK_WEB_BUILD_DIR}/replay.html.in
    DESTINATION ${CMAKE_INSTALL_DATADIR}/hitrack/web)
  set(HITRACK_HAVE_WEB ON)
else()
  message(STATUS "hitrack: the replay viewer is not built (needs node and `npm ci` in web/)")
  set(HITRACK_HAVE_WEB OFF)
endif()

# ---------------------------------------------------------------- install + package config
install(TARGETS hitrack_core hitrack_urdf hitrack_sim hitrack_io hitrack_study hitrack_tools hitrack
  hitrack_cli EXPORT hitrackTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/hitrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY scenarios robots scripts DESTINATION ${CMAKE_INSTALL_DATADIR}/hitrack)
install(EXPORT hitrackTargets NAMESPACE hitrack:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitrack)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/hitrackConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hitrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitrack)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hitrackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hitrackConfig.cmake ${PROJECT_BINARY_DIR}/hitrackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitrack)

# ---------------------------------------------------------------- Python module
if(HITRACK_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---------------------------------------------------------------- tests and benchmarks
if(HITRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HITRACK_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(HITRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# ---------------------------------------------------------------- examples
# examples/: the 1 kHz real-time loop (docs/realtime.md); built by default
add_subdirectory(examples)
