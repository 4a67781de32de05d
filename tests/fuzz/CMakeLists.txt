# libFuzzer harnesses (the `fuzz` preset: clang-14 with -fsanitize=fuzzer,address,undefined). Each is
# registered with CTest as Fuzz.<harness>: a fixed number of runs from a fixed seed on its corpus, so
# that CI is deterministic; a long run is `build/fuzz/tests/fuzz/fuzz_scenario -max_total_time=600
# tests/fuzz/corpus/scenario` (README, Hardening).
set(MMREL_FUZZ_HARNESSES fuzz_scenario fuzz_rho_matrix fuzz_bounds fuzz_checkpoint fuzz_task fuzz_sensitivity)
set(MMREL_FUZZ_RUNS_fuzz_scenario 6000)
set(MMREL_FUZZ_RUNS_fuzz_rho_matrix 60000)
set(MMREL_FUZZ_RUNS_fuzz_bounds 3000)
set(MMREL_FUZZ_RUNS_fuzz_checkpoint 60000)
set(MMREL_FUZZ_RUNS_fuzz_task 1500)
set(MMREL_FUZZ_RUNS_fuzz_sensitivity 6000)
foreach(harness ${MMREL_FUZZ_HARNESSES})
  add_executable(${harness} ${harness}.cpp)
  target_link_libraries(${harness} PRIVATE mmrel_core mmrel_warnings)
  target_link_options(${harness} PRIVATE -fsanitize=fuzzer)
  string(REPLACE "fuzz_" "" corpus ${harness})
  add_test(NAME Fuzz.${harness}
           COMMAND ${CMAKE_COMMAND} -DHARNESS=$<TARGET_FILE:${harness}> -DRUNS=${MMREL_FUZZ_RUNS_${harness}}
                   -DCORPUS=${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/work_${corpus} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.cmake)
  set_tests_properties(Fuzz.${harness} PROPERTIES TIMEOUT 300)
endforeach()
# The checkpoint reader is mmrel_mc's, compiled into its harness alone (it needs no sampler code), so
# that the fuzz preset still builds only mmrel_core.
target_sources(fuzz_checkpoint PRIVATE ${PROJECT_SOURCE_DIR}/mc/io/checkpoint.cpp)
