find_package(benchmark REQUIRED)
add_executable(hitrack_bench bench_control.cpp bench_model.cpp bench_pose_posture.cpp
                             bench_scaling.cpp)
target_link_libraries(hitrack_bench PRIVATE hitrack::hitrack benchmark::benchmark
                                            benchmark::benchmark_main)
target_compile_definitions(hitrack_bench PRIVATE HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hitrack_target_warnings(hitrack_bench)

# The soak test (bench/soak.cpp): 1e7 steps by hand; ctest runs 1e5 of them
# and fails on a non-finite torque.
add_executable(hitrack_soak soak.cpp)
target_link_libraries(hitrack_soak PRIVATE hitrack::hitrack CLI11::CLI11)
target_compile_definitions(hitrack_soak PRIVATE HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hitrack_target_warnings(hitrack_soak)
if(HITRACK_BUILD_TESTS)
  add_test(NAME soak_fig6_short COMMAND hitrack_soak --steps 100000 --seed 7)
  set_tests_properties(soak_fig6_short PROPERTIES LABELS unit TIMEOUT 600)
endif()
