# Runs the demo (every run of scenarios/demo.yaml, with plots and replay pages)
# into WORK_DIR/demo, then the browser tests (tests/web/*.test.mjs, node's
# test runner) on each run folder; screenshots go to WORK_DIR/artifacts.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/artifacts)
execute_process(COMMAND ${CLI} demo --out ${WORK_DIR}/demo RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "hitrack demo failed (${rc}):\n${out}\n${err}")
endif()
file(GLOB runs LIST_DIRECTORIES true ${WORK_DIR}/demo/*)
set(run_list "")
foreach(r ${runs})
  # demo/compare/ holds the side-by-side comparisons (their runs are the
  # same kind of run folder; the scenarios' own runs are tested here)
  get_filename_component(base ${r} NAME)
  if(IS_DIRECTORY ${r} AND NOT base STREQUAL "compare")
    if(NOT EXISTS ${r}/replay.html)
      message(FATAL_ERROR "${r} has no replay.html:\n${err}")
    endif()
    list(APPEND run_list ${r})
  endif()
endforeach()
string(REPLACE ";" ":" run_list "${run_list}")
execute_process(
  COMMAND ${CMAKE_COMMAND} -E env HITRACK_REPLAY_RUNS=${run_list}
    HITRACK_ARTIFACTS=${WORK_DIR}/artifacts
    ${NODE} --test ${SOURCE_DIR}/tests/web/
  WORKING_DIRECTORY ${SOURCE_DIR}/web RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the browser tests failed (${rc})")
endif()
