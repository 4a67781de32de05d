# mmrel::core: deterministic math (kinematics, normal probabilities, the first-order model, FORM/SORM,
# bounds, the analytic pipeline, the scenario reader); no sampling. One folder per concern.
file(GLOB_RECURSE MMREL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mmrel_core ${MMREL_CORE_SOURCES})
add_library(mmrel::core ALIAS mmrel_core)
set_target_properties(mmrel_core PROPERTIES EXPORT_NAME core OUTPUT_NAME mmrel_core)
target_include_directories(mmrel_core PUBLIC $<BUILD_INTERFACE:${MMREL_BUILD_INCLUDE_DIR}>
                                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Eigen's alignment depends on the instruction set (16 bytes for SSE, 32 for AVX, 64 for AVX-512), and
# with it the layout of structs holding Eigen members and the way Eigen's heap blocks are allocated
# and freed. Fixing both for mmrel and everything that links it keeps the ABI the same whatever
# -march a consumer (or a test build of the kernel) uses.
target_compile_definitions(mmrel_core PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MALLOC_ALREADY_ALIGNED=0)
target_link_libraries(mmrel_core PUBLIC Eigen3::Eigen Boost::headers PRIVATE nlohmann_json::nlohmann_json GLPK::GLPK Cubature::Cubature TBB::tbb
                                        $<BUILD_INTERFACE:mmrel_warnings>)
