find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/test_*.cpp is its own executable (so that, e.g., the allocation
# test can replace the global operator new without affecting the others).
file(GLOB HITRACK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The real-time core (everything a control step runs), compiled a second time
# into the allocation test with Eigen's allocation guard.
set(HITRACK_CORE_SOURCES ${HITRACK_SOURCES})
list(FILTER HITRACK_CORE_SOURCES INCLUDE REGEX
  "/src/(math|tasks|reference|control|baselines)/|/src/model/(robot_model|planar_arm|native_model|urdf_support)\\.cpp|/src/sim/(model_plant|simulator)\\.cpp")
foreach(src ${HITRACK_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "test_allocation")
    # Built from the library sources with Eigen's allocation guard and
    # assertions enabled (see the test); the rest of the suite uses the library.
    add_executable(${name} ${src} ${HITRACK_CORE_SOURCES})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include)
    target_compile_definitions(${name} PRIVATE EIGEN_RUNTIME_NO_MALLOC)
    target_compile_options(${name} PRIVATE -UNDEBUG)
    target_link_libraries(${name} PRIVATE Eigen3::Eigen)
    list(LENGTH HITRACK_CORE_SOURCES core_count)
    if(core_count LESS 10)
      message(FATAL_ERROR "the core source filter of test_allocation matched only ${core_count} files")
    endif()
  else()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE hitrack)
  endif()
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main
                        yaml-cpp nlohmann_json::nlohmann_json mujoco::mujoco
                        ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
  target_include_directories(${name} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HITRACK_CLI="$<TARGET_FILE:hitrack_cli>")
  # only the tests that run the command-line tool wait for it to be built
  if(name MATCHES "cli|model_check|demo")
    add_dependencies(${name} hitrack_cli)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The installed package is usable from an outside project (find_package(hitrack)).
add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.cmake)
set_tests_properties(package_find_package PROPERTIES TIMEOUT 600)
