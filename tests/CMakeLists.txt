find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/test_*.cpp is its own executable (so that, e.g., the allocation
# test can replace the global operator new without affecting the others).
file(GLOB HITRACK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The real-time core compiled a second time, from hitrack_core's own source
# list, with Eigen's allocation guard and assertions on: for the allocation
# test only (the rest of the suite uses the libraries).
if(NOT HITRACK_SANITIZERS)
  get_target_property(hitrack_core_sources hitrack_core SOURCES)
  add_library(hitrack_core_checked OBJECT EXCLUDE_FROM_ALL ${hitrack_core_sources}
    # the plant the allocation test steps with the controller (hitrack_sim,
    # Eigen only)
    ${PROJECT_SOURCE_DIR}/src/sim/model_plant.cpp)
  target_include_directories(hitrack_core_checked PUBLIC ${PROJECT_SOURCE_DIR}/include)
  target_compile_definitions(hitrack_core_checked PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(hitrack_core_checked PUBLIC -UNDEBUG)
  target_link_libraries(hitrack_core_checked PUBLIC Eigen3::Eigen)
  hitrack_target_warnings(hitrack_core_checked)
  # the URDF loaders, for the allocation test's steps on a URDF model (its
  # construction allocates; only the steps are counted)
  get_target_property(hitrack_urdf_sources hitrack_urdf SOURCES)
  add_library(hitrack_urdf_checked OBJECT EXCLUDE_FROM_ALL ${hitrack_urdf_sources})
  target_link_libraries(hitrack_urdf_checked PUBLIC hitrack_core_checked
    ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES})
  target_include_directories(hitrack_urdf_checked SYSTEM PRIVATE
    ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
  hitrack_target_warnings(hitrack_urdf_checked)
endif()

# ctest labels: "allocation" (the counting malloc cannot stand beside a
# sanitizer's, so that test is not built in a sanitizer build), "package" (an
# outside project built against the installed tree), "study" (long parameter
# studies: Release run only), "long" (full closed-loop scenario runs that take
# minutes under the sanitizers: Release run only), "unit" for the rest. A
# sanitizer build leaves out the tests it would not run (allocation, study,
# long), which saves their instrumented compiles.
foreach(src ${HITRACK_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(label unit)
  if(HITRACK_SANITIZERS AND name MATCHES "^test_(allocation|robustness_study|limits_fig6)$")
    continue()
  elseif(name STREQUAL "test_robustness_study")
    set(label study)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE hitrack hitrack_study)
  elseif(name STREQUAL "test_limits_fig6")
    set(label long)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE hitrack)
  elseif(name STREQUAL "test_allocation")
    set(label allocation)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE hitrack_core_checked hitrack_urdf_checked)
  else()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE hitrack)
  endif()
  hitrack_target_warnings(${name})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HITRACK_CLI="$<TARGET_FILE:hitrack_cli>")
  # only the tests that run the command-line tool wait for it to be built
  if(name MATCHES "cli|model_check|demo|robustness|compare")
    add_dependencies(${name} hitrack_cli)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endforeach()

# The installed package is usable from an outside project (find_package(hitrack)).
# With the Python module, the installed package is also imported from the prefix.
set(hitrack_package_python_args)
if(HITRACK_BUILD_PYTHON)
  set(hitrack_package_python_args -DPYTHON=${Python3_EXECUTABLE}
    -DPYTHON_DIR=${HITRACK_PYTHON_INSTALL_DIR})
endif()
add_test(NAME package_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    ${hitrack_package_python_args}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.cmake)
set_tests_properties(package_find_package PROPERTIES TIMEOUT 600 LABELS package)

# The real-time core library depends on nothing but Eigen and the C++ runtime.
add_test(NAME package_core_dependencies
  COMMAND ${CMAKE_COMMAND} -DCORE_LIBRARY=$<TARGET_FILE:hitrack_core>
    -P ${CMAKE_CURRENT_SOURCE_DIR}/package/check_core_dependencies.cmake)
set_tests_properties(package_core_dependencies PROPERTIES LABELS package)

# The Python tests (pytest, Debian's interpreter), a ctest each so that they run
# in parallel with the rest: the package from the build tree (build/python),
# the command-line tool for the message comparison, no display for matplotlib.
if(HITRACK_BUILD_PYTHON)
  file(GLOB HITRACK_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
  foreach(src ${HITRACK_PYTHON_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_test(NAME python_${name}
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${src}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(python_${name} PROPERTIES LABELS python TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HITRACK_CLI=$<TARGET_FILE:hitrack_cli>;MPLBACKEND=Agg;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()

# The 3D replay pages in a real browser (Debian's chromium, driven by
# playwright-core): every run of the demo, from file://.
if(HITRACK_HAVE_WEB)
  add_test(NAME web_replay_pages
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:hitrack_cli> -DNODE=${HITRACK_NODE}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${PROJECT_BINARY_DIR}/web_test
      -P ${CMAKE_CURRENT_SOURCE_DIR}/web/run_replay_tests.cmake)
  set_tests_properties(web_replay_pages PROPERTIES LABELS web TIMEOUT 900)
endif()
