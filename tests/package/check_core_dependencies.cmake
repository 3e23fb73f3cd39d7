# The real-time core depends on Eigen (header-only) and the C++ runtime only:
# libhitrack_core must neither link nor reference yaml-cpp, MuJoCo, KDL or
# urdfdom. Checked on the built library with ldd (linked libraries) and nm
# (undefined dynamic symbols, demangled).
#   cmake -DCORE_LIBRARY=<path to libhitrack_core.so> -P check_core_dependencies.cmake
set(forbidden "yaml|mujoco|kdl|urdf|console_bridge|tinyxml|mj_")

# Runs `tool args... CORE_LIBRARY` and fails if a line of its output names a
# forbidden library or symbol; `what` says what the lines are.
function(check_output what)
  execute_process(COMMAND ${ARGN} ${CORE_LIBRARY} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN} ${CORE_LIBRARY} failed (${rc})")
  endif()
  string(TOLOWER "${out}" lower)
  if(lower MATCHES "[^\n]*(${forbidden})[^\n]*")
    message(FATAL_ERROR "libhitrack_core: ${what} include '${CMAKE_MATCH_0}'")
  endif()
  string(REGEX MATCHALL "\n" lines "${out}")
  list(LENGTH lines count)
  message(STATUS "libhitrack_core: ${count} ${what}, none from yaml-cpp, MuJoCo, KDL or urdfdom")
endfunction()

check_output("linked libraries" ldd)
check_output("undefined symbols" nm -D -C --undefined-only)
