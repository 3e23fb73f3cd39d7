find_package(benchmark REQUIRED)
add_executable(hitrack_bench bench_control.cpp bench_model.cpp bench_scaling.cpp)
target_link_libraries(hitrack_bench PRIVATE hitrack::hitrack benchmark::benchmark
                                            benchmark::benchmark_main)
target_compile_definitions(hitrack_bench PRIVATE HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
hitrack_target_warnings(hitrack_bench)
