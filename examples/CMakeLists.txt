# Example programs (C++); examples/python/ holds the Python ones.
#
# hitrack_realtime_loop: a 1 kHz torque loop with absolute deadlines,
# mlockall and SCHED_FIFO when permitted, targets streamed from a second
# thread (docs/realtime.md). It links what a real-time program links —
# hitrack_core, plus hitrack_urdf to read the robot and hitrack_sim for the
# MuJoCo plant that stands in for the robot driver — and not the io layers.
add_executable(hitrack_realtime_loop ${CMAKE_CURRENT_LIST_DIR}/realtime_loop.cpp)
hitrack_target_warnings(hitrack_realtime_loop)
# next to the command-line tool: build/hitrack_realtime_loop
set_target_properties(hitrack_realtime_loop PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_link_libraries(hitrack_realtime_loop PRIVATE
  hitrack_core hitrack_urdf hitrack_sim CLI11::CLI11 Threads::Threads)
target_compile_definitions(hitrack_realtime_loop PRIVATE
  HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# A short run as a smoke test: it must start, keep its loop and report its
# percentiles (the figures themselves depend on the machine: docs/realtime.md)
if(HITRACK_BUILD_TESTS)
  add_test(NAME realtime_loop_runs COMMAND hitrack_realtime_loop --duration 0.5 --no-rt)
  set_tests_properties(realtime_loop_runs PROPERTIES LABELS unit
    PASS_REGULAR_EXPRESSION "p99\\.9")
endif()
