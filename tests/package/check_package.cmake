# Installs the already built tree into a scratch prefix, then configures, builds
# and runs a small outside project that uses find_package(hitrack): one program
# linking only hitrack::core, one the umbrella target hitrack::hitrack; and, with
# PYTHON and PYTHON_DIR given, imports the installed Python package from the
# prefix (not the build tree) and runs a scenario installed with it.
set(prefix ${BINARY_DIR}/package_check/prefix)
set(consumer_build ${BINARY_DIR}/package_check/consumer)
file(REMOVE_RECURSE ${BINARY_DIR}/package_check)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "install failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/package/consumer -B ${consumer_build}
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer project failed (${rc})")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${consumer_build} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer project failed (${rc})")
endif()
execute_process(COMMAND ${consumer_build}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer (hitrack::core) printed: ${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer program failed (${rc})")
endif()
execute_process(COMMAND ${consumer_build}/consumer_umbrella ${SOURCE_DIR}/robots/planar2r.urdf
  RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer_umbrella (hitrack::hitrack) printed: ${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the umbrella consumer program failed (${rc})")
endif()

if(PYTHON)
  set(site ${prefix}/${PYTHON_DIR})
  execute_process(COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${site} PYTHONDONTWRITEBYTECODE=1
      ${PYTHON} -c "import hitrack, sys; assert hitrack.__file__.startswith(sys.argv[1]), hitrack.__file__; r = hitrack.load_scenario(sys.argv[2]).run(log=False); assert r.completed; print(hitrack.__file__, r.steps)"
      ${site} ${prefix}/share/hitrack/scenarios/fig4d.yaml
    WORKING_DIRECTORY ${prefix} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "python (installed package) printed: ${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "importing the installed Python package failed (${rc})")
  endif()
endif()
