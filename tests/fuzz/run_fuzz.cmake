# Runs one harness: RUNS inputs from seed 1, new inputs into a fresh WORK folder, CORPUS read only.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})
execute_process(COMMAND ${HARNESS} -seed=1 -runs=${RUNS} -timeout=20 -rss_limit_mb=2048
                        -print_final_stats=1 ${WORK} ${CORPUS}
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${HARNESS} found a failure (exit ${status}); the input is saved as crash-* in the working folder")
endif()
