# mmrel::mc: the Monte Carlo verification engine (sampler and estimators); depends on mmrel::core.
file(GLOB MMREL_MC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(MMREL_MC_SOURCES)
  add_library(mmrel_mc ${MMREL_MC_SOURCES})
  target_link_libraries(mmrel_mc PUBLIC mmrel_core TBB::tbb PRIVATE nlohmann_json::nlohmann_json
                                                                   $<BUILD_INTERFACE:mmrel_warnings>)
  target_compile_definitions(mmrel_mc PRIVATE MMREL_VERSION="${PROJECT_VERSION}")
  set(MMREL_MC_SCOPE PUBLIC)
  # The kernel's results must not depend on the instruction set: no floating-point contraction
  # beyond the explicit std::fma calls; sqrt without errno so that it vectorizes; no trapping math,
  # so that a select between two computed values vectorizes without AVX-512's masks (it changes no
  # result, only whether the compiler may evaluate both sides).
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/kernel.cpp PROPERTIES
                              COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
else()
  add_library(mmrel_mc INTERFACE)  # the sampler lands with the Monte Carlo issue
  target_link_libraries(mmrel_mc INTERFACE mmrel_core TBB::tbb)
  set(MMREL_MC_SCOPE INTERFACE)
endif()
add_library(mmrel::mc ALIAS mmrel_mc)
set_target_properties(mmrel_mc PROPERTIES EXPORT_NAME mc)
target_include_directories(mmrel_mc ${MMREL_MC_SCOPE} $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# The `mmrel` command line: the front of the verification engine. It holds no math.
file(GLOB MMREL_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(mmrel ${MMREL_CLI_SOURCES})
target_link_libraries(mmrel PRIVATE mmrel_mc nlohmann_json::nlohmann_json CLI11::CLI11 mmrel_warnings)
target_compile_definitions(mmrel PRIVATE MMREL_VERSION="${PROJECT_VERSION}")
set_target_properties(mmrel PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS mmrel RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# MPI ranks as the ProcessGroup of a run (mmrel/mc/mpi.hpp); `mmrel` uses it when mpirun starts it.
if(MMREL_WITH_MPI)
  add_library(mmrel_mpi ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi.cpp)
  add_library(mmrel::mpi ALIAS mmrel_mpi)
  set_target_properties(mmrel_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(mmrel_mpi PUBLIC mmrel_mc PRIVATE MPI::MPI_CXX $<BUILD_INTERFACE:mmrel_warnings>)
  target_link_libraries(mmrel PRIVATE mmrel_mpi)
  target_compile_definitions(mmrel PRIVATE MMREL_WITH_MPI)
endif()
