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

include(GNUInstallDirs)

# All dependencies are Debian 12 packages (scripts/setup.sh installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)

# ---------------------------------------------------------------- library
# One source file per concept, one folder per layer (see README "Layout").
file(GLOB_RECURSE HITRACK_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(hitrack SHARED ${HITRACK_SOURCES})
add_library(hitrack::hitrack ALIAS hitrack)
target_include_directories(hitrack PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hitrack
  PUBLIC Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json mujoco::mujoco
          ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
target_include_directories(hitrack SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_compile_options(hitrack PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(hitrack PRIVATE
  HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(hitrack PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

# ---------------------------------------------------------------- command-line tool
file(GLOB HITRACK_APP_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/*.cpp)
add_executable(hitrack_cli ${HITRACK_APP_SOURCES})
set_target_properties(hitrack_cli PROPERTIES OUTPUT_NAME hitrack)
target_link_libraries(hitrack_cli PRIVATE hitrack CLI11::CLI11 nlohmann_json::nlohmann_json yaml-cpp)
target_compile_definitions(hitrack_cli PRIVATE
  HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HITRACK_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/hitrack")

# ---------------------------------------------------------------- install + package config
install(TARGETS hitrack hitrack_cli EXPORT hitrackTargets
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

# ---------------------------------------------------------------- tests and benchmarks
if(HITRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HITRACK_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
