# mmrel::mc: the Monte Carlo verification engine; depends on mmrel::core. One folder per concern:
# engine/ (the sampled system, the kernel, the block runner), estimators/, verify/, io/ (the reports and
# checkpoints); validation/ and cli/ are the program's, not the library's.
set(MMREL_MC_CONCERNS engine estimators verify io)
set(MMREL_MC_SOURCES)
foreach(concern ${MMREL_MC_CONCERNS})
  file(GLOB_RECURSE concern_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/*.cpp)
  list(APPEND MMREL_MC_SOURCES ${concern_sources})
endforeach()
add_library(mmrel_mc ${MMREL_MC_SOURCES})
add_library(mmrel::mc ALIAS mmrel_mc)
set_target_properties(mmrel_mc PROPERTIES EXPORT_NAME mc)
target_link_libraries(mmrel_mc PUBLIC mmrel_core TBB::tbb PRIVATE nlohmann_json::nlohmann_json
                                                                 $<BUILD_INTERFACE:mmrel_warnings>)
target_compile_definitions(mmrel_mc PRIVATE MMREL_VERSION="${PROJECT_VERSION}")
# The kernel's results must not depend on the instruction set: no floating-point contraction beyond the
# explicit std::fma calls; sqrt without errno so that it vectorizes; no trapping math, so that a select
# between two computed values vectorizes without AVX-512's masks (it changes no result, only whether the
# compiler may evaluate both sides). They apply to the kernel's arithmetic (engine/detail/kernel.cpp)
# alone; its layout (kernel_setup.cpp) computes no number a sample's arithmetic uses. The single-target
# builds of the kernel (tests/mc/engine, bench/isa) compile MMREL_KERNEL_UNITS for one -march.
set(MMREL_KERNEL_ARITHMETIC ${CMAKE_CURRENT_SOURCE_DIR}/engine/detail/kernel.cpp CACHE INTERNAL "")
set(MMREL_KERNEL_UNITS ${MMREL_KERNEL_ARITHMETIC} ${CMAKE_CURRENT_SOURCE_DIR}/engine/detail/kernel_setup.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/engine/tally.cpp ${CMAKE_CURRENT_SOURCE_DIR}/engine/system.cpp CACHE INTERNAL "")
set(MMREL_KERNEL_FLAGS -ffp-contract=off -fno-math-errno -fno-trapping-math CACHE INTERNAL "")
set_source_files_properties(${MMREL_KERNEL_ARITHMETIC} PROPERTIES COMPILE_OPTIONS "${MMREL_KERNEL_FLAGS}")

# Validation code of the program and the tests, not installed: the paper's printed numbers beside
# mmrel's (`mmrel paper`) and the embedded default scenario (the paper's Section 4 example).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/default_scenario_text.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/examples/paper-section-4.json
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/default_scenario_text.cpp -DSYMBOL=kDefaultScenarioJson
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/examples/paper-section-4.json ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
  COMMENT "Embedding the default scenario")
file(GLOB MMREL_VALIDATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*.cpp)
add_library(mmrel_validation STATIC ${MMREL_VALIDATION_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/default_scenario_text.cpp)
target_link_libraries(mmrel_validation PUBLIC mmrel_mc PRIVATE nlohmann_json::nlohmann_json mmrel_warnings)

# The `mmrel` command line: the front of the verification engine. It holds no math.
# cli/commands: one file per subcommand; cli/text: the text reports.
file(GLOB_RECURSE MMREL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(mmrel ${MMREL_CLI_SOURCES})
target_include_directories(mmrel PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(mmrel PRIVATE mmrel_mc mmrel_validation nlohmann_json::nlohmann_json CLI11::CLI11 mmrel_warnings)
target_compile_definitions(mmrel PRIVATE MMREL_VERSION="${PROJECT_VERSION}")
set_target_properties(mmrel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS mmrel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# MPI ranks as the ProcessGroup of a run (mmrel/mc/mpi/mpi.hpp); `mmrel` uses it when mpirun starts it.
if(MMREL_WITH_MPI)
  add_library(mmrel_mpi ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi.cpp)
  add_library(mmrel::mpi ALIAS mmrel_mpi)
  set_target_properties(mmrel_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(mmrel_mpi PUBLIC mmrel_mc PRIVATE MPI::MPI_CXX $<BUILD_INTERFACE:mmrel_warnings>)
  target_link_libraries(mmrel PRIVATE mmrel_mpi)
  target_compile_definitions(mmrel PRIVATE MMREL_WITH_MPI)
endif()
