# libFuzzer targets (clang; docs/testing.md): the scenario loader, both URDF
# backends and MuJoCo's model loading. Built with the sanitizer build
# (-DHITRACK_SANITIZERS=address,undefined -DHITRACK_BUILD_FUZZERS=ON), which
# then instruments every library for coverage (-fsanitize=fuzzer-no-link).
#
# Seeds are made at configure time from scenarios/ and robots/ into
# build/fuzz/seeds/<target>/; crash inputs found by long runs are kept, once
# fixed, in fuzz/regressions/<target>/. ctest replays both (label fuzz) and
# runs each target briefly; scripts/fuzz.sh runs one for as long as asked.
# Leaks inside dependencies are suppressed by tests/lsan.supp (each entry says why).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HITRACK_BUILD_FUZZERS needs clang (libFuzzer)")
endif()

set(seeds ${CMAKE_CURRENT_BINARY_DIR}/seeds)
file(REMOVE_RECURSE ${seeds})
# the scenario loader: the paper's planar scenarios; the 7-DoF ones generate
# an IK trajectory per input (10.5 s of path at 1 ms: about a minute under the
# sanitizers), so their copies are shortened to 0.3 s of path, and kept for the
# long runs of scripts/fuzz.sh (the brief run stays with the fast seeds)
file(GLOB scenario_seeds ${PROJECT_SOURCE_DIR}/scenarios/fig4*.yaml)
file(COPY ${scenario_seeds} DESTINATION ${seeds}/scenario)
file(GLOB slow_scenario_seeds ${PROJECT_SOURCE_DIR}/scenarios/fig6*.yaml)
foreach(f ${slow_scenario_seeds})
  get_filename_component(name ${f} NAME)
  file(READ ${f} text)
  string(REPLACE "duration: 10.5" "duration: 0.3" text "${text}")
  file(WRITE ${seeds}/scenario_slow/${name} "${text}")
endforeach()
# the URDF backends: "<base> <tip>" then the file; MuJoCo: an options byte, then the file
string(ASCII 1 contacts_off_limits_off)  # the options byte of the MuJoCo seeds
foreach(robot iiwa14 panda planar2r)
  file(READ ${PROJECT_SOURCE_DIR}/robots/${robot}.urdf urdf)
  file(WRITE ${seeds}/urdf/${robot} "base ee\n${urdf}")
  file(WRITE ${seeds}/mujoco/${robot} "${contacts_off_limits_off}${urdf}")
endforeach()

foreach(target scenario urdf mujoco)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(fuzz_${target} PRIVATE HITRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  hitrack_target_warnings(fuzz_${target})
endforeach()
target_link_libraries(fuzz_scenario PRIVATE hitrack_io)
target_link_libraries(fuzz_urdf PRIVATE hitrack_urdf)
target_link_libraries(fuzz_mujoco PRIVATE hitrack_sim mujoco::mujoco)

if(HITRACK_BUILD_TESTS)
  foreach(target scenario urdf mujoco)
    set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    set(inputs ${seeds}/${target})
    if(EXISTS ${regressions})
      list(APPEND inputs ${regressions})
    endif()
    # every seed and kept crash input, once
    add_test(NAME fuzz_${target}_replay COMMAND fuzz_${target} -runs=0 ${inputs})
    # a short run from the seeds, into a scratch corpus: a fixed number of
    # inputs from a fixed seed, so that CI repeats what ran here
    add_test(NAME fuzz_${target}_brief
      COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${target}> -DSEEDS=${seeds}/${target}
        -DWORK=${CMAKE_CURRENT_BINARY_DIR}/brief/${target} -DRUNS=2000
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_brief.cmake)
    set_tests_properties(fuzz_${target}_replay fuzz_${target}_brief PROPERTIES LABELS fuzz
      TIMEOUT 600 ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp")
  endforeach()
endif()
