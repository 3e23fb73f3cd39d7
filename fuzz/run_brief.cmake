# A brief fuzzing run: the seeds copied into a scratch corpus, RUNS inputs of
# libFuzzer from a fixed seed, crash artefacts in WORK/artifacts/.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK}/corpus ${WORK}/artifacts)
file(GLOB seeds ${SEEDS}/*)
file(COPY ${seeds} DESTINATION ${WORK}/corpus)
execute_process(COMMAND ${FUZZER} -runs=${RUNS} -seed=1 -timeout=30 -rss_limit_mb=4096
    -print_final_stats=1 -artifact_prefix=${WORK}/artifacts/ ${WORK}/corpus
  RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the fuzzer found a problem (exit ${rc}); the input is in ${WORK}/artifacts")
endif()
